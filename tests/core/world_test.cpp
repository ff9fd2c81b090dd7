#include "core/world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>
#include <string>
#include <tuple>
#include <vector>

#include "core/builtin_worlds.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// A 10 x 10 world of 0.1 m cells over [0, 1] x [0, 1]; (ix, iy) counts from the lower left.
World TinyWorld(const std::vector<std::pair<int, int>>& walls) {
  cv::Mat cells(10, 10, CV_8UC1, cv::Scalar(World::kFreeCell));
  for (const auto& [ix, iy] : walls) cells.at<std::uint8_t>(9 - iy, ix) = World::kWallCell;
  return World(cells, 0.1, Eigen::Vector2d::Zero());
}

World WallColumnWorld() {  // a wall filling column 7: x in [0.7, 0.8]
  std::vector<std::pair<int, int>> walls;
  for (int iy = 0; iy < 10; ++iy) walls.emplace_back(7, iy);
  return TinyWorld(walls);
}

TEST(WorldTest, RowZeroIsTheTopOfTheWorld) {
  cv::Mat cells(3, 4, CV_8UC1, cv::Scalar(World::kFreeCell));
  cells.at<std::uint8_t>(0, 0) = World::kWallCell;  // top-left pixel
  const World world(cells, 0.5, Eigen::Vector2d(1.0, 2.0));
  EXPECT_DOUBLE_EQ(world.width_m(), 2.0);
  EXPECT_DOUBLE_EQ(world.height_m(), 1.5);
  EXPECT_TRUE(world.IsOccupied(1.25, 3.25));   // x in [1, 1.5], y in [3, 3.5]
  EXPECT_FALSE(world.IsOccupied(1.25, 2.25));  // bottom-left pixel
  EXPECT_FALSE(world.IsOccupied(0.5, 3.25));   // outside: free
  EXPECT_TRUE(world.Contains(2.9, 3.4));
  EXPECT_FALSE(world.Contains(3.1, 3.4));
}

TEST(WorldTest, CastRayHitsHandComputedDistances) {
  const World world = WallColumnWorld();
  const Eigen::Vector2d origin(0.25, 0.55);
  EXPECT_NEAR(world.CastRay(origin, 0.0, 5.0), 0.45, 1e-12);
  EXPECT_NEAR(world.CastRay(origin, M_PI / 6, 5.0), 0.45 / std::cos(M_PI / 6), 1e-12);
  EXPECT_NEAR(world.CastRay(origin, -M_PI / 6, 5.0), 0.45 / std::cos(M_PI / 6), 1e-12);
  EXPECT_EQ(world.CastRay(origin, M_PI, 5.0), kInf);      // leaves the raster
  EXPECT_EQ(world.CastRay(origin, M_PI / 2, 5.0), kInf);  // parallel to the wall
  // From outside the raster the ray enters it and goes on to the wall.
  EXPECT_NEAR(world.CastRay(Eigen::Vector2d(-0.5, 0.55), 0.0, 5.0), 1.2, 1e-12);
  EXPECT_EQ(world.CastRay(Eigen::Vector2d(-0.5, 0.55), M_PI, 5.0), kInf);
  EXPECT_EQ(world.CastRay(Eigen::Vector2d(-0.5, 1.5), 0.0, 5.0), kInf);  // misses the box
  // Starting inside a wall gives 0.
  EXPECT_EQ(world.CastRay(Eigen::Vector2d(0.75, 0.3), 1.0, 5.0), 0.0);
}

TEST(WorldTest, CastRayRespectsMaxRange) {
  const World world = WallColumnWorld();
  const Eigen::Vector2d origin(0.25, 0.55);
  EXPECT_EQ(world.CastRay(origin, 0.0, 0.44), kInf);
  EXPECT_NEAR(world.CastRay(origin, 0.0, 0.46), 0.45, 1e-12);
  EXPECT_EQ(World().CastRay(origin, 0.0, 10.0), kInf);  // empty world
}

TEST(WorldTest, CastRayCatchesAGrazedCellCorner) {
  // One wall cell, [0.5, 0.6] x [0.2, 0.3]. The ray enters it through its bottom edge at
  // (0.59, 0.2) and leaves 1 cm later: a fixed-step march would step over it.
  const World world = TinyWorld({{5, 2}});
  const Eigen::Vector2d origin(0.05, 0.15);
  const double angle = std::atan2(0.05, 0.54);
  EXPECT_NEAR(world.CastRay(origin, angle, 5.0), std::hypot(0.54, 0.05), 1e-12);
  EXPECT_EQ(world.CastRay(origin, angle - 0.02, 5.0), kInf);
}

// Reference: the entry distance of the ray into each wall cell's box, minimised.
double BruteForceRay(const World& world, const Eigen::Vector2d& origin, double angle,
                     double max_range) {
  const double dx = std::cos(angle);
  const double dy = std::sin(angle);
  double best = kInf;
  for (int row = 0; row < world.height_cells(); ++row) {
    for (int col = 0; col < world.width_cells(); ++col) {
      if (world.cells().at<std::uint8_t>(row, col) != World::kWallCell) continue;
      const double x0 = world.origin().x() + col * world.resolution_m();
      const double y0 =
          world.origin().y() + (world.height_cells() - 1 - row) * world.resolution_m();
      const double x1 = x0 + world.resolution_m();
      const double y1 = y0 + world.resolution_m();
      double t_in = 0.0;
      double t_out = kInf;
      for (const auto& [o, d, lo, hi] :
           {std::tuple{origin.x(), dx, x0, x1}, std::tuple{origin.y(), dy, y0, y1}}) {
        if (d == 0.0) {
          if (o < lo || o >= hi) t_out = -1.0;
          continue;
        }
        const double a = (lo - o) / d;
        const double b = (hi - o) / d;
        t_in = std::max(t_in, std::min(a, b));
        t_out = std::min(t_out, std::max(a, b));
      }
      if (t_in <= t_out) best = std::min(best, t_in);
    }
  }
  return best <= max_range ? best : kInf;
}

TEST(WorldTest, CastRayMatchesBruteForceOnRandomWorlds) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 5; ++trial) {
    cv::Mat cells(20, 30, CV_8UC1, cv::Scalar(World::kFreeCell));
    for (int row = 0; row < cells.rows; ++row)
      for (int col = 0; col < cells.cols; ++col)
        if (unit(rng) < 0.12) cells.at<std::uint8_t>(row, col) = World::kWallCell;
    const World world(cells, 0.07, Eigen::Vector2d(-1.0, 0.5));
    for (int ray = 0; ray < 400; ++ray) {
      // Origins partly outside the raster, so the entry clipping is exercised too.
      const Eigen::Vector2d origin(-1.3 + 2.7 * unit(rng), 0.2 + 2.0 * unit(rng));
      const double angle = 2.0 * M_PI * unit(rng);
      const double max_range = 3.0 * unit(rng);
      const double expected = BruteForceRay(world, origin, angle, max_range);
      const double actual = world.CastRay(origin, angle, max_range);
      if (std::isinf(expected)) {
        EXPECT_EQ(actual, kInf) << "origin " << origin.transpose() << " angle " << angle;
      } else {
        EXPECT_NEAR(actual, expected, 1e-9)
            << "origin " << origin.transpose() << " angle " << angle;
      }
    }
  }
}

TEST(WorldTest, ClearanceIsTheDistanceToTheNearestWallCell) {
  const World world = WallColumnWorld();
  EXPECT_NEAR(world.ClearanceM(0.25, 0.55, 1.0), 0.45, 1e-12);
  EXPECT_NEAR(world.ClearanceM(0.95, 0.55, 1.0), 0.15, 1e-12);
  EXPECT_DOUBLE_EQ(world.ClearanceM(0.25, 0.55, 0.3), 0.3);  // capped
  EXPECT_DOUBLE_EQ(world.ClearanceM(0.75, 0.55, 1.0), 0.0);  // inside the wall
}

TEST(WorldTest, FromImageReadsBlackAsWall) {
  testing::TemporaryDirectory dir;
  cv::Mat image(4, 6, CV_8UC1, cv::Scalar(255));
  image.at<std::uint8_t>(0, 5) = 0;
  image.at<std::uint8_t>(3, 0) = 127;  // still dark: a wall
  image.at<std::uint8_t>(3, 1) = 128;  // free
  for (const std::string name : {"w.png", "w.pgm"}) {
    ASSERT_TRUE(cv::imwrite(dir.File(name), image));
    World world;
    ASSERT_TRUE(World::FromImage(dir.File(name), 0.5, &world).ok()) << name;
    EXPECT_EQ(world.width_cells(), 6);
    EXPECT_EQ(world.height_cells(), 4);
    EXPECT_TRUE(world.IsOccupied(2.75, 1.75));  // top-right pixel
    EXPECT_TRUE(world.IsOccupied(0.25, 0.25));
    EXPECT_FALSE(world.IsOccupied(0.75, 0.25));
    const cv::Mat map = world.ToMapServerImage();
    EXPECT_EQ(map.at<std::uint8_t>(0, 5), 0);
    EXPECT_EQ(map.at<std::uint8_t>(3, 1), 254);
  }
}

TEST(WorldTest, FromImageRejectsBadInput) {
  testing::TemporaryDirectory dir;
  World world;
  EXPECT_FALSE(World::FromImage(dir.File("missing.png"), 0.05, &world).ok());
  testing::WriteTextFile(dir.File("garbage.png"), "not an image");
  const Status garbage = World::FromImage(dir.File("garbage.png"), 0.05, &world);
  EXPECT_EQ(garbage.code(), Status::Code::kInvalidInput);
  EXPECT_NE(garbage.message().find("garbage.png"), std::string::npos);
  testing::WriteTextFile(dir.File("map.yaml"), "image: map.pgm\n");
  EXPECT_FALSE(World::FromImage(dir.File("map.yaml"), 0.05, &world).ok());
  ASSERT_TRUE(cv::imwrite(dir.File("ok.png"), cv::Mat(2, 2, CV_8UC1, cv::Scalar(0))));
  EXPECT_FALSE(World::FromImage(dir.File("ok.png"), 0.0, &world).ok());
  EXPECT_FALSE(World::FromImage(dir.File("ok.png"), -1.0, &world).ok());
  EXPECT_TRUE(World::FromImage(dir.File("ok.png"), 0.05, &world).ok());
}

TEST(WorldTest, RouteLengthSumsTheLegs) {
  Route route;
  route.start_pose = Pose2(0.0, 0.0, 0.0);
  route.waypoints_m = {{3.0, 0.0}, {3.0, 4.0}, {0.0, 0.0}};
  EXPECT_DOUBLE_EQ(route.LengthM(), 12.0);
}

// The world-frame bounding box of the wall cells: {x_min, y_min, x_max, y_max}.
std::array<double, 4> WallBoundingBox(const World& world) {
  int col_min = world.width_cells(), col_max = -1, row_min = world.height_cells(), row_max = -1;
  for (int row = 0; row < world.height_cells(); ++row) {
    for (int col = 0; col < world.width_cells(); ++col) {
      if (world.cells().at<std::uint8_t>(row, col) != World::kWallCell) continue;
      col_min = std::min(col_min, col);
      col_max = std::max(col_max, col);
      row_min = std::min(row_min, row);
      row_max = std::max(row_max, row);
    }
  }
  const double r = world.resolution_m();
  return {world.origin().x() + col_min * r,
          world.origin().y() + (world.height_cells() - 1 - row_max) * r,
          world.origin().x() + (col_max + 1) * r,
          world.origin().y() + (world.height_cells() - row_min) * r};
}

BuiltinWorld Builtin(const std::string& name) {
  BuiltinWorld world;
  EXPECT_TRUE(MakeBuiltinWorld(name, &world).ok()) << name;
  return world;
}

TEST(BuiltinWorldsTest, KnowsItsNamesAndRejectsOthers) {
  EXPECT_EQ(BuiltinWorldNames(), (std::vector<std::string>{"office", "corridor-loop"}));
  for (const std::string& name : BuiltinWorldNames()) {
    const BuiltinWorld world = Builtin(name);
    EXPECT_EQ(world.name, name);
    EXPECT_DOUBLE_EQ(world.world.resolution_m(), 0.05);
  }
  BuiltinWorld world;
  const Status status = MakeBuiltinWorld("warehouse", &world);
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  EXPECT_NE(status.message().find("warehouse"), std::string::npos);
}

TEST(BuiltinWorldsTest, OfficeIs30By20MetresWithARouteOf100To150Metres) {
  const BuiltinWorld office = Builtin("office");
  const auto box = WallBoundingBox(office.world);
  EXPECT_NEAR(box[2] - box[0], 30.0, 0.2);
  EXPECT_NEAR(box[3] - box[1], 20.0, 0.2);
  EXPECT_GE(office.route.LengthM(), 100.0);
  EXPECT_LE(office.route.LengthM(), 150.0);
}

TEST(BuiltinWorldsTest, CorridorLoopIsALongRingOf2MetreCorridors) {
  const BuiltinWorld loop = Builtin("corridor-loop");
  EXPECT_GE(loop.route.LengthM(), 150.0);
  const auto box = WallBoundingBox(loop.world);
  EXPECT_NEAR(box[2] - box[0], 70.0, 0.2);
  EXPECT_NEAR(box[3] - box[1], 40.0, 0.2);
  // Across each corridor, away from doors: wall to wall is ~2 m.
  for (const auto& [x, y, across] :
       {std::tuple{30.0, 6.0, M_PI / 2}, std::tuple{30.0, 34.0, M_PI / 2},
        std::tuple{6.0, 14.0, 0.0}, std::tuple{64.0, 30.0, 0.0}}) {
    const Eigen::Vector2d p(x, y);
    const double width =
        loop.world.CastRay(p, across, 10.0) + loop.world.CastRay(p, across + M_PI, 10.0);
    EXPECT_NEAR(width, 2.0, 0.06) << "at " << x << ", " << y;
  }
}

TEST(BuiltinWorldsTest, CorridorLoopHasAFeaturelessStretchOfParallelWalls) {
  const BuiltinWorld loop = Builtin("corridor-loop");
  // Over 26 m of the north corridor, everything an 8 m laser sees all round is one of
  // its two walls (faces at y = 33 and y = 35): no doors, corners or furniture.
  for (double x = 20.0; x <= 46.0; x += 0.5) {
    const Eigen::Vector2d p(x, 34.0);
    for (int i = 0; i < 360; ++i) {
      const double angle = i * M_PI / 180.0;
      const double range = loop.world.CastRay(p, angle, 8.0);
      if (std::isinf(range)) continue;
      const double hit_y = p.y() + range * std::sin(angle);
      EXPECT_LT(std::min(std::abs(hit_y - 33.0), std::abs(hit_y - 35.0)), 1e-6)
          << "from x = " << x << " at " << i << " deg";
    }
  }
}

TEST(BuiltinWorldsTest, RoutesAreClosedAndKeepClearOfWalls) {
  for (const std::string& name : BuiltinWorldNames()) {
    const BuiltinWorld builtin = Builtin(name);
    const Route& route = builtin.route;
    ASSERT_FALSE(route.waypoints_m.empty());
    EXPECT_LT((route.waypoints_m.back() - route.start_pose.translation()).norm(), 1e-9) << name;
    Eigen::Vector2d previous = route.start_pose.translation();
    for (size_t i = 0; i < route.waypoints_m.size(); ++i) {
      const Eigen::Vector2d next = route.waypoints_m[i];
      const int samples = static_cast<int>((next - previous).norm() / 0.02) + 1;
      for (int k = 0; k <= samples; ++k) {
        const Eigen::Vector2d p = previous + (next - previous) * (double(k) / samples);
        ASSERT_GE(builtin.world.ClearanceM(p.x(), p.y(), 1.0), 0.4)
            << name << ": leg " << i << " at " << p.transpose();
      }
      previous = next;
    }
  }
}

}  // namespace
}  // namespace hslam
