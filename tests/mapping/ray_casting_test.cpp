#include "mapping/ray_casting.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace hslam::mapping {
namespace {

using Cells = std::vector<CellIndex>;

std::string Print(const Cells& cells) {
  std::string out;
  for (const CellIndex& c : cells)
    out += "(" + std::to_string(c.x) + "," + std::to_string(c.y) + ")";
  return out;
}

Cells Shifted(Cells cells, int dx, int dy) {
  for (CellIndex& c : cells) c = {c.x + dx, c.y + dy};
  return cells;
}

// A line of slope 2/5 in each octant. Along the major axis the true line passes k·2/5,
// never exactly between two cells, so the nearest cells are unique:
// minor = round(0, 0.4, 0.8, 1.2, 1.6, 2) = 0 0 1 1 2 2.
struct OctantCase {
  CellIndex to;
  Cells cells;
};
const OctantCase kOctants[] = {
    {{5, 2}, {{0, 0}, {1, 0}, {2, 1}, {3, 1}, {4, 2}, {5, 2}}},
    {{2, 5}, {{0, 0}, {0, 1}, {1, 2}, {1, 3}, {2, 4}, {2, 5}}},
    {{-2, 5}, {{0, 0}, {0, 1}, {-1, 2}, {-1, 3}, {-2, 4}, {-2, 5}}},
    {{-5, 2}, {{0, 0}, {-1, 0}, {-2, 1}, {-3, 1}, {-4, 2}, {-5, 2}}},
    {{-5, -2}, {{0, 0}, {-1, 0}, {-2, -1}, {-3, -1}, {-4, -2}, {-5, -2}}},
    {{-2, -5}, {{0, 0}, {0, -1}, {-1, -2}, {-1, -3}, {-2, -4}, {-2, -5}}},
    {{2, -5}, {{0, 0}, {0, -1}, {1, -2}, {1, -3}, {2, -4}, {2, -5}}},
    {{5, -2}, {{0, 0}, {1, 0}, {2, -1}, {3, -1}, {4, -2}, {5, -2}}},
};

TEST(TraceLineTest, MatchesHandListedCellsInAllOctants) {
  for (const OctantCase& octant : kOctants) {
    EXPECT_EQ(LineCells({0, 0}, octant.to), octant.cells)
        << "to (" << octant.to.x << "," << octant.to.y
        << "): " << Print(LineCells({0, 0}, octant.to));
    // Anywhere on the grid, negative cells included.
    const Cells shifted = Shifted(octant.cells, -70, 33);
    EXPECT_EQ(LineCells({-70, 33}, {octant.to.x - 70, octant.to.y + 33}), shifted);
    // Backwards: the same cells in reverse (no ties on these lines).
    const Cells reversed(octant.cells.rbegin(), octant.cells.rend());
    EXPECT_EQ(LineCells(octant.to, {0, 0}), reversed) << Print(LineCells(octant.to, {0, 0}));
  }
}

TEST(TraceLineTest, AxisAlignedDiagonalAndSinglePointLines) {
  EXPECT_EQ(LineCells({2, 3}, {2, 3}), (Cells{{2, 3}}));
  EXPECT_EQ(LineCells({-1, 4}, {3, 4}), (Cells{{-1, 4}, {0, 4}, {1, 4}, {2, 4}, {3, 4}}));
  EXPECT_EQ(LineCells({3, 4}, {-1, 4}), (Cells{{3, 4}, {2, 4}, {1, 4}, {0, 4}, {-1, 4}}));
  EXPECT_EQ(LineCells({0, 1}, {0, -2}), (Cells{{0, 1}, {0, 0}, {0, -1}, {0, -2}}));
  EXPECT_EQ(LineCells({0, 0}, {3, 3}), (Cells{{0, 0}, {1, 1}, {2, 2}, {3, 3}}));
  EXPECT_EQ(LineCells({0, 0}, {-3, 3}), (Cells{{0, 0}, {-1, 1}, {-2, 2}, {-3, 3}}));
  EXPECT_EQ(LineCells({1, -1}, {-1, -3}), (Cells{{1, -1}, {0, -2}, {-1, -3}}));
}

TEST(TraceLineTest, EveryCellIsANeighbourNearestTheLine) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> coordinate(-300, 300);
  for (int trial = 0; trial < 500; ++trial) {
    const CellIndex a{coordinate(rng), coordinate(rng)};
    const CellIndex b{coordinate(rng), coordinate(rng)};
    const Cells cells = LineCells(a, b);
    const int dx = b.x - a.x, dy = b.y - a.y;
    ASSERT_EQ(static_cast<int>(cells.size()), std::max(std::abs(dx), std::abs(dy)) + 1);
    ASSERT_EQ(cells.front(), a);
    ASSERT_EQ(cells.back(), b);
    const double length = std::hypot(dx, dy);
    for (std::size_t i = 0; i < cells.size(); ++i) {
      if (i > 0) {
        ASSERT_LE(std::abs(cells[i].x - cells[i - 1].x), 1);
        ASSERT_LE(std::abs(cells[i].y - cells[i - 1].y), 1);
      }
      if (length == 0.0) continue;
      // Offset from the line along the minor axis is at most half a cell.
      const double cross = std::abs(double(cells[i].x - a.x) * dy - double(cells[i].y - a.y) * dx);
      ASSERT_LE(cross / std::max(std::abs(dx), std::abs(dy)), 0.5 + 1e-9);
    }
  }
}

TEST(TraceLineTest, BoolVisitorStopsTheWalk) {
  Cells visited;
  TraceLine(0, 0, 10, 0, [&visited](int x, int y) {
    visited.push_back({x, y});
    return x < 3;
  });
  EXPECT_EQ(visited, (Cells{{0, 0}, {1, 0}, {2, 0}, {3, 0}}));
}

// A wall along cell column x = 40 (world x in [2.0, 2.05)) for |y| <= 100 cells.
OccupancyGrid EastWallGrid() {
  OccupancyGrid grid;
  for (int y = -100; y <= 100; ++y) grid.Update({40, y}, 3.0);
  return grid;
}

TEST(CastRayTest, RecoversTheDistanceToAWallWithinACell) {
  const OccupancyGrid grid = EastWallGrid();
  const Eigen::Vector2d origin(0.125, 0.125);
  RayCastResult ray = CastRay(grid, origin, 0.0, 10.0);
  ASSERT_TRUE(ray.hit);
  EXPECT_EQ(ray.cell, (CellIndex{40, 2}));
  EXPECT_NEAR(ray.range_m, 2.025 - 0.125, 1e-9);  // the middle of the wall cell
  for (double degrees = -60.0; degrees <= 60.0; degrees += 7.5) {
    const double angle = degrees * M_PI / 180.0;
    ray = CastRay(grid, origin, angle, 10.0);
    ASSERT_TRUE(ray.hit) << degrees;
    EXPECT_EQ(ray.cell.x, 40) << degrees;
    EXPECT_NEAR(ray.range_m, (2.025 - 0.125) / std::cos(angle), 0.05) << degrees;
  }
  // Away from the wall: nothing within range.
  ray = CastRay(grid, origin, M_PI, 10.0);
  EXPECT_FALSE(ray.hit);
  EXPECT_DOUBLE_EQ(ray.range_m, 10.0);
  ray = CastRay(grid, origin, 0.0, 1.5);
  EXPECT_FALSE(ray.hit);
  EXPECT_DOUBLE_EQ(ray.range_m, 1.5);
}

TEST(CastRayTest, UnknownAndFreeCellsDoNotStopTheRay) {
  OccupancyGrid grid = EastWallGrid();
  for (int x = 0; x < 40; ++x) grid.Update({x, 2}, -2.0);  // free corridor
  grid.Update({20, 3}, 0.2);                               // p = 0.55 < 0.65: not occupied
  EXPECT_NEAR(CastRay(grid, {0.125, 0.125}, 0.0, 10.0).range_m, 1.9, 1e-9);
  EXPECT_NEAR(CastRay(grid, {0.125, 0.175}, 0.0, 10.0).range_m, 1.9, 1e-9);
  // A lower threshold makes the weak cell a wall.
  const RayCastResult ray = CastRay(grid, {0.125, 0.175}, 0.0, 10.0, 0.52);
  ASSERT_TRUE(ray.hit);
  EXPECT_EQ(ray.cell, (CellIndex{20, 3}));
  EXPECT_FALSE(CastRay(OccupancyGrid(), {0.0, 0.0}, 1.0, 30.0).hit);
}

TEST(CastRayTest, StartingInsideAWallHitsAtZero) {
  const OccupancyGrid grid = EastWallGrid();
  const RayCastResult ray = CastRay(grid, {2.01, 0.0}, 0.3, 10.0);
  ASSERT_TRUE(ray.hit);
  EXPECT_DOUBLE_EQ(ray.range_m, 0.0);
}

TEST(CastRayTest, DoesNotLeakThroughADiagonalWall) {
  // An 8-connected anti-diagonal wall: cells (k, -k) touch only at corners. A Bresenham
  // ray can slip through such a wall; the cell traversal must not.
  OccupancyGrid grid;
  TraceLine(-40, 40, 40, -40, [&grid](int x, int y) { grid.Update({x, y}, 3.0); });
  const Eigen::Vector2d origin(-0.3, -0.4);
  for (double degrees = 0.0; degrees <= 90.0; degrees += 0.25) {
    const RayCastResult ray = CastRay(grid, origin, degrees * M_PI / 180.0, 5.0);
    ASSERT_TRUE(ray.hit) << degrees;
    EXPECT_EQ(ray.cell.x + ray.cell.y, 0) << degrees;
    EXPECT_LT(ray.range_m, 0.8) << degrees;
  }
}

TEST(CastScanTest, VirtualScanOfABox) {
  // A box of walls at cell rows/columns ±20 around the origin.
  OccupancyGrid grid;
  for (int k = -20; k <= 20; ++k) {
    grid.Update({20, k}, 3.0);
    grid.Update({-20, k}, 3.0);
    grid.Update({k, 20}, 3.0);
    grid.Update({k, -20}, 3.0);
  }
  LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 2;
  scan.range_max_m = 8.0;
  scan.ranges_m.assign(3, 0.0f);
  const Pose2 laser(0.025, 0.025, M_PI / 2);  // cell (0, 0), looking along +y
  std::vector<float> ranges;
  CastScan(grid, laser, scan, 30.0, &ranges);
  ASSERT_EQ(ranges.size(), 3u);
  EXPECT_NEAR(ranges[0], 1.0, 1e-6);  // bearing -90°: world +x, wall middle at 1.025
  EXPECT_NEAR(ranges[1], 1.0, 1e-6);  // ahead: world +y
  EXPECT_NEAR(ranges[2], 1.0, 1e-6);  // world -x: wall middle at -0.975
  // Nothing within 0.5 m: no-returns at range_max.
  CastScan(grid, laser, scan, 0.5, &ranges);
  EXPECT_FLOAT_EQ(ranges[1], 8.0f);
}

}  // namespace
}  // namespace hslam::mapping
