#include "evaluation/trajectory_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "tests/testing/test_support.h"

namespace hslam::evaluation {
namespace {

using ::hslam::testing::PoseNear;

constexpr double kDegToRad = M_PI / 180.0;

// 36 poses on a circle of radius 10 m around (3, 4), 10° apart, heading along the circle,
// stamped 0.1 s apart.
Trajectory CircleGroundTruth() {
  Trajectory trajectory;
  for (int k = 0; k < 36; ++k) {
    const double angle = k * 10.0 * kDegToRad;
    trajectory.push_back({0.1 * k, Pose2(3.0 + 10.0 * std::cos(angle), 4.0 + 10.0 * std::sin(angle),
                                         angle + M_PI / 2.0)});
  }
  return trajectory;
}

TEST(TimeSortedTrajectoryTest, FindsNearestWithinTolerance) {
  const Trajectory poses = {{1.0, Pose2(1, 0, 0)}, {2.0, Pose2(2, 0, 0)}, {2.5, Pose2(3, 0, 0)}};
  const TimeSortedTrajectory sorted(poses);
  EXPECT_EQ(sorted.Nearest(2.2, 1.0), &poses[1]);
  EXPECT_EQ(sorted.Nearest(2.3, 1.0), &poses[2]);
  EXPECT_EQ(sorted.Nearest(0.95, 0.1), &poses[0]);
  EXPECT_EQ(sorted.Nearest(0.85, 0.1), nullptr);    // before the first pose, too far
  EXPECT_EQ(sorted.Nearest(2.62, 0.1), nullptr);    // after the last pose, too far
  EXPECT_EQ(sorted.Nearest(2.25, 1.0), &poses[1]);  // tie: the earlier pose
  EXPECT_EQ(sorted.Nearest(2.0, 0.0), &poses[1]);   // exact stamp, zero tolerance
}

TEST(TimeSortedTrajectoryTest, SortsACopyOfUnsortedInput) {
  const Trajectory poses = {{3.0, Pose2(3, 0, 0)}, {1.0, Pose2(1, 0, 0)}, {2.0, Pose2(2, 0, 0)}};
  const TimeSortedTrajectory sorted(poses);
  ASSERT_EQ(sorted.poses().size(), 3u);
  EXPECT_DOUBLE_EQ(sorted.poses()[0].time_s, 1.0);
  EXPECT_DOUBLE_EQ(sorted.poses()[2].time_s, 3.0);
  const StampedPose* nearest = sorted.Nearest(2.9, 0.2);
  ASSERT_NE(nearest, nullptr);
  EXPECT_DOUBLE_EQ(nearest->pose.x, 3.0);
}

TEST(TimeSortedTrajectoryTest, EmptyTrajectoryHasNoNearestPose) {
  const Trajectory empty;
  const TimeSortedTrajectory sorted(empty);
  EXPECT_EQ(sorted.Nearest(0.0, 1e9), nullptr);
}

TEST(AteTest, RigidlyMovedCopyHasZeroErrorAndTheAlignmentIsRecovered) {
  const Trajectory truth = CircleGroundTruth();
  const Pose2 T_estimate_groundtruth(-7.0, 2.5, 30.0 * kDegToRad);
  Trajectory estimate = truth;
  for (StampedPose& stamped : estimate) stamped.pose = T_estimate_groundtruth * stamped.pose;
  const AteResult ate = ComputeAte(estimate, truth);
  EXPECT_EQ(ate.estimated_poses, 36);
  EXPECT_EQ(ate.unmatched, 0);
  EXPECT_EQ(ate.position_error_m.count, 36);
  EXPECT_NEAR(ate.position_error_m.rmse, 0.0, 1e-9);
  EXPECT_NEAR(ate.position_error_m.max, 0.0, 1e-9);
  EXPECT_NEAR(ate.heading_error_deg.max, 0.0, 1e-7);
  EXPECT_TRUE(PoseNear(ate.T_groundtruth_estimate, T_estimate_groundtruth.Inverse(), 1e-9, 1e-9));
}

TEST(AteTest, KnownRadialErrorsAndHeadingBias) {
  // Estimated radii alternate 10.2 and 10.6 m (errors 0.2 and 0.6 m) and headings are 2° off.
  // Both error sets are symmetric about the centre, so the best alignment is the identity
  // (before the rigid motion added on top, which the alignment must remove).
  const Trajectory truth = CircleGroundTruth();
  const Pose2 T_estimate_groundtruth(4.0, -1.0, -50.0 * kDegToRad);
  Trajectory estimate;
  for (int k = 0; k < 36; ++k) {
    const double angle = k * 10.0 * kDegToRad;
    const double radius_m = (k % 2 == 0) ? 10.2 : 10.6;
    const Pose2 perturbed(3.0 + radius_m * std::cos(angle), 4.0 + radius_m * std::sin(angle),
                          angle + M_PI / 2.0 + 2.0 * kDegToRad);
    estimate.push_back({truth[k].time_s, T_estimate_groundtruth * perturbed});
  }
  const AteResult ate = ComputeAte(estimate, truth);
  ASSERT_EQ(ate.position_error_m.count, 36);
  EXPECT_NEAR(ate.position_error_m.mean, 0.4, 1e-9);
  EXPECT_NEAR(ate.position_error_m.median, 0.4, 1e-9);  // between 0.2 and 0.6
  EXPECT_NEAR(ate.position_error_m.max, 0.6, 1e-9);
  EXPECT_NEAR(ate.position_error_m.rmse, std::sqrt((0.04 + 0.36) / 2.0), 1e-9);
  EXPECT_NEAR(ate.heading_error_deg.mean, 2.0, 1e-7);
  EXPECT_NEAR(ate.heading_error_deg.rmse, 2.0, 1e-7);
  EXPECT_TRUE(PoseNear(ate.T_groundtruth_estimate, T_estimate_groundtruth.Inverse(), 1e-9, 1e-9));
}

TEST(AteTest, MatchesByNearestTimestampAndCountsUnmatched) {
  const Trajectory truth = CircleGroundTruth();
  Trajectory estimate = truth;
  // Stamps off by 0.04 s still match (tolerance 0.05 s) the same ground-truth pose.
  for (StampedPose& stamped : estimate) stamped.time_s += 0.04;
  // Three poses outside the ground truth's time span (0 to 3.5 s) by more than 0.05 s.
  estimate.push_back({50.0, Pose2(100, 100, 0)});
  estimate.push_back({-1.0, Pose2(-100, 100, 0)});
  estimate.push_back({3.6 + 0.06, Pose2(0, -100, 0)});
  const AteResult ate = ComputeAte(estimate, truth);
  EXPECT_EQ(ate.estimated_poses, 39);
  EXPECT_EQ(ate.unmatched, 3);
  EXPECT_EQ(ate.position_error_m.count, 36);
  EXPECT_NEAR(ate.position_error_m.max, 0.0, 1e-9);

  TrajectoryMetricOptions strict;
  strict.max_time_difference_s = 0.03;
  EXPECT_EQ(ComputeAte(estimate, truth, strict).unmatched, 39);
}

TEST(AteTest, FewerThanTwoMatchesReportsNothing) {
  const Trajectory truth = CircleGroundTruth();
  const Trajectory estimate = {{0.0, Pose2(1, 2, 3)}, {100.0, Pose2()}};
  const AteResult ate = ComputeAte(estimate, truth);
  EXPECT_EQ(ate.unmatched, 1);
  EXPECT_EQ(ate.position_error_m.count, 0);
  EXPECT_TRUE(std::isnan(ate.position_error_m.rmse));
  EXPECT_TRUE(std::isnan(ate.heading_error_deg.mean));
}

// Ground truth along the x axis in steps of `step_m`, 0.1 s apart.
Trajectory StraightLine(int poses, double step_m) {
  Trajectory trajectory;
  for (int i = 0; i < poses; ++i) trajectory.push_back({0.1 * i, Pose2(step_m * i, 0.0, 0.0)});
  return trajectory;
}

TEST(RpeTest, ConsecutivePairsWithScaleAndTurnErrors) {
  // The estimate drives 1.1 m per 1 m step and turns 1° per step; in its own frame each
  // step is exactly (1.1, 0, 1°), so every pair's error is E = (1,0,0)⁻¹·(1.1,0,1°) =
  // (0.1, 0, 1°).
  const Trajectory truth = StraightLine(11, 1.0);
  Trajectory estimate;
  Pose2 pose(5.0, 5.0, 0.7);  // anywhere: RPE needs no alignment
  for (const StampedPose& stamped : truth) {
    estimate.push_back({stamped.time_s, pose});
    pose = pose * Pose2(1.1, 0.0, 1.0 * kDegToRad);
  }
  TrajectoryMetricOptions options;
  options.rpe_delta_m = 0.0;
  const RpeResult rpe = ComputeRpe(estimate, truth, options);
  EXPECT_EQ(rpe.unmatched, 0);
  ASSERT_EQ(rpe.translation_error_m.count, 10);
  EXPECT_NEAR(rpe.translation_error_m.mean, 0.1, 1e-9);
  EXPECT_NEAR(rpe.translation_error_m.max, 0.1, 1e-9);
  EXPECT_NEAR(rpe.rotation_error_deg.mean, 1.0, 1e-9);
  EXPECT_NEAR(rpe.rotation_error_deg.rmse, 1.0, 1e-9);
}

TEST(RpeTest, DistanceDeltaPairsPosesOneMetreApart) {
  // Ground truth steps 0.25 m, so with the 1 m default each pair spans 4 steps; the estimate
  // steps 0.3 m, so each pair's error is 4 × 0.05 = 0.2 m. 17 poses give 13 pairs.
  const Trajectory truth = StraightLine(17, 0.25);
  const Trajectory estimate = StraightLine(17, 0.3);
  const RpeResult rpe = ComputeRpe(estimate, truth);
  ASSERT_EQ(rpe.translation_error_m.count, 13);
  EXPECT_NEAR(rpe.translation_error_m.mean, 0.2, 1e-9);
  EXPECT_NEAR(rpe.translation_error_m.median, 0.2, 1e-9);
  EXPECT_NEAR(rpe.rotation_error_deg.max, 0.0, 1e-12);
}

TEST(RpeTest, RigidlyMovedCopyHasZeroError) {
  const Trajectory truth = CircleGroundTruth();
  Trajectory estimate = truth;
  for (StampedPose& stamped : estimate) stamped.pose = Pose2(10.0, -3.0, 1.2) * stamped.pose;
  const RpeResult rpe = ComputeRpe(estimate, truth);
  EXPECT_GT(rpe.translation_error_m.count, 30);
  EXPECT_NEAR(rpe.translation_error_m.max, 0.0, 1e-9);
  EXPECT_NEAR(rpe.rotation_error_deg.max, 0.0, 1e-7);
}

TEST(RpeTest, PathShorterThanDeltaHasNoPairs) {
  const Trajectory truth = StraightLine(3, 0.25);
  const RpeResult rpe = ComputeRpe(truth, truth);
  EXPECT_EQ(rpe.translation_error_m.count, 0);
  EXPECT_TRUE(std::isnan(rpe.translation_error_m.mean));
}

TEST(TrajectoryMetricOptionsTest, Validation) {
  TrajectoryMetricOptions options;
  std::string why;
  EXPECT_TRUE(options.IsValid(&why));
  options.rpe_delta_m = -1.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("rpe_delta_m"), std::string::npos);
}

}  // namespace
}  // namespace hslam::evaluation
