#include "frontend/scan_to_map_matcher.h"

#include <gtest/gtest.h>

#include <random>

#include "tests/testing/synthetic_room.h"
#include "tests/testing/test_support.h"

namespace hslam::frontend {
namespace {

constexpr double kDegree = M_PI / 180.0;

mapping::OccupancyGrid ScannedRoom() {
  mapping::OccupancyGrid grid;
  for (const Pose2& pose : {Pose2(0.0, 0.0, 0.0), Pose2(0.5, 0.3, 1.5), Pose2(-0.6, -0.4, -2.0)})
    for (int k = 0; k < 3; ++k)
      grid.InsertScan(testing::RoomScan(pose, Pose2(), 361, -M_PI, M_PI / 180.0), pose);
  return grid;
}

TEST(ScanToMapMatcherTest, RecoversKnownOffsets) {
  const mapping::OccupancyGrid grid = ScannedRoom();
  mapping::LocalDistanceMap map;
  map.Build(grid, Eigen::Vector2d(0.0, 0.0));
  ScanToMapMatcher matcher;
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> xy(-0.12, 0.12), yaw(-4 * kDegree, 4 * kDegree);
  int recovered = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Pose2 truth(0.2 + 0.5 * xy(rng), -0.1 + 0.5 * xy(rng), 0.3 + yaw(rng));
    const LaserScan scan =
        testing::RoomScan(truth, Pose2(0.1, 0.0, 0.0), 271, -0.75 * M_PI, 1.5 * M_PI / 270);
    ScanPoints points;
    matcher.SelectPoints(scan, &points);
    ASSERT_GE(points.size(), 80);
    const Pose2 guess(truth.x + xy(rng), truth.y + xy(rng), truth.yaw + yaw(rng));
    const ScanToMapResult result = matcher.Refine(points, map, guess);
    recovered += testing::PoseNear(result.pose, truth, 0.02, 0.5 * kDegree) ? 1 : 0;
    const ScanFit at_truth = matcher.Evaluate(points, map, truth, {});
    const ScanFit at_guess = matcher.Evaluate(points, map, guess, {});
    EXPECT_LT(at_truth.polar_error_m, 0.03);
    EXPECT_GT(at_truth.log_likelihood, at_guess.log_likelihood);
  }
  EXPECT_GE(recovered, 48);
}

TEST(ScanToMapMatcherTest, PriorDecidesWhatTheMapCannotSee) {
  // A map with only the east wall: x and heading are observable, y is not.
  mapping::OccupancyGrid grid;
  for (int y = -60; y <= 60; ++y) ASSERT_TRUE(grid.Update({testing::kRoomEastCell, y}, 3.0));
  mapping::LocalDistanceMap map;
  map.Build(grid, Eigen::Vector2d(0.0, 0.0));
  ScanPoints points;
  for (int i = -20; i <= 20; ++i)
    points.points_robot.emplace_back(testing::kRoomEast - 0.1, 0.05 * i);
  ScanToMapMatcher matcher;
  const Pose2 prior(0.05, 0.3, 0.0);
  const Eigen::Matrix3d information = Eigen::Vector3d(100.0, 100.0, 1000.0).asDiagonal();
  const ScanToMapResult result = matcher.Refine(points, map, prior, prior, information);
  EXPECT_NEAR(result.pose.x, 0.1, 0.01);  // the wall pulls x to the truth
  EXPECT_NEAR(result.pose.y, 0.3, 1e-3);  // the prior keeps y
  EXPECT_GT(result.information(0, 0), 10.0 * result.information(1, 1));
}

TEST(ScanToMapMatcherTest, EmptyMapOrTooFewPointsReturnsTheStart) {
  mapping::OccupancyGrid empty;
  mapping::LocalDistanceMap map;
  map.Build(empty, Eigen::Vector2d(0.0, 0.0));
  ScanToMapMatcher matcher;
  ScanPoints points;
  for (int i = 0; i < 30; ++i) points.points_robot.emplace_back(1.0, 0.1 * i);
  const Pose2 start(1.0, 2.0, 0.5);
  const ScanToMapResult result = matcher.Refine(points, map, start);
  EXPECT_FALSE(result.converged);
  EXPECT_TRUE(testing::PoseNear(result.pose, start, 0.0, 0.0));
  const ScanFit fit = matcher.Evaluate(points, map, start, {});
  EXPECT_EQ(fit.associated, 0);
  EXPECT_DOUBLE_EQ(fit.polar_error_m, matcher.options().error_cap_m);
}

}  // namespace
}  // namespace hslam::frontend
