// The generated building of core/random_world.h: deterministic per seed, with the loops,
// corridors, rooms, hall, plain stretches and distinct junctions its contract names, and a
// route that drives every loop clear of the walls and comes back to close it.
#include "core/random_world.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include "core/simulator.h"

namespace hslam {
namespace {

struct Generated {
  BuiltinWorld building;
  RandomBuildingPlan plan;
};

Generated Generate(std::uint64_t seed) {
  Generated out;
  out.building = MakeRandomWorld(seed, &out.plan);
  return out;
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double t = std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-18), 0.0, 1.0);
  return (a + t * ab - p).norm();
}

// The route as a polyline from its start.
std::vector<Eigen::Vector2d> RoutePoints(const Route& route) {
  std::vector<Eigen::Vector2d> points = {route.start_pose.translation()};
  points.insert(points.end(), route.waypoints_m.begin(), route.waypoints_m.end());
  return points;
}

double DistanceToRoute(const Eigen::Vector2d& p, const std::vector<Eigen::Vector2d>& route) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t i = 1; i < route.size(); ++i)
    best = std::min(best, DistanceToSegment(p, route[i - 1], route[i]));
  return best;
}

// Points every `step_m` along the closed polygon `corners`.
std::vector<Eigen::Vector2d> Sample(const std::vector<Eigen::Vector2d>& corners, double step_m) {
  std::vector<Eigen::Vector2d> points;
  for (size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d a = corners[i];
    const Eigen::Vector2d b = corners[(i + 1) % corners.size()];
    const int n = static_cast<int>((b - a).norm() / step_m);
    for (int k = 0; k < n; ++k) points.push_back(a + (b - a) * (double(k) / n));
  }
  return points;
}

// The wall-to-wall width across a corridor of direction `along` at p.
double WidthAcross(const World& world, const Eigen::Vector2d& p, const Eigen::Vector2d& along) {
  const double across = std::atan2(along.x(), -along.y());
  return world.CastRay(p, across, 30.0) + world.CastRay(p, across + M_PI, 30.0);
}

TEST(RandomWorldTest, SameSeedSameBuildingOtherSeedAnother) {
  const Generated a = Generate(5);
  const Generated b = Generate(5);
  const Generated c = Generate(6);
  const cv::Mat& cells = a.building.world.cells();
  ASSERT_EQ(cells.size(), b.building.world.cells().size());
  ASSERT_TRUE(cells.isContinuous() && b.building.world.cells().isContinuous());
  EXPECT_EQ(std::memcmp(cells.data, b.building.world.cells().data, cells.total()), 0);
  EXPECT_EQ(a.building.route.waypoints_m, b.building.route.waypoints_m);
  EXPECT_EQ(a.building.name, "random");
  EXPECT_DOUBLE_EQ(a.building.world.resolution_m(), 0.05);
  const bool same_size = cells.size() == c.building.world.cells().size();
  EXPECT_FALSE(same_size &&
               std::memcmp(cells.data, c.building.world.cells().data, cells.total()) == 0);
  EXPECT_NE(a.building.route.waypoints_m, c.building.route.waypoints_m);
}

class RandomWorldSeedTest : public ::testing::TestWithParam<int> {
 protected:
  // The building of this test's seed (~0.1 s to generate).
  Generated Building() const { return Generate(static_cast<std::uint64_t>(GetParam())); }
};

TEST_P(RandomWorldSeedTest, HasTwoToFourLoopsOf100To600MetresTheLongestAtLeast300) {
  const Generated g = Building();
  const auto& loops = g.plan.loops;
  ASSERT_GE(loops.size(), 2u);
  ASSERT_LE(loops.size(), 4u);
  double longest = 0.0;
  double total = 0.0;
  for (const RandomBuildingPlan::Loop& loop : loops) {
    EXPECT_GE(loop.length_m, 100.0);
    EXPECT_LE(loop.length_m, 600.0);
    longest = std::max(longest, loop.length_m);
    total += loop.length_m;
    // The loop is a ring of 2 m corridors: along its centreline the walls are 1 m away
    // (more at doors, niches, junctions and the hall, never less), exactly 1 m on most.
    const std::vector<Eigen::Vector2d> samples = Sample(loop.corners_m, 0.5);
    int plain = 0;
    for (size_t i = 0; i < samples.size(); ++i) {
      const Eigen::Vector2d& p = samples[i];
      ASSERT_GE(g.building.world.ClearanceM(p.x(), p.y(), 1.5), 0.99) << p.transpose();
      const Eigen::Vector2d along =
          (samples[(i + 1) % samples.size()] - p).normalized();  // through the corner too
      const double width = WidthAcross(g.building.world, p, along);
      ASSERT_GE(width, 2.0 - 1e-9) << p.transpose();
      plain += std::abs(width - 2.0) < 1e-9 ? 1 : 0;
    }
    EXPECT_GT(plain, 0.5 * samples.size());
  }
  EXPECT_GE(longest, 300.0);
  // The route drives every loop and nothing else: its length is theirs.
  EXPECT_NEAR(g.building.route.LengthM(), total, 1e-6);
  EXPECT_GE(total, 300.0);
  EXPECT_LE(total, 2000.0);
}

TEST_P(RandomWorldSeedTest, RouteIsAClosedTourOverEveryLoopClearOfTheWalls) {
  const Generated g = Building();
  const Route& route = g.building.route;
  const std::vector<Eigen::Vector2d> points = RoutePoints(route);
  EXPECT_LT((points.back() - points.front()).norm(), 1e-9);
  for (size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector2d a = points[i - 1];
    const Eigen::Vector2d b = points[i];
    ASSERT_GT((b - a).norm(), 1.0);
    const int n = static_cast<int>((b - a).norm() / 0.05) + 1;
    for (int k = 0; k <= n; ++k) {
      const Eigen::Vector2d p = a + (b - a) * (double(k) / n);
      ASSERT_GE(g.building.world.ClearanceM(p.x(), p.y(), 0.5), 0.4) << "leg " << i;
    }
  }
  // Every point of every loop lies on the route ...
  for (const RandomBuildingPlan::Loop& loop : g.plan.loops)
    for (const Eigen::Vector2d& p : Sample(loop.corners_m, 1.0))
      ASSERT_LT(DistanceToRoute(p, points), 1e-9) << p.transpose();
  // ... and each loop is closed: the route passes one of its corners twice, at least the
  // loop's length of path apart.
  std::vector<double> path_m = {0.0};
  for (size_t i = 1; i < points.size(); ++i)
    path_m.push_back(path_m.back() + (points[i] - points[i - 1]).norm());
  for (const RandomBuildingPlan::Loop& loop : g.plan.loops) {
    double longest_return_m = 0.0;
    for (const Eigen::Vector2d& corner : loop.corners_m) {
      double first = -1.0;
      for (size_t i = 0; i < points.size(); ++i) {
        if ((points[i] - corner).norm() > 1e-9) continue;
        if (first < 0.0) first = path_m[i];
        longest_return_m = std::max(longest_return_m, path_m[i] - first);
      }
    }
    EXPECT_GE(longest_return_m, loop.length_m - 1e-6);
  }
  // It comes back through visited corridors: the ones between loops are driven twice.
  int revisited = 0;
  int samples = 0;
  for (size_t i = 1; i < points.size(); ++i) {
    const Eigen::Vector2d mid = 0.5 * (points[i - 1] + points[i]);
    ++samples;
    for (size_t j = 1; j + 1 < i; ++j) {
      if (DistanceToSegment(mid, points[j - 1], points[j]) < 1e-9) {
        ++revisited;
        break;
      }
    }
  }
  EXPECT_GE(revisited, static_cast<int>(g.plan.loops.size()) - 1) << "of " << samples << " legs";
}

TEST_P(RandomWorldSeedTest, HasAnOpenHallRoomsWithDoorsAndPlainStretches) {
  const Generated g = Building();
  const World& world = g.building.world;
  // The hall: a 10-20 m square, free but for a few pillars and a desk, walled around but
  // for the corridor running through it.
  const double side = g.plan.hall_side_m;
  ASSERT_GE(side, 10.0);
  ASSERT_LE(side, 20.0);
  const Eigen::Vector2d c = g.plan.hall_center_m;
  int free_cells = 0;
  int cells = 0;
  for (double x = c.x() - side / 2 + 0.025; x < c.x() + side / 2; x += 0.05) {
    for (double y = c.y() - side / 2 + 0.025; y < c.y() + side / 2; y += 0.05) {
      free_cells += world.IsOccupied(x, y) ? 0 : 1;
      ++cells;
    }
  }
  EXPECT_GT(free_cells, 0.95 * cells);
  EXPECT_LT(free_cells, cells);  // the pillars
  int wall = 0;
  int ring = 0;
  for (double t = -side / 2; t < side / 2; t += 0.1) {
    for (const Eigen::Vector2d& p : {Eigen::Vector2d(c.x() + t, c.y() - side / 2 - 0.1),
                                     Eigen::Vector2d(c.x() + t, c.y() + side / 2 + 0.1),
                                     Eigen::Vector2d(c.x() - side / 2 - 0.1, c.y() + t),
                                     Eigen::Vector2d(c.x() + side / 2 + 0.1, c.y() + t)}) {
      wall += world.IsOccupied(p.x(), p.y()) ? 1 : 0;
      ++ring;
    }
  }
  EXPECT_GT(wall, 0.85 * ring);
  // Doors: a 1 m gap in a corridor wall, with the corridor (2.1 m to its far wall, or
  // more) on one side and a room (4-6.5 m deep; furniture at >= 1.9 m) on the other.
  ASSERT_GE(g.plan.doors_m.size(), 20u);
  for (const Eigen::Vector2d& door : g.plan.doors_m) {
    ASSERT_FALSE(world.IsOccupied(door.x(), door.y()));
    double rays[4];
    for (int i = 0; i < 4; ++i) rays[i] = world.CastRay(door, i * M_PI / 2, 30.0);
    const bool wall_along_x = rays[0] + rays[2] < rays[1] + rays[3];
    const double gap = wall_along_x ? rays[0] + rays[2] : rays[1] + rays[3];
    const double across_near =
        wall_along_x ? std::min(rays[1], rays[3]) : std::min(rays[0], rays[2]);
    EXPECT_NEAR(gap, 1.0, 1e-6) << door.transpose();
    EXPECT_GE(across_near, 1.9) << door.transpose();
  }
  // Plain stretches: over >= 70 m in all, everything an 8 m laser sees from the middle
  // part is one of the corridor's two walls.
  ASSERT_FALSE(g.plan.featureless.empty());
  double plain_m = 0.0;
  for (const RandomBuildingPlan::Stretch& stretch : g.plan.featureless) {
    const Eigen::Vector2d along = (stretch.to_m - stretch.from_m).normalized();
    const Eigen::Vector2d left(-along.y(), along.x());
    const double length_m = (stretch.to_m - stretch.from_m).norm();
    plain_m += length_m;
    for (double s = 8.0; s <= length_m - 8.0; s += 2.0) {
      const Eigen::Vector2d p = stretch.from_m + s * along;
      for (int i = 0; i < 360; ++i) {
        const double angle = i * M_PI / 180.0;
        const double range = world.CastRay(p, angle, 8.0);
        if (std::isinf(range)) continue;
        const Eigen::Vector2d hit = p + range * Eigen::Vector2d(std::cos(angle), std::sin(angle));
        ASSERT_NEAR(std::abs((hit - p).dot(left)), 1.0, 1e-6) << p.transpose() << " at " << i;
      }
    }
  }
  EXPECT_GE(plain_m, 70.0);
}

// Ranges of 360 rays of 8 m from p, misses counted as 8 m.
std::vector<double> Profile(const World& world, const Eigen::Vector2d& p) {
  std::vector<double> ranges;
  for (int i = 0; i < 360; ++i)
    ranges.push_back(std::min(8.0, world.CastRay(p, i * M_PI / 180, 8.0)));
  return ranges;
}

TEST_P(RandomWorldSeedTest, NoTwoJunctionsLookAlike) {
  const Generated g = Building();
  std::vector<Eigen::Vector2d> nodes = g.plan.junctions_m;
  nodes.insert(nodes.end(), g.plan.corners_m.begin(), g.plan.corners_m.end());
  ASSERT_GE(g.plan.junctions_m.size(), 2u);  // T or X junctions in every shape
  ASSERT_GE(g.plan.corners_m.size(), 4u);
  std::vector<std::vector<double>> profiles;
  for (const Eigen::Vector2d& node : nodes) profiles.push_back(Profile(g.building.world, node));
  // Seen from their centres, under any of the four turns of the lattice, two nodes differ
  // by at least a niche's depth along some ray.
  for (size_t a = 0; a < nodes.size(); ++a) {
    for (size_t b = a + 1; b < nodes.size(); ++b) {
      for (int turn = 0; turn < 4; ++turn) {
        double largest = 0.0;
        for (int i = 0; i < 360; ++i)
          largest =
              std::max(largest, std::abs(profiles[a][i] - profiles[b][(i + 90 * turn) % 360]));
        EXPECT_GE(largest, 0.35) << nodes[a].transpose() << " vs " << nodes[b].transpose()
                                 << " turned " << 90 * turn;
      }
    }
  }
}

TEST_P(RandomWorldSeedTest, RobotDrivesTheWholeRouteClearOfTheWalls) {
  const Generated g = Building();
  SimulatorOptions options;
  options.laser.beams = 2;  // the motion is under test: keep the ray casting cheap
  options.laser.range_max_m = 1.0;
  const SimulationResult result = [&] {
    SimulationResult r;
    const Status status = Simulate(g.building, options, &r);
    EXPECT_TRUE(status.ok()) << status.message();
    return r;
  }();
  ASSERT_FALSE(result.groundtruth.empty());
  for (const StampedPose& stamped : result.groundtruth)
    ASSERT_GE(result.world.ClearanceM(stamped.pose.x, stamped.pose.y, 1.0), 0.5)
        << "t = " << stamped.time_s;
  // Corners are cut by centimetres only.
  EXPECT_NEAR(result.distance_m, g.building.route.LengthM(), 0.01 * g.building.route.LengthM());
  EXPECT_LT(
      (result.groundtruth.back().pose.translation() - g.building.route.start_pose.translation())
          .norm(),
      0.2);
}

INSTANTIATE_TEST_SUITE_P(SeedsOneToTen, RandomWorldSeedTest, ::testing::Range(1, 11));

}  // namespace
}  // namespace hslam
