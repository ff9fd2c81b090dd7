#include "mapping/local_distance_map.h"

#include <gtest/gtest.h>

#include "tests/testing/synthetic_room.h"

namespace hslam::mapping {
namespace {

using testing::kRoomEast;
using testing::kRoomEastCell;
using testing::kRoomNorthCell;
using testing::kRoomSouthCell;
using testing::kRoomWestCell;

OccupancyGrid RoomGrid() {
  OccupancyGrid grid;
  for (int x = kRoomWestCell; x <= kRoomEastCell; ++x) {
    EXPECT_TRUE(grid.Update({x, kRoomSouthCell}, 3.0));
    EXPECT_TRUE(grid.Update({x, kRoomNorthCell}, 3.0));
  }
  for (int y = kRoomSouthCell; y <= kRoomNorthCell; ++y) {
    EXPECT_TRUE(grid.Update({kRoomWestCell, y}, 3.0));
    EXPECT_TRUE(grid.Update({kRoomEastCell, y}, 3.0));
  }
  return grid;
}

TEST(LocalDistanceMapTest, DistanceAndGradientNearAWallAreGeometric) {
  const OccupancyGrid grid = RoomGrid();
  LocalDistanceMap map;
  EXPECT_GT(map.Build(grid, Eigen::Vector2d(0.0, 0.0)), 200);
  // 0.3 m west of the east wall, away from corners: distance 0.3, gradient pointing west.
  for (double offset : {0.1, 0.3, 0.5}) {
    Eigen::Vector2d gradient;
    const double d = map.DistanceAndGradient(Eigen::Vector2d(kRoomEast - offset, 0.03), &gradient);
    // The 3×3 chamfer mask measures axis-aligned distances 4.5 % short.
    EXPECT_NEAR(d, offset, 0.05 * offset + 0.005) << offset;
    EXPECT_NEAR(gradient.x(), -1.0, 0.05) << offset;
    EXPECT_NEAR(gradient.y(), 0.0, 0.05) << offset;
  }
  // On the wall: zero; far from everything: clipped at max_distance_m.
  EXPECT_NEAR(map.Distance(Eigen::Vector2d(kRoomEast, 0.0)), 0.0, 1e-6);
  EXPECT_DOUBLE_EQ(map.Distance(Eigen::Vector2d(1e3, 0.0)), map.options().max_distance_m);
}

TEST(LocalDistanceMapTest, BoxWindowAgreesWithSquareWindow) {
  const OccupancyGrid grid = RoomGrid();
  LocalDistanceMap square, box;
  square.Build(grid, Eigen::Vector2d(0.0, 0.0));
  box.Build(grid, Eigen::Vector2d(1.0, -1.0), Eigen::Vector2d(2.5, 1.0));
  for (double y = -0.9; y <= 0.9; y += 0.13)
    EXPECT_NEAR(box.Distance({1.7, y}), square.Distance({1.7, y}), 1e-6) << y;
  EXPECT_FALSE(box.Contains({0.0, 0.0}));
  EXPECT_TRUE(box.Contains({1.7, 0.0}));
}

TEST(LocalDistanceMapTest, EmptyGridGivesMaxDistanceEverywhere) {
  OccupancyGrid grid;
  LocalDistanceMap map;
  EXPECT_EQ(map.Build(grid, Eigen::Vector2d(0.0, 0.0)), 0);
  Eigen::Vector2d gradient;
  EXPECT_DOUBLE_EQ(map.DistanceAndGradient({0.2, 0.1}, &gradient), map.options().max_distance_m);
  EXPECT_EQ(gradient, Eigen::Vector2d::Zero());
}

TEST(LocalDistanceMapTest, InvalidOptionsAreRejected) {
  LocalDistanceMapOptions options;
  options.max_distance_m = 0.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("max_distance_m"), std::string::npos);
}

}  // namespace
}  // namespace hslam::mapping
