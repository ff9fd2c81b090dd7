#include "mapping/likelihood_field.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "tests/testing/synthetic_room.h"

namespace hslam::mapping {
namespace {

constexpr double kResolution = 0.05;
constexpr double kDegree = M_PI / 180.0;

using testing::kRoomEast;
using testing::kRoomEastCell;
using testing::kRoomNorth;
using testing::kRoomNorthCell;
using testing::kRoomSouth;
using testing::kRoomSouthCell;
using testing::kRoomWest;
using testing::kRoomWestCell;
using testing::RoomRange;

void MarkOccupied(OccupancyGrid* grid, int x, int y) { ASSERT_TRUE(grid->Update({x, y}, 3.0)); }

// The room's wall cells occupied; with `free_inside`, its interior cells known free.
OccupancyGrid RoomGrid(bool free_inside) {
  OccupancyGrid grid;
  for (int x = kRoomWestCell; x <= kRoomEastCell; ++x) {
    MarkOccupied(&grid, x, kRoomSouthCell);
    MarkOccupied(&grid, x, kRoomNorthCell);
  }
  for (int y = kRoomSouthCell; y <= kRoomNorthCell; ++y) {
    MarkOccupied(&grid, kRoomWestCell, y);
    MarkOccupied(&grid, kRoomEastCell, y);
  }
  if (free_inside) {
    for (int y = kRoomSouthCell + 1; y < kRoomNorthCell; ++y)
      for (int x = kRoomWestCell + 1; x < kRoomEastCell; ++x) grid.Update({x, y}, -2.0);
  }
  return grid;
}

// A 181-beam, 180° scan of the room by a laser mounted at T_robot_laser on a robot at
// T_world_robot.
LaserScan RoomScan(const Pose2& T_world_robot, const Pose2& T_robot_laser) {
  return testing::RoomScan(T_world_robot, T_robot_laser, 181, -M_PI / 2.0, kDegree);
}

int CountHits(const LaserScan& scan, int stride = 1) {
  int hits = 0;
  for (int i = 0; i < scan.size(); i += stride) hits += scan.IsHit(i) ? 1 : 0;
  return hits;
}

Eigen::Vector2d CellCenter(int x, int y) {
  return {(x + 0.5) * kResolution, (y + 0.5) * kResolution};
}

TEST(LikelihoodFieldTest, DistanceNearStraightWallIsGeometric) {
  // Wall cells (0, -30..30): the line x = 0.025 through their centres.
  OccupancyGrid grid;
  for (int y = -30; y <= 30; ++y) MarkOccupied(&grid, 0, y);
  const LikelihoodFieldOptions options;
  const LikelihoodField field = LikelihoodField::FromGrid(grid, options);
  ASSERT_FALSE(field.empty());
  const double quantum = options.max_distance_m / LikelihoodField::kMaxCode;
  for (int y = -10; y <= 10; ++y) {
    for (int x = -25; x <= 25; ++x) {
      const double expected = std::min(std::abs(x) * kResolution, options.max_distance_m);
      // Exact between cell centres, so half a cell catches an off-by-one-cell layout.
      EXPECT_NEAR(field.DistanceAt(CellCenter(x, y)), expected, 0.5 * kResolution + quantum)
          << "cell " << x << ", " << y;
    }
  }
  EXPECT_DOUBLE_EQ(field.DistanceAt({1e6, 0.0}), options.max_distance_m);
  EXPECT_DOUBLE_EQ(field.DistanceAt({std::nan(""), 0.0}), options.max_distance_m);
}

TEST(LikelihoodFieldTest, DistanceNearDiagonalWallIsGeometric) {
  // Cells under the line y = 0.5·x for x in [-2, 2] m.
  OccupancyGrid grid;
  for (double x = -2.0; x <= 2.0; x += 0.005) {
    const CellIndex c = grid.WorldToCell(x, 0.5 * x);
    if (!grid.IsKnown(c)) MarkOccupied(&grid, c.x, c.y);
  }
  const LikelihoodField field = LikelihoodField::FromGrid(grid, {});
  for (int y = -12; y <= 12; ++y) {
    for (int x = -12; x <= 12; ++x) {
      const Eigen::Vector2d p = CellCenter(x, y);
      const double expected = std::abs(p.y() - 0.5 * p.x()) / std::sqrt(1.25);
      EXPECT_NEAR(field.DistanceAt(p), expected, kResolution) << "cell " << x << ", " << y;
    }
  }
}

TEST(LikelihoodFieldTest, BeamScoreIsTheModelAtTheEndpointDistance) {
  OccupancyGrid grid;
  for (int y = -30; y <= 30; ++y) MarkOccupied(&grid, 0, y);
  const LikelihoodField field = LikelihoodField::FromGrid(grid, {});
  // Laser at the centre of cell (-2, 0) looking along +y (90° mounting, 0.1 m ahead of
  // the robot): the endpoint 0.25 m away is in cell (-2, 5), 0.1 m from the wall.
  LaserScan scan;
  scan.angle_min_rad = 0.0;
  scan.ranges_m = {0.25f};
  scan.T_robot_laser = Pose2(0.1, 0.0, M_PI / 2.0);
  const Pose2 T_world_robot(-0.075 - 0.1, 0.025, 0.0);
  const Eigen::Vector2d endpoint(-0.075, 0.275);
  EXPECT_NEAR(field.DistanceAt(endpoint), 0.1, 0.005);
  EXPECT_NEAR(field.LogLikelihood(scan, T_world_robot),
              field.EndpointLogLikelihood(field.DistanceAt(endpoint)), 1e-5);
  // Closer to the wall scores higher (Table 6.3's Gaussian).
  EXPECT_GT(field.EndpointLogLikelihood(0.0), field.EndpointLogLikelihood(0.05));
  EXPECT_GT(field.EndpointLogLikelihood(0.05), field.EndpointLogLikelihood(0.1));
}

TEST(LikelihoodFieldTest, TruePoseScoresHighestAndScoreFallsWithOffset) {
  const OccupancyGrid grid = RoomGrid(false);
  const LikelihoodField field = LikelihoodField::FromGrid(grid, {});
  const Pose2 truth(0.3, -0.2, 0.4);
  const Pose2 mounting(0.15, 0.05, 0.1);
  const LaserScan scan = RoomScan(truth, mounting);
  const int hits = CountHits(scan);
  ASSERT_EQ(hits, 181);
  const double best = field.LogLikelihood(scan, truth);
  // Every endpoint lies within one cell of a wall.
  EXPECT_GE(best, hits * field.EndpointLogLikelihood(kResolution));

  const std::vector<Eigen::Vector2d> directions = {{1, 0}, {0, 1}, {-1, 0}, {0, -1}, {0.6, 0.8}};
  for (const Eigen::Vector2d& d : directions) {
    double previous = best;
    for (const double shift_m : {0.1, 0.2, 0.5}) {
      const Pose2 pose(truth.x + shift_m * d.x(), truth.y + shift_m * d.y(), truth.yaw);
      const double score = field.LogLikelihood(scan, pose);
      EXPECT_LT(score, previous) << "shift " << shift_m << " along " << d.transpose();
      previous = score;
    }
  }
  for (const double sign : {1.0, -1.0}) {
    double previous = best;
    for (const double rotation_deg : {2.0, 5.0}) {
      const Pose2 pose(truth.x, truth.y, truth.yaw + sign * rotation_deg * kDegree);
      const double score = field.LogLikelihood(scan, pose);
      EXPECT_LT(score, previous) << "rotation " << sign * rotation_deg << " deg";
      previous = score;
    }
  }
  // Ignoring the laser mounting is a pose error too.
  LaserScan unmounted = scan;
  unmounted.T_robot_laser = Pose2();
  EXPECT_LT(field.LogLikelihood(unmounted, truth), best);
}

TEST(LikelihoodFieldTest, EmptyGridScoresEveryBeamAtMaxDistance) {
  const LikelihoodFieldOptions options;
  LaserScan scan = RoomScan(Pose2(), Pose2());
  scan.ranges_m[3] = std::nanf("");
  scan.range_max_m = 50.0;
  scan.ranges_m[4] = 50.0f;              // no return
  scan.ranges_m[6] = 40.0f;              // beyond max_range_m
  const int hits = CountHits(scan) - 1;  // beam 6 is a hit, but too far

  std::vector<LikelihoodField> fields;
  fields.push_back(LikelihoodField::FromGrid(OccupancyGrid(), options));
  OccupancyGrid free_only;
  for (int x = -5; x <= 5; ++x) free_only.Update({x, 0}, -1.0);
  fields.push_back(LikelihoodField::FromGrid(free_only, options));
  for (const LikelihoodField& field : fields) {
    EXPECT_TRUE(field.empty());
    const double per_beam = field.EndpointLogLikelihood(options.max_distance_m);
    ASSERT_TRUE(std::isfinite(per_beam));
    EXPECT_NEAR(field.LogLikelihood(scan, Pose2(1.0, 2.0, 3.0)), hits * per_beam, 1e-4 * hits);
    EXPECT_DOUBLE_EQ(field.DistanceAt({0.0, 0.0}), options.max_distance_m);
    const double nan = std::nan("");
    EXPECT_TRUE(std::isfinite(field.LogLikelihood(scan, Pose2(nan, 0.0, nan))));
    EXPECT_EQ(field.LogLikelihood(LaserScan(), Pose2()), 0.0);
  }

  // A stride of 2 scores beams 0, 2, 4, ...
  LikelihoodFieldOptions strided = options;
  strided.beam_stride = 2;
  const LikelihoodField field = LikelihoodField::FromGrid(OccupancyGrid(), strided);
  const int strided_hits = CountHits(scan, 2) - 1;
  EXPECT_NEAR(field.LogLikelihood(scan, Pose2()),
              strided_hits * field.EndpointLogLikelihood(options.max_distance_m), 1e-4 * hits);
}

TEST(LikelihoodFieldTest, NonFinitePoseNearObstaclesIsFinite) {
  const LikelihoodField field = LikelihoodField::FromGrid(RoomGrid(false), {});
  const LaserScan scan = RoomScan(Pose2(), Pose2());
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(std::isfinite(field.LogLikelihood(scan, Pose2(inf, 0.0, 0.0))));
  EXPECT_TRUE(std::isfinite(field.LogLikelihood(scan, Pose2(1e300, -1e300, 0.0))));
}

TEST(LikelihoodFieldTest, SavedMapGivesTheGridsDistances) {
  OccupancyGrid grid = RoomGrid(true);
  // An off-centre pillar, so that a mirrored image would not match.
  for (int y = 12; y <= 14; ++y)
    for (int x = 20; x <= 23; ++x) MarkOccupied(&grid, x, y);
  const LikelihoodField from_grid = LikelihoodField::FromGrid(grid, {});
  MapExportOptions export_options;
  export_options.margin_cells = 3;
  const LikelihoodField from_map =
      LikelihoodField::FromMapImage(grid.ToMapImage(export_options), {});
  ASSERT_FALSE(from_map.empty());
  for (int y = kRoomSouthCell - 25; y <= kRoomNorthCell + 25; y += 3) {
    for (int x = kRoomWestCell - 25; x <= kRoomEastCell + 25; x += 3) {
      EXPECT_NEAR(from_map.DistanceAt(CellCenter(x, y)), from_grid.DistanceAt(CellCenter(x, y)),
                  kResolution)
          << "cell " << x << ", " << y;
    }
  }
  const Pose2 truth(-0.4, 0.3, -2.0);
  const LaserScan scan = RoomScan(truth, Pose2());
  EXPECT_NEAR(from_map.LogLikelihood(scan, truth), from_grid.LogLikelihood(scan, truth), 1e-3);
}

TEST(LikelihoodFieldTest, SavedMapOriginYawIsApplied) {
  MapImage map;
  map.image = cv::Mat(3, 5, CV_8UC1, cv::Scalar(254));
  map.image.at<std::uint8_t>(0, 1) = 0;  // top row: map-frame cell (1, 2)
  map.origin = Pose2(1.0, 2.0, M_PI / 2.0);
  const LikelihoodField field = LikelihoodField::FromMapImage(map, {});
  // The map's x axis is the world's y axis.
  const Eigen::Vector2d obstacle =
      map.origin * Eigen::Vector2d(1.5 * kResolution, 2.5 * kResolution);
  EXPECT_NEAR(field.DistanceAt(obstacle), 0.0, 1e-9);
  EXPECT_NEAR(field.DistanceAt(obstacle + Eigen::Vector2d(0.0, 0.2)), 0.2, 0.005);
  EXPECT_NEAR(field.DistanceAt(obstacle + Eigen::Vector2d(0.2, 0.0)), 0.2, 0.005);
  EXPECT_DOUBLE_EQ(field.DistanceAt({0.0, 0.0}), 1.0);

  map.image = cv::Mat();
  EXPECT_TRUE(LikelihoodField::FromMapImage(map, {}).empty());
}

TEST(LikelihoodFieldTest, OptionsValidation) {
  std::string why;
  EXPECT_TRUE(LikelihoodFieldOptions().IsValid(&why)) << why;
  const double nan = std::nan("");
  const std::vector<std::function<void(LikelihoodFieldOptions*)>> breakers = {
      [](LikelihoodFieldOptions* o) { o->sigma_hit_m = 0.0; },
      [=](LikelihoodFieldOptions* o) { o->sigma_hit_m = nan; },
      [](LikelihoodFieldOptions* o) { o->z_hit = 0.0; },
      [](LikelihoodFieldOptions* o) { o->z_rand = 0.0; },
      [](LikelihoodFieldOptions* o) { o->z_rand = -0.1; },
      [](LikelihoodFieldOptions* o) { o->z_hit = 0.95; },  // z_hit + z_rand > 1
      [](LikelihoodFieldOptions* o) { o->max_distance_m = 0.0; },
      [](LikelihoodFieldOptions* o) { o->max_distance_m = 100.0; },
      [](LikelihoodFieldOptions* o) { o->occupied_probability = 0.5; },
      [](LikelihoodFieldOptions* o) { o->occupied_probability = 1.0; },
      [](LikelihoodFieldOptions* o) { o->beam_stride = 0; },
      [](LikelihoodFieldOptions* o) { o->max_range_m = -1.0; },
      [=](LikelihoodFieldOptions* o) { o->max_range_m = nan; },
  };
  for (size_t i = 0; i < breakers.size(); ++i) {
    LikelihoodFieldOptions options;
    breakers[i](&options);
    why.clear();
    EXPECT_FALSE(options.IsValid(&why)) << "case " << i;
    EXPECT_FALSE(why.empty()) << "case " << i;
    EXPECT_FALSE(options.IsValid(nullptr)) << "case " << i;
  }
  LikelihoodFieldOptions bad;
  bad.z_rand = 0.0;
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_DEATH(LikelihoodField::FromGrid(OccupancyGrid(), bad), "invalid options");
}

}  // namespace
}  // namespace hslam::mapping
