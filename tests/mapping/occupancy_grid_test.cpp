#include "mapping/occupancy_grid.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "tests/testing/synthetic_room.h"

namespace hslam::mapping {
namespace {

constexpr double kQuantum = 1.0 / OccupancyGrid::kUnitsPerLogOdds;

using testing::kRoomEast;
using testing::kRoomEastCell;
using testing::kRoomNorth;
using testing::kRoomNorthCell;
using testing::kRoomSouth;
using testing::kRoomSouthCell;
using testing::kRoomWest;
using testing::kRoomWestCell;
using testing::RoomRange;

// A 360° scan of the room (0.5° spacing) taken by a laser mounted at T_robot_laser on a
// robot at T_world_robot.
LaserScan RoomScan(const Pose2& T_world_robot, const Pose2& T_robot_laser = Pose2()) {
  return testing::RoomScan(T_world_robot, T_robot_laser, 720, -M_PI, M_PI / 360.0);
}

// One beam along the laser's x axis.
LaserScan SingleBeam(float range_m, double range_max_m) {
  LaserScan scan;
  scan.angle_min_rad = 0.0;
  scan.angle_increment_rad = 0.01;
  scan.range_max_m = range_max_m;
  scan.ranges_m = {range_m};
  return scan;
}

TEST(OccupancyGridOptionsTest, DefaultsAreValidAndBadValuesAreNamed) {
  std::string why;
  EXPECT_TRUE(OccupancyGridOptions().IsValid(&why)) << why;
  OccupancyGridOptions options;
  options.resolution_m = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("resolution_m"), std::string::npos);
  options = OccupancyGridOptions();
  options.max_log_odds = 9.0;  // not representable in 16 bits
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("max_log_odds"), std::string::npos);
  options = OccupancyGridOptions();
  options.hit_log_odds = -0.1;
  EXPECT_FALSE(options.IsValid(&why));
  options = OccupancyGridOptions();
  options.miss_log_odds = 0.2;
  EXPECT_FALSE(options.IsValid(&why));
  options = OccupancyGridOptions();
  options.no_return_clear_m = std::nan("");
  EXPECT_FALSE(options.IsValid(&why));
}

TEST(OccupancyGridTest, WorldToCellFloorsIncludingNegativeCoordinates) {
  const OccupancyGrid grid;
  EXPECT_EQ(grid.WorldToCell(0.01, 0.01), (CellIndex{0, 0}));
  EXPECT_EQ(grid.WorldToCell(-0.01, -0.01), (CellIndex{-1, -1}));
  EXPECT_EQ(grid.WorldToCell(0.07, -0.07), (CellIndex{1, -2}));
  EXPECT_EQ(grid.WorldToCell(-3.19, 3.21), (CellIndex{-64, 64}));
  EXPECT_EQ(grid.WorldToCell(-3.21, 3.19), (CellIndex{-65, 63}));
  EXPECT_EQ(grid.WorldToCell(std::nan(""), 0.0).x, -(1 << 30));  // saturates, no UB

  OccupancyGridOptions coarse;
  coarse.resolution_m = 0.1;
  EXPECT_EQ(OccupancyGrid(coarse).WorldToCell(-0.25, 0.25), (CellIndex{-3, 2}));
}

TEST(OccupancyGridTest, CellCenterRoundTripsAcrossTileBoundaries) {
  const OccupancyGrid grid;
  const double r = grid.resolution_m();
  for (int cx : {-129, -128, -65, -64, -63, -1, 0, 1, 63, 64, 65, 127, 128, 100000}) {
    for (int cy : {-64, -1, 0, 63, 64, -100000}) {
      const CellIndex cell{cx, cy};
      const Eigen::Vector2d center = grid.CellCenter(cell);
      EXPECT_NEAR(center.x(), (cx + 0.5) * r, 1e-9);
      EXPECT_EQ(grid.WorldToCell(center), cell);
      EXPECT_EQ(grid.WorldToCell(center + Eigen::Vector2d(0.49 * r, -0.49 * r)), cell);
      EXPECT_EQ(grid.WorldToCell(center + Eigen::Vector2d(-0.49 * r, 0.49 * r)), cell);
    }
  }
}

TEST(OccupancyGridTest, TileIndexingFloorsNegativeCells) {
  EXPECT_EQ(OccupancyGrid::TileOf(0), 0);
  EXPECT_EQ(OccupancyGrid::TileOf(63), 0);
  EXPECT_EQ(OccupancyGrid::TileOf(64), 1);
  EXPECT_EQ(OccupancyGrid::TileOf(-1), -1);
  EXPECT_EQ(OccupancyGrid::TileOf(-64), -1);
  EXPECT_EQ(OccupancyGrid::TileOf(-65), -2);
  EXPECT_EQ(OccupancyGrid::OffsetInTile(-1), 63);
  EXPECT_EQ(OccupancyGrid::OffsetInTile(-64), 0);
  EXPECT_EQ(OccupancyGrid::OffsetInTile(65), 1);

  // Neighbours on either side of a tile border are distinct cells in distinct tiles.
  OccupancyGrid grid;
  ASSERT_TRUE(grid.Update({63, -1}, 1.0));
  ASSERT_TRUE(grid.Update({64, -1}, 2.0));
  ASSERT_TRUE(grid.Update({64, 0}, -1.0));
  EXPECT_NEAR(grid.LogOdds({63, -1}), 1.0, kQuantum);
  EXPECT_NEAR(grid.LogOdds({64, -1}), 2.0, kQuantum);
  EXPECT_NEAR(grid.LogOdds({64, 0}), -1.0, kQuantum);
  EXPECT_FALSE(grid.IsKnown({63, 0}));
  EXPECT_EQ(grid.tile_count(), 3);
}

TEST(OccupancyGridTest, GrowsOnDemandInAllFourDirections) {
  OccupancyGrid grid;
  EXPECT_FALSE(grid.KnownBounds().has_value());
  EXPECT_EQ(grid.tile_count(), 0);
  ASSERT_TRUE(grid.Update({0, 0}, 0.5));
  const CellIndex far[] = {{5000, 3}, {-5000, -7}, {11, 5000}, {-13, -5000}};
  double delta = 1.0;
  for (const CellIndex& cell : far) {
    ASSERT_TRUE(grid.Update(cell, delta));
    delta += 0.25;
  }
  // Everything written before each growth is still there.
  EXPECT_NEAR(grid.LogOdds({0, 0}), 0.5, kQuantum);
  delta = 1.0;
  for (const CellIndex& cell : far) {
    EXPECT_NEAR(grid.LogOdds(cell), delta, kQuantum) << cell.x << "," << cell.y;
    delta += 0.25;
  }
  EXPECT_FALSE(grid.IsKnown({5000, 5000}));
  EXPECT_FALSE(grid.IsKnown({-5000, 3}));
  EXPECT_EQ(grid.tile_count(), 5);
  ASSERT_TRUE(grid.KnownBounds().has_value());
  EXPECT_EQ(grid.KnownBounds()->min, (CellIndex{-5000, -5000}));
  EXPECT_EQ(grid.KnownBounds()->max, (CellIndex{5000, 5000}));
}

TEST(OccupancyGridTest, RefusesGrowthBeyondTheTileSlotLimit) {
  OccupancyGrid grid;
  ASSERT_TRUE(grid.Update({0, 0}, 1.0));
  EXPECT_FALSE(grid.Update({1 << 29, 1 << 29}, 1.0));
  EXPECT_FALSE(grid.Update({0, 1}, std::nan("")));
  EXPECT_EQ(grid.tile_count(), 1);
  EXPECT_EQ(grid.KnownBounds()->max, (CellIndex{0, 0}));
  EXPECT_NEAR(grid.LogOdds({0, 0}), 1.0, kQuantum);
}

TEST(OccupancyGridTest, UpdateClampsAndProbabilityFollowsLogOdds) {
  OccupancyGrid grid;
  const CellIndex cell{-3, 7};
  EXPECT_FLOAT_EQ(grid.Probability(cell), 0.5f);
  EXPECT_FLOAT_EQ(grid.LogOdds(cell), 0.0f);
  ASSERT_TRUE(grid.Update(cell, 0.85));
  EXPECT_TRUE(grid.IsKnown(cell));
  EXPECT_NEAR(grid.Probability(cell), 1.0 / (1.0 + std::exp(-0.85)), 1e-3);
  ASSERT_TRUE(grid.Update(cell, 100.0));
  EXPECT_FLOAT_EQ(grid.LogOdds(cell), 3.5f);
  ASSERT_TRUE(grid.Update(cell, 100.0));
  EXPECT_FLOAT_EQ(grid.LogOdds(cell), 3.5f);
  ASSERT_TRUE(grid.Update(cell, -1000.0));
  EXPECT_FLOAT_EQ(grid.LogOdds(cell), -2.0f);
  EXPECT_NEAR(grid.Probability(cell), 1.0 / (1.0 + std::exp(2.0)), 1e-4);
  // A cell that went back to log-odds 0 is known, at p = 0.5.
  ASSERT_TRUE(grid.Update(cell, 2.0));
  EXPECT_TRUE(grid.IsKnown(cell));
  EXPECT_FLOAT_EQ(grid.Probability(cell), 0.5f);
}

class RoomScanTest : public ::testing::Test {
 protected:
  const Pose2 robot_{0.125, 0.125, 0.0};  // centre of cell (2, 2)
  const double hit_ = OccupancyGridOptions().hit_log_odds;
  const double miss_ = OccupancyGridOptions().miss_log_odds;
};

TEST_F(RoomScanTest, MarksWallsOccupiedAndTheInsideFreeOncePerScan) {
  OccupancyGridOptions full_misses;  // the weak misses near walls have their own tests
  full_misses.miss_margin_m = 0.0;
  OccupancyGrid grid(full_misses);
  grid.InsertScan(RoomScan(robot_), robot_);

  // Every wall cell (corners aside) gets exactly one hit: the hit-first, once-per-scan rule
  // keeps grazing beams from eroding it.
  for (int y = kRoomSouthCell + 1; y < kRoomNorthCell; ++y) {
    EXPECT_NEAR(grid.LogOdds({kRoomEastCell, y}), hit_, kQuantum) << "east y=" << y;
    EXPECT_NEAR(grid.LogOdds({kRoomWestCell, y}), hit_, kQuantum) << "west y=" << y;
  }
  for (int x = kRoomWestCell + 1; x < kRoomEastCell; ++x) {
    EXPECT_NEAR(grid.LogOdds({x, kRoomNorthCell}), hit_, kQuantum) << "north x=" << x;
    EXPECT_NEAR(grid.LogOdds({x, kRoomSouthCell}), hit_, kQuantum) << "south x=" << x;
  }
  // Inside, within 1.3 m of the laser (beams < 1.2 cm apart there), every cell is
  // traversed and gets exactly one miss, the laser's own cell included.
  int checked = 0;
  for (int x = kRoomWestCell + 1; x < kRoomEastCell; ++x) {
    for (int y = kRoomSouthCell + 1; y < kRoomNorthCell; ++y) {
      if ((grid.CellCenter({x, y}) - robot_.translation()).norm() > 1.3) continue;
      EXPECT_NEAR(grid.LogOdds({x, y}), miss_, kQuantum) << x << "," << y;
      ++checked;
    }
  }
  EXPECT_GT(checked, 2000);
  EXPECT_NEAR(grid.LogOdds({2, 2}), miss_, kQuantum);
  // The cells straight ahead of the laser up to the east wall.
  for (int x = 3; x < kRoomEastCell; ++x) EXPECT_NEAR(grid.LogOdds({x, 2}), miss_, kQuantum) << x;
  // Nothing behind the walls was seen.
  EXPECT_FALSE(grid.IsKnown({kRoomEastCell + 1, 2}));
  EXPECT_FALSE(grid.IsKnown({2, kRoomNorthCell + 1}));
  EXPECT_FALSE(grid.IsKnown({kRoomWestCell - 1, 0}));
  EXPECT_FALSE(grid.IsKnown({0, kRoomSouthCell - 1}));
  ASSERT_TRUE(grid.KnownBounds().has_value());
  EXPECT_EQ(grid.KnownBounds()->min, (CellIndex{kRoomWestCell, kRoomSouthCell}));
  EXPECT_EQ(grid.KnownBounds()->max, (CellIndex{kRoomEastCell, kRoomNorthCell}));
}

TEST_F(RoomScanTest, RepeatedScansClampAtTheLimits) {
  OccupancyGrid grid;
  const LaserScan scan = RoomScan(robot_);
  for (int i = 0; i < 10; ++i) grid.InsertScan(scan, robot_);
  EXPECT_FLOAT_EQ(grid.LogOdds({kRoomEastCell, 2}), 3.5f);
  EXPECT_FLOAT_EQ(grid.LogOdds({kRoomWestCell, -5}), 3.5f);
  EXPECT_FLOAT_EQ(grid.LogOdds({10, 2}), -2.0f);
  EXPECT_FLOAT_EQ(grid.LogOdds({2, 2}), -2.0f);
}

TEST_F(RoomScanTest, WeightScalesTheLogOddsUpdate) {
  const LaserScan scan = RoomScan(robot_);
  OccupancyGrid half;
  half.InsertScan(scan, robot_, 0.5);
  EXPECT_NEAR(half.LogOdds({kRoomEastCell, 2}), 0.5 * hit_, kQuantum);
  EXPECT_NEAR(half.LogOdds({10, 2}), 0.5 * miss_, kQuantum);
  OccupancyGrid full;
  full.InsertScan(scan, robot_, 1.0);
  EXPECT_NEAR(half.LogOdds({kRoomNorthCell, 3}) * 2.0, full.LogOdds({kRoomNorthCell, 3}),
              2 * kQuantum);
  OccupancyGrid small;
  small.InsertScan(scan, robot_, 0.02);  // a typical normalised weight of 50 particles
  EXPECT_NEAR(small.LogOdds({kRoomEastCell, 2}), 0.02 * hit_, kQuantum);

  OccupancyGrid none;
  none.InsertScan(scan, robot_, 0.0);
  none.InsertScan(scan, robot_, -1.0);
  none.InsertScan(scan, robot_, std::nan(""));
  EXPECT_EQ(none.tile_count(), 0);
  EXPECT_FALSE(none.KnownBounds().has_value());
}

TEST_F(RoomScanTest, UsesTheLaserMountingOnTheRobot) {
  // Robot facing +y; the laser 0.1 m ahead of it, turned back to face +x: the laser sits at
  // (1.025, -0.375), the centre of cell (20, -8), looking along world +x.
  const Pose2 robot(1.025, -0.475, M_PI / 2);
  const Pose2 T_robot_laser(0.1, 0.0, -M_PI / 2);
  OccupancyGrid grid;
  grid.InsertScan(RoomScan(robot, T_robot_laser), robot);
  EXPECT_NEAR(grid.LogOdds({kRoomEastCell, -8}), hit_, kQuantum);
  EXPECT_NEAR(grid.LogOdds({kRoomWestCell, -8}), hit_, kQuantum);
  EXPECT_NEAR(grid.LogOdds({20, kRoomNorthCell}), hit_, kQuantum);
  EXPECT_NEAR(grid.LogOdds({20, -8}), miss_, kQuantum);
  EXPECT_NEAR(grid.LogOdds({30, -8}), miss_, kQuantum);
  EXPECT_EQ(grid.KnownBounds()->min, (CellIndex{kRoomWestCell, kRoomSouthCell}));
  EXPECT_EQ(grid.KnownBounds()->max, (CellIndex{kRoomEastCell, kRoomNorthCell}));
}

TEST(OccupancyGridScanTest, InvalidBeamsAreSkipped) {
  OccupancyGrid grid;
  LaserScan scan = SingleBeam(std::nanf(""), 8.0);
  scan.range_min_m = 0.1;
  scan.ranges_m.push_back(0.05f);  // below range_min
  scan.ranges_m.push_back(std::numeric_limits<float>::infinity());
  grid.InsertScan(scan, Pose2(0.025, 0.025, 0.0));
  EXPECT_EQ(grid.tile_count(), 0);
  EXPECT_FALSE(grid.KnownBounds().has_value());
}

TEST(OccupancyGridScanTest, NoReturnBeamsClearACappedDistanceWithoutAHit) {
  const Pose2 robot(0.025, 0.025, 0.0);  // cell (0, 0), beam along +x
  OccupancyGrid grid;
  grid.InsertScan(SingleBeam(8.0f, 8.0), robot);  // reading at range_max: no return
  // Default no_return_clear_m = 5 m: cells 0..100 free (5.025 m is in cell 100), no hit.
  for (int x = 0; x <= 100; ++x) {
    ASSERT_TRUE(grid.IsKnown({x, 0})) << x;
    EXPECT_LT(grid.LogOdds({x, 0}), 0.0f) << x;
  }
  EXPECT_FALSE(grid.IsKnown({101, 0}));
  EXPECT_FALSE(grid.IsKnown({159, 0}));

  // A return beyond max_range_m (30 m) but below range_max is treated the same way.
  OccupancyGrid far;
  far.InsertScan(SingleBeam(50.0f, 80.0), robot);
  EXPECT_LT(far.LogOdds({100, 0}), 0.0f);
  EXPECT_FALSE(far.IsKnown({101, 0}));
  EXPECT_FALSE(far.IsKnown({1000, 0}));

  OccupancyGridOptions no_clearing;
  no_clearing.no_return_clear_m = 0.0;
  OccupancyGrid none(no_clearing);
  none.InsertScan(SingleBeam(8.0f, 8.0), robot);
  EXPECT_EQ(none.tile_count(), 0);

  OccupancyGridOptions to_range_max;
  to_range_max.no_return_clear_m = std::numeric_limits<double>::infinity();
  OccupancyGrid full(to_range_max);
  full.InsertScan(SingleBeam(8.0f, 8.0), robot);
  EXPECT_LT(full.LogOdds({160, 0}), 0.0f);  // 8.025 m
  EXPECT_FALSE(full.IsKnown({161, 0}));
}

TEST(OccupancyGridScanTest, HitEndsInTheCellOfTheReading) {
  OccupancyGrid grid;
  grid.InsertScan(SingleBeam(1.0f, 8.0), Pose2(0.025, 0.025, 0.0));  // end at x = 1.025
  EXPECT_NEAR(grid.LogOdds({20, 0}), 0.85, kQuantum);
  // The default margin: the last 0.25 m before a head-on hit get a quarter of the miss.
  EXPECT_NEAR(grid.LogOdds({19, 0}), -0.1, kQuantum);
  EXPECT_NEAR(grid.LogOdds({14, 0}), -0.4, kQuantum);
  EXPECT_FALSE(grid.IsKnown({21, 0}));
  grid.InsertScan(SingleBeam(1.0f, 8.0), Pose2(std::nan(""), 0.0, 0.0));  // ignored
  EXPECT_NEAR(grid.LogOdds({20, 0}), 0.85, kQuantum);
}

// A fan of beams from (0, 0.525) along +x, 2° to 30° up, ending on the line y = wall_y.
LaserScan GrazingFan(double wall_y) {
  LaserScan scan;
  scan.angle_min_rad = 2.0 * M_PI / 180.0;
  scan.angle_increment_rad = 0.5 * M_PI / 180.0;
  scan.range_max_m = 30.0;
  for (double a = scan.angle_min_rad; a < 30.0 * M_PI / 180.0; a += scan.angle_increment_rad)
    scan.ranges_m.push_back(static_cast<float>((wall_y - 0.525) / std::sin(a)));
  return scan;
}

TEST(OccupancyGridScanTest, MissMarginKeepsAWallThatGrazingBeamsPassANearbyPassBehind) {
  // A wall mapped in cell row 20 (y in [1.00, 1.05)); a later pass, 4 cm off, sees it in
  // row 21, and its grazing beams cross row 20 for metres. Full misses erase the wall
  // there; the margin's weak misses keep it.
  const Pose2 robot(0.0, 0.525, 0.0);
  OccupancyGridOptions with_margin;
  with_margin.miss_margin_m = 0.2;
  with_margin.miss_margin_scale = 0.25;
  OccupancyGridOptions without_margin;
  without_margin.miss_margin_m = 0.0;
  for (const bool margin : {true, false}) {
    OccupancyGrid grid(margin ? with_margin : without_margin);
    for (int x = 0; x < 300; ++x) grid.Update({x, 20}, 3.5);
    for (int k = 0; k < 10; ++k) grid.InsertScan(GrazingFan(1.065), robot);
    int occupied = 0, crossed = 0, second_wall = 0;
    for (int x = 20; x < 200; ++x) {  // 1 to 10 m along the wall
      if (grid.Probability({x, 21}) >= 0.65f) ++second_wall;
      if (grid.LogOdds({x, 20}) == 3.5f) continue;
      ++crossed;
      if (grid.Probability({x, 20}) >= 0.65f) ++occupied;
    }
    ASSERT_GT(crossed, 100) << margin;
    if (margin)
      EXPECT_EQ(occupied, crossed);
    else
      EXPECT_LT(occupied, crossed / 4);
    EXPECT_GT(second_wall, 20) << margin;
  }
}

TEST(OccupancyGridScanTest, MissMarginWeakensOnlyTheCellsNearTheHit) {
  // One beam, no neighbours: taken as head-on, so the margin is miss_margin_m long.
  OccupancyGridOptions options;
  options.miss_margin_m = 0.2;
  options.miss_margin_scale = 0.25;
  OccupancyGrid grid(options);
  grid.InsertScan(SingleBeam(2.0f, 8.0), Pose2(0.025, 0.025, 0.0));  // end at x = 2.025
  EXPECT_NEAR(grid.LogOdds({40, 0}), 0.85, kQuantum);
  for (int x = 0; x <= 35; ++x) EXPECT_NEAR(grid.LogOdds({x, 0}), -0.4, kQuantum) << x;
  for (int x = 36; x <= 39; ++x) EXPECT_NEAR(grid.LogOdds({x, 0}), -0.1, kQuantum) << x;
}

TEST(OccupancyGridOptionsTest, MissMarginIsValidated) {
  std::string why;
  OccupancyGridOptions options;
  options.miss_margin_m = -0.1;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("miss_margin_m"), std::string::npos);
  options.miss_margin_m = std::nan("");
  EXPECT_FALSE(options.IsValid(&why));
  options = OccupancyGridOptions();
  options.miss_margin_scale = 0.0;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("miss_margin_scale"), std::string::npos);
  options.miss_margin_scale = 1.5;
  EXPECT_FALSE(options.IsValid(&why));
}

TEST(OccupancyGridTest, CloneSharesTilesCopyOnWrite) {
  OccupancyGrid grid;
  ASSERT_TRUE(grid.Update({1, 1}, 1.0));
  ASSERT_TRUE(grid.Update({200, 1}, 1.0));
  OccupancyGrid clone = grid.Clone();
  EXPECT_NEAR(clone.LogOdds({1, 1}), 1.0, kQuantum);
  EXPECT_EQ(clone.tile_count(), 2);
  EXPECT_EQ(clone.TileData(0, 0), grid.TileData(0, 0));  // shared until written

  ASSERT_TRUE(clone.Update({1, 1}, 1.0));
  EXPECT_NEAR(clone.LogOdds({1, 1}), 2.0, kQuantum);
  EXPECT_NEAR(grid.LogOdds({1, 1}), 1.0, kQuantum);
  EXPECT_NE(clone.TileData(0, 0), grid.TileData(0, 0));
  EXPECT_EQ(clone.TileData(3, 0), grid.TileData(3, 0));  // the untouched tile stays shared

  grid.InsertScan(SingleBeam(1.0f, 8.0), Pose2(10.025, 0.025, 0.0));
  EXPECT_NEAR(grid.LogOdds({220, 0}), 0.85, kQuantum);
  EXPECT_FALSE(clone.IsKnown({220, 0}));
  EXPECT_FALSE(clone.IsKnown({210, 0}));
}

TEST(OccupancyGridTest, ToMapImageUsesMapServerValues) {
  OccupancyGrid grid;
  ASSERT_TRUE(grid.Update({0, 0}, 3.0));   // occupied
  ASSERT_TRUE(grid.Update({1, 0}, -1.5));  // free (p = 0.18)
  ASSERT_TRUE(grid.Update({2, 0}, 0.1));   // known but undecided (p = 0.52)
  ASSERT_TRUE(grid.Update({0, 2}, 1.0));   // occupied (p = 0.73)
  ASSERT_TRUE(grid.Update({2, 2}, -1.0));  // p = 0.27: not free at free_thresh 0.196
  MapImage map = grid.ToMapImage();
  ASSERT_EQ(map.image.rows, 3);
  ASSERT_EQ(map.image.cols, 3);
  ASSERT_EQ(map.image.type(), CV_8UC1);
  EXPECT_DOUBLE_EQ(map.resolution_m, 0.05);
  EXPECT_DOUBLE_EQ(map.origin.x, 0.0);
  EXPECT_DOUBLE_EQ(map.origin.y, 0.0);
  // Row 0 is the top: cell y = 2.
  EXPECT_EQ(map.image.at<std::uint8_t>(2, 0), 0);
  EXPECT_EQ(map.image.at<std::uint8_t>(2, 1), 254);
  EXPECT_EQ(map.image.at<std::uint8_t>(2, 2), 205);
  EXPECT_EQ(map.image.at<std::uint8_t>(0, 0), 0);
  EXPECT_EQ(map.image.at<std::uint8_t>(0, 2), 205);
  EXPECT_EQ(map.image.at<std::uint8_t>(1, 1), 205);  // unknown

  MapExportOptions options;
  options.free_thresh = 0.3;
  options.margin_cells = 2;
  map = grid.ToMapImage(options);
  ASSERT_EQ(map.image.rows, 7);
  ASSERT_EQ(map.image.cols, 7);
  EXPECT_NEAR(map.origin.x, -0.1, 1e-12);
  EXPECT_NEAR(map.origin.y, -0.1, 1e-12);
  EXPECT_DOUBLE_EQ(map.free_thresh, 0.3);
  EXPECT_EQ(map.image.at<std::uint8_t>(2, 4), 254);  // cell (2, 2) now free
  EXPECT_EQ(map.image.at<std::uint8_t>(4, 2), 0);    // cell (0, 2)
  EXPECT_EQ(map.image.at<std::uint8_t>(0, 0), 205);  // margin
}

TEST(OccupancyGridTest, ToMapImageSpansTilesAndNegativeCells) {
  OccupancyGrid grid;
  ASSERT_TRUE(grid.Update({-70, -3}, 3.0));
  ASSERT_TRUE(grid.Update({70, 5}, -3.0));
  const MapImage map = grid.ToMapImage();
  ASSERT_EQ(map.image.cols, 141);
  ASSERT_EQ(map.image.rows, 9);
  EXPECT_NEAR(map.origin.x, -70 * 0.05, 1e-12);
  EXPECT_NEAR(map.origin.y, -3 * 0.05, 1e-12);
  EXPECT_EQ(map.image.at<std::uint8_t>(8, 0), 0);
  EXPECT_EQ(map.image.at<std::uint8_t>(0, 140), 254);
  EXPECT_EQ(cv::countNonZero(map.image == 205), 141 * 9 - 2);

  OccupancyGrid huge;
  ASSERT_TRUE(huge.Update({0, 0}, 1.0));
  ASSERT_TRUE(huge.Update({kMaxMapImageSide, 0}, 1.0));
  EXPECT_TRUE(huge.ToMapImage().image.empty());

  const MapImage empty = OccupancyGrid().ToMapImage();
  ASSERT_EQ(empty.image.rows, 1);
  ASSERT_EQ(empty.image.cols, 1);
  EXPECT_EQ(empty.image.at<std::uint8_t>(0, 0), 205);
}

TEST_F(RoomScanTest, ToMapImageOfTheRoom) {
  OccupancyGrid grid;
  const LaserScan scan = RoomScan(robot_);
  for (int i = 0; i < 5; ++i) grid.InsertScan(scan, robot_);  // free: 5 · -0.4 → p = 0.12
  const MapImage map = grid.ToMapImage();
  ASSERT_EQ(map.image.cols, kRoomEastCell - kRoomWestCell + 1);
  ASSERT_EQ(map.image.rows, kRoomNorthCell - kRoomSouthCell + 1);
  const auto pixel = [&map](int x, int y) {
    return map.image.at<std::uint8_t>(kRoomNorthCell - y, x - kRoomWestCell);
  };
  EXPECT_EQ(pixel(kRoomEastCell, 2), 0);
  EXPECT_EQ(pixel(5, kRoomSouthCell), 0);
  EXPECT_EQ(pixel(2, 2), 254);
  EXPECT_EQ(pixel(-20, 10), 254);
}

}  // namespace
}  // namespace hslam::mapping
