// Point-to-line ICP on simulated scans at their true poses: it must recover a pose pushed
// off by centimetres and degrees, leave a featureless corridor's axis to the prior, and
// score the true pose above an offset one.
#include "backend/point_line_icp.h"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <cmath>

#include "tests/backend/simulated_keyframes.h"

namespace hslam::backend {
namespace {

constexpr double kDegree = M_PI / 180.0;

// The reference cloud of keyframes [first, last] at their true poses, in keyframe
// `frame`'s frame.
void BuildReference(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& truth,
                    int first, int last, int frame, PointLineIcp* icp) {
  icp->ClearReference();
  OrientedPoints walls;
  for (int k = first; k <= last; ++k) {
    icp->Extract(*keyframes[k].scan, Pose2(), &walls);
    icp->AddReference(walls, truth[frame].Inverse() * truth[k]);
  }
  icp->BuildIndex();
}

TEST(PointLineIcpTest, ExtractGivesAWallItsNormal) {
  // A wall 3 m ahead, perpendicular to the laser's axis: normals along x.
  LaserScan scan;
  scan.angle_min_rad = -0.5;
  scan.angle_increment_rad = 0.01;
  for (int i = 0; i <= 100; ++i)
    scan.ranges_m.push_back(static_cast<float>(3.0 / std::cos(scan.Bearing(i))));
  PointLineIcp icp;
  OrientedPoints walls;
  icp.Extract(scan, Pose2(1.0, 2.0, M_PI / 2), &walls);
  ASSERT_EQ(walls.size(), 101);
  for (int i = 0; i < walls.size(); ++i) {
    // Turned by the frame: the wall is at y = 2 + 3, its normal along y.
    EXPECT_NEAR(walls.points[i].y(), 5.0, 1e-4);
    EXPECT_NEAR(std::abs(walls.normals[i].y()), 1.0, 1e-6);
  }
}

TEST(PointLineIcpTest, RecoversAPosePushedOffOnTheOffice) {
  std::vector<Keyframe> keyframes;
  std::vector<Pose2> truth;
  OfficeKeyframes(&keyframes, &truth);
  ASSERT_GT(keyframes.size(), 100u);
  PointLineIcp icp;
  OrientedPoints scan;
  int tried = 0;
  for (int k = 20; k < static_cast<int>(keyframes.size()); k += 25) {
    // ICP from a pose a few centimetres off, not a scan that turned into a new view.
    if (std::abs(WrapAngle(truth[k].yaw - truth[k - 1].yaw)) > 0.3) continue;
    BuildReference(keyframes, truth, k - 10, k - 1, k - 1, &icp);
    icp.Extract(*keyframes[k].scan, Pose2(), &scan);
    const Pose2 expected = truth[k - 1].Inverse() * truth[k];
    const Pose2 initial = expected * Pose2(0.12, -0.08, 2.0 * kDegree);
    const PointLineIcpResult result = icp.Align(scan, initial, Pose2(), Eigen::Matrix3d::Zero());
    const Pose2 error = expected.Inverse() * result.pose;
    EXPECT_TRUE(result.converged) << "keyframe " << k;
    EXPECT_LT(error.Norm(), 0.02) << "keyframe " << k;
    EXPECT_LT(std::abs(error.yaw), 0.2 * kDegree) << "keyframe " << k;
    // The true pose fits better than one turned by 3 degrees.
    EXPECT_GT(icp.Evaluate(scan, expected).fit_share,
              icp.Evaluate(scan, expected * Pose2(0.0, 0.0, 3.0 * kDegree)).fit_share + 0.1);
    ++tried;
  }
  EXPECT_GE(tried, 4);
}

TEST(PointLineIcpTest, LeavesAFeaturelessCorridorsAxisToThePrior) {
  // The corridor loop's north corridor is 44 m of plain parallel walls: along it the walls
  // say nothing, and a wall's end ahead must not pull the scan back.
  std::vector<Keyframe> keyframes;
  std::vector<Pose2> truth;
  DriveKeyframes(CorridorLoopDrive(), &keyframes, &truth);
  // The keyframe in the middle of the longest straight stretch without turning.
  int best = -1, best_run = 0;
  for (int k = 0, run = 0; k + 1 < static_cast<int>(keyframes.size()); ++k) {
    run = std::abs(WrapAngle(truth[k + 1].yaw - truth[k].yaw)) < 0.01 ? run + 1 : 0;
    if (run > best_run) best_run = run, best = k - run / 2;
  }
  ASSERT_GT(best_run, 40);
  PointLineIcp icp;
  BuildReference(keyframes, truth, best - 6, best - 1, best - 1, &icp);
  OrientedPoints scan;
  icp.Extract(*keyframes[best].scan, Pose2(), &scan);
  const Pose2 expected = truth[best - 1].Inverse() * truth[best];
  // Priors 0.3 m ahead and 0.3 m behind along the corridor, weak across and in heading:
  // across and in heading the walls decide, along it the prior does.
  const Eigen::Matrix3d prior_information = Eigen::Vector3d(100.0, 1.0, 1.0).asDiagonal();
  double along_m[2] = {0.0, 0.0};
  Eigen::Matrix2d H = Eigen::Matrix2d::Zero();
  for (int side = 0; side < 2; ++side) {
    const Pose2 prior = expected * Pose2(side == 0 ? 0.3 : -0.3, 0.0, 0.0);
    const PointLineIcpResult result =
        icp.Align(scan, prior * Pose2(0.0, 0.05, 1.0 * kDegree), prior, prior_information);
    const Pose2 error = expected.Inverse() * result.pose;
    along_m[side] = error.x;
    EXPECT_LT(std::abs(error.y), 0.02);
    EXPECT_LT(std::abs(error.yaw), 0.2 * kDegree);
    H = result.information.topLeftCorner<2, 2>();
  }
  EXPECT_GT(along_m[0] - along_m[1], 0.45);
  const Eigen::Vector2d along = Eigen::Vector2d(std::cos(expected.yaw), std::sin(expected.yaw));
  const Eigen::Vector2d across(-along.y(), along.x());
  EXPECT_LT(along.dot(H * along), 0.05 * across.dot(H * across));
}

}  // namespace
}  // namespace hslam::backend
