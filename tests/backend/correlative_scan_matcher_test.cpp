#include "backend/correlative_scan_matcher.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <vector>

#include "core/builtin_worlds.h"
#include "core/simulator.h"
#include "mapping/occupancy_grid.h"
#include "tests/testing/test_support.h"

namespace hslam::backend {
namespace {

constexpr double kDegree = M_PI / 180.0;

// Rooms of the office as x0, y0, x1, y1 (metres): B1 holds the submap; B2 is its twin east
// of it, B3 further east, T1, T2 and T4 across the corridor.
constexpr double kRoomB1[4] = {0.8, 0.8, 9.5, 8.4};
constexpr double kOtherRooms[5][4] = {{10.6, 0.8, 19.5, 8.4},
                                      {20.5, 0.8, 29.5, 8.4},
                                      {0.8, 11.8, 7.0, 19.5},
                                      {8.0, 11.8, 14.5, 19.5},
                                      {22.6, 11.8, 28.5, 19.5}};

// A loop-closure submap: room B1 of the office (a table, a pillar, a shelf) and the
// corridor in front of it, from simulated LMS200 scans at known poses, four headings each
// so that the 180° laser sees the whole room. The map frame is turned and shifted against
// the world's raster, as a real building's walls are against the grid: walls exactly on
// cell boundaries would leave each map wall half a cell off its surface, a bias the
// refinement cannot remove.
struct Scene {
  BuiltinWorld office;
  LaserOptions laser;
  Pose2 T_map_world = Pose2(0.013, -0.021, 0.12);
  mapping::OccupancyGrid submap;
  CorrelationGrid grid;
};

const Scene& OfficeScene() {
  static const Scene* scene = [] {
    auto* s = new Scene;
    EXPECT_TRUE(MakeBuiltinWorld("office", &s->office).ok());
    std::mt19937_64 rng(7);
    LaserScan scan;
    for (const Eigen::Vector2d& at :
         {Eigen::Vector2d(1.3, 1.3), Eigen::Vector2d(5.5, 1.3), Eigen::Vector2d(8.5, 6.0),
          Eigen::Vector2d(5.0, 7.0), Eigen::Vector2d(1.3, 5.0), Eigen::Vector2d(3.0, 10.0),
          Eigen::Vector2d(7.0, 10.0)})
      for (int k = 0; k < 4; ++k) {
        const Pose2 pose(at.x(), at.y(), 0.3 + k * M_PI / 2);
        SimulateLaserScan(s->office.world, s->laser, pose, rng, &scan);
        s->submap.InsertScan(scan, s->T_map_world * pose);
      }
    s->grid.Build(s->submap);
    return s;
  }();
  return *scene;
}

double MedianHitRange(const LaserScan& scan) {
  std::vector<float> ranges;
  for (int i = 0; i < scan.size(); ++i)
    if (scan.IsHit(i)) ranges.push_back(scan.ranges_m[i]);
  if (ranges.empty()) return 0.0;
  std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2, ranges.end());
  return ranges[ranges.size() / 2];
}

// A random pose in `room` at least 0.4 m from every obstacle, in world coordinates.
Pose2 RandomPoseIn(const World& world, const double* room, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(room[0], room[2]), uy(room[1], room[3]),
      uyaw(-M_PI, M_PI);
  for (;;) {
    const Pose2 pose(ux(rng), uy(rng), uyaw(rng));
    if (world.ClearanceM(pose.x, pose.y, 1.0) >= 0.4) return pose;
  }
}

// A keyframe-like view from `room` (world frame) into *scan: one that sees the room
// (median range >= 2 m). A robot facing a wall at arm's length sees one wall, which fits
// anywhere along it; no scan matcher can place it.
Pose2 RandomViewIn(const Scene& scene, const double* room, std::mt19937_64& rng, LaserScan* scan) {
  for (;;) {
    const Pose2 pose = RandomPoseIn(scene.office.world, room, rng);
    SimulateLaserScan(scene.office.world, scene.laser, pose, rng, scan);
    if (MedianHitRange(*scan) >= 2.0) return pose;
  }
}

// The search centre: `truth` moved by up to max_m in a random direction and turned by up to
// max_rad, as a drifted loop-closure candidate would be.
Pose2 Perturb(const Pose2& truth, double max_m, double max_rad, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> distance(0.0, max_m), direction(-M_PI, M_PI),
      turn(-max_rad, max_rad);
  const double d = distance(rng), a = direction(rng);
  return Pose2(truth.x + d * std::cos(a), truth.y + d * std::sin(a), truth.yaw + turn(rng));
}

TEST(CorrelationGridTest, LevelsHoldTheMaxOfTheFineCellsTheyCover) {
  mapping::OccupancyGrid occupancy;
  std::mt19937_64 rng(1);
  std::uniform_int_distribution<int> cell(-5, 40);
  std::uniform_real_distribution<double> log_odds(-2.0, 3.5);
  for (int i = 0; i < 300; ++i)
    ASSERT_TRUE(occupancy.Update({cell(rng), cell(rng)}, log_odds(rng)));
  CorrelativeScanMatcherOptions search;
  search.branch_and_bound_depth = 5;
  search.linear_window_m = 0.5;
  CorrelationGrid grid;
  const mapping::CellBox box{{-3, 0}, {30, 25}};
  EXPECT_GT(grid.Build(occupancy, box, search), 0);
  EXPECT_EQ(grid.levels(), 5);
  for (int h = 1; h < grid.levels(); ++h)
    for (int y = box.min.y - 20; y <= box.max.y + 3; ++y)
      for (int x = box.min.x - 20; x <= box.max.x + 3; ++x) {
        int expected = 0;
        for (int dy = 0; dy < (1 << h); ++dy)
          for (int dx = 0; dx < (1 << h); ++dx)
            expected = std::max(expected, grid.Value(0, {x + dx, y + dy}));
        ASSERT_EQ(grid.Value(h, {x, y}), expected) << "level " << h << " cell " << x << "," << y;
      }
  // Unknown cells and the outside score as the most certainly free cell.
  const int outside = grid.Value(0, {box.max.x + 100, 0});
  EXPECT_EQ(outside, std::lround(255.0 / (1.0 + std::exp(2.0))));
  for (int y = box.min.y; y <= box.max.y; ++y)
    for (int x = box.min.x; x <= box.max.x; ++x) ASSERT_GE(grid.Value(0, {x, y}), outside);
}

TEST(CorrelationGridTest, RebuildingMatchesAFreshBuild) {
  // A rebuild reuses the buffers (and the cell value table) and refills only the cells its
  // levels do not compute: whatever came before (a wider, deeper, smaller or empty window,
  // another outside value), every cell must read as when fresh.
  std::mt19937_64 rng(2);
  std::uniform_int_distribution<int> cell(-10, 60);
  std::uniform_real_distribution<double> log_odds(-2.0, 3.5);
  mapping::OccupancyGridOptions other_options;
  other_options.min_log_odds = -1.0;
  mapping::OccupancyGrid occupancy, other(other_options);
  for (int i = 0; i < 400; ++i) {
    ASSERT_TRUE(occupancy.Update({cell(rng), cell(rng)}, log_odds(rng)));
    ASSERT_TRUE(other.Update({cell(rng), cell(rng)}, log_odds(rng)));
  }
  CorrelativeScanMatcherOptions wide, narrow;
  wide.branch_and_bound_depth = 6;
  wide.linear_window_m = 1.0;
  narrow.branch_and_bound_depth = 4;
  narrow.linear_window_m = 0.4;
  const mapping::CellBox small{{0, 0}, {20, 15}}, large{{-10, -5}, {60, 55}},
      empty{{0, 0}, {-1, -1}};
  struct Build {
    const mapping::OccupancyGrid* grid;
    mapping::CellBox box;
    CorrelativeScanMatcherOptions search;
  };
  const std::vector<Build> builds = {{&occupancy, large, wide},   {&occupancy, small, narrow},
                                     {&occupancy, large, narrow}, {&other, small, wide},
                                     {&occupancy, small, wide},   {&occupancy, large, wide},
                                     {&occupancy, empty, wide},   {&occupancy, large, narrow}};
  CorrelationGrid reused;
  for (size_t b = 0; b < builds.size(); ++b) {
    const Build& build = builds[b];
    CorrelationGrid fresh;
    ASSERT_EQ(reused.Build(*build.grid, build.box, build.search),
              fresh.Build(*build.grid, build.box, build.search));
    ASSERT_EQ(reused.levels(), fresh.levels());
    for (int h = 0; h < fresh.levels(); ++h)
      for (int y = build.box.min.y - 90; y <= build.box.max.y + 90; ++y)
        for (int x = build.box.min.x - 90; x <= build.box.max.x + 90; ++x)
          ASSERT_EQ(reused.Value(h, {x, y}), fresh.Value(h, {x, y}))
              << "build " << b << " level " << h << " cell " << x << "," << y;
  }
}

TEST(CorrelativeScanMatcherTest, FindsScansMetresAndDegreesAway) {
  const Scene& scene = OfficeScene();
  CorrelativeScanMatcher matcher;
  frontend::ScanToMapMatcher refiner;
  mapping::LocalDistanceMap distance_map;
  std::mt19937_64 rng(11);
  LaserScan scan;
  frontend::ScanPoints refine_points;
  const double resolution = scene.grid.resolution_m();
  int found = 0, refined = 0;
  std::ostringstream misses;
  constexpr int kTrials = 40;
  for (int trial = 0; trial < kTrials; ++trial) {
    const Pose2 truth = scene.T_map_world * RandomViewIn(scene, kRoomB1, rng, &scan);
    const Pose2 center = Perturb(truth, 3.0, 25 * kDegree, rng);
    const CorrelativeMatchResult result = matcher.Match(scene.grid, scan, center);
    ASSERT_TRUE(result.matched()) << "trial " << trial << " score " << result.score;
    // The lattice point nearest the truth is within half a step of it; the best-scoring
    // one may be its neighbour. Within 1 cell, and 1.5 angular steps: the step is set by
    // the farthest point (8 m), so one step moves the typical point (2–4 m) by under half a
    // cell and the score hardly tells neighbouring angles apart.
    const bool on_lattice =
        std::abs(result.pose.x - truth.x) <= resolution + 1e-9 &&
        std::abs(result.pose.y - truth.y) <= resolution + 1e-9 &&
        std::abs(WrapAngle(result.pose.yaw - truth.yaw)) <= 1.5 * result.angular_step_rad;
    found += on_lattice;
    refiner.SelectPoints(scan, &refine_points);
    const frontend::ScanToMapResult fine =
        RefineCorrelativeMatch(refiner, scene.submap, refine_points, result.pose, &distance_map);
    const ::testing::AssertionResult near =
        testing::PoseNear(fine.pose, truth, 0.02, 0.5 * kDegree);
    refined += static_cast<bool>(near);
    if (!on_lattice || !near)
      misses << "\ntrial " << trial << " (score " << result.score << "): lattice "
             << testing::PoseNear(result.pose, truth, 0.0, 0.0).message() << "; refined "
             << near.message();
  }
  EXPECT_GE(found, 38) << misses.str();
  EXPECT_GE(refined, 38) << misses.str();
}

TEST(CorrelativeScanMatcherTest, BranchAndBoundFindsTheExhaustiveSearchsBestScore) {
  const Scene& scene = OfficeScene();
  std::mt19937_64 rng(5);
  LaserScan scan;
  std::vector<Eigen::Vector2d> points;
  // A window small enough to score every candidate, at a full and a shallow tree depth;
  // min_score 0 so that the best pose is reported even where the scan does not belong (the
  // last trial comes from room T2, where pruning has the least to go on).
  for (int depth : {7, 3}) {
    CorrelativeScanMatcherOptions options;
    options.linear_window_m = 1.0;
    options.angular_window_rad = 8 * kDegree;
    options.branch_and_bound_depth = depth;
    options.min_score = 0.0;
    CorrelativeScanMatcher matcher(options);
    for (int trial = 0; trial < 4; ++trial) {
      const bool elsewhere = trial == 3;
      const Pose2 truth =
          scene.T_map_world * RandomViewIn(scene, elsewhere ? kOtherRooms[3] : kRoomB1, rng, &scan);
      matcher.SelectPoints(scan, &points);
      const Pose2 center = elsewhere ? scene.T_map_world * Pose2(5.0, 4.0, 0.3)
                                     : Perturb(truth, 0.7, 6 * kDegree, rng);
      const CorrelativeMatchResult fast = matcher.Match(scene.grid, points, center);
      const CorrelativeMatchResult slow = matcher.MatchExhaustive(scene.grid, points, center);
      ASSERT_TRUE(fast.matched() && slow.matched());
      // Integer sums over the same discretised points: equal, not merely close.
      EXPECT_EQ(fast.score, slow.score) << "depth " << depth << " trial " << trial;
      if (!elsewhere) {
        EXPECT_LT(fast.nodes_scored, slow.nodes_scored / 4) << "depth " << depth;
      }
    }
  }
}

TEST(CorrelativeScanMatcherTest, BranchAndBoundFindsTheExhaustiveBestUnderAWindowsPrior) {
  const Scene& scene = OfficeScene();
  std::mt19937_64 rng(9);
  LaserScan scan;
  std::vector<Eigen::Vector2d> points;
  CorrelativeScanMatcherOptions options;
  options.linear_window_m = 1.0;
  options.angular_window_rad = 8 * kDegree;
  options.min_score = 0.0;
  CorrelativeScanMatcher matcher(options);
  // Narrower than the options' window, with a prior strong enough to move the best pose.
  const CorrelativeScanMatcher::Window window{0.6, 5 * kDegree, 0.2, 0.5};
  for (int trial = 0; trial < 3; ++trial) {
    const Pose2 truth = scene.T_map_world * RandomViewIn(scene, kRoomB1, rng, &scan);
    matcher.SelectPoints(scan, &points);
    const Pose2 center = Perturb(truth, 0.4, 3 * kDegree, rng);
    const CorrelativeMatchResult fast = matcher.Match(scene.grid, points, center, window);
    const CorrelativeMatchResult slow = matcher.MatchExhaustive(scene.grid, points, center, window);
    ASSERT_TRUE(fast.matched() && slow.matched());
    EXPECT_EQ(fast.score, slow.score) << "trial " << trial;
    EXPECT_TRUE(testing::PoseNear(fast.pose, slow.pose, 1e-9, 1e-9)) << "trial " << trial;
    EXPECT_LE((fast.pose.translation() - center.translation()).norm(), 0.6 + 1e-9);
    EXPECT_LE(std::abs(WrapAngle(fast.pose.yaw - center.yaw)), 5 * kDegree + fast.angular_step_rad);
  }
}

TEST(CorrelativeScanMatcherTest, TheWindowsPriorPicksTheNearestOfALookAlikeCorridor) {
  // A straight, featureless corridor 20 m long and 2 m wide: every shift along it fits the
  // scan equally well. Without a prior the search returns one of them; with one, the
  // estimate.
  mapping::OccupancyGrid submap;
  for (int x = -200; x < 200; ++x) {
    submap.Update({x, 20}, 3.5);
    submap.Update({x, -21}, 3.5);
    for (int y = -20; y < 20; ++y) submap.Update({x, y}, -2.0);
  }
  CorrelativeScanMatcherOptions options;
  options.linear_window_m = 2.0;
  CorrelationGrid grid;
  grid.Build(submap, options);
  LaserScan scan;
  scan.angle_min_rad = -M_PI / 2;
  scan.angle_increment_rad = M_PI / 180;
  scan.range_max_m = 8.0;
  for (int i = 0; i <= 180; ++i) {
    const double a = scan.angle_min_rad + i * scan.angle_increment_rad;
    const double r = std::abs(std::sin(a)) > 1e-6 ? 1.025 / std::abs(std::sin(a)) : 99.0;
    scan.ranges_m.push_back(static_cast<float>(r < 4.0 ? r : scan.range_max_m));
  }
  CorrelativeScanMatcher matcher(options);
  const Pose2 center(0.025, 0.025, 0.0);  // the truth
  const CorrelativeMatchResult free = matcher.Match(grid, scan, center);
  ASSERT_TRUE(free.matched());
  EXPECT_GT(std::abs(free.pose.x - center.x), 0.5);  // a look-alike
  std::vector<Eigen::Vector2d> points;
  matcher.SelectPoints(scan, &points);
  const CorrelativeMatchResult prior = matcher.Match(
      grid, points, center, CorrelativeScanMatcher::Window{2.0, M_PI / 6, 0.05, 0.05});
  ASSERT_TRUE(prior.matched());
  // At the estimate; a turn of one step (the farthest point moves one cell) fits as well.
  EXPECT_TRUE(testing::PoseNear(prior.pose, center, 1e-9, 1.01 * prior.angular_step_rad));
  EXPECT_NEAR(prior.score, free.score, 0.01);  // the unpenalised score of an equal fit
}

TEST(CorrelativeScanMatcherTest, ScansFromOtherRoomsScoreBelowMinScore) {
  const Scene& scene = OfficeScene();
  CorrelativeScanMatcher matcher;
  // A second matcher with a lower threshold tells how far below min_score they stay (a
  // threshold of 0 would report every best score, but pruning by the threshold is what
  // makes rejections fast).
  CorrelativeScanMatcherOptions lower;
  lower.min_score = matcher.options().min_score - 0.1;
  CorrelativeScanMatcher reporter(lower);
  std::mt19937_64 rng(3);
  LaserScan scan;
  std::vector<Eigen::Vector2d> points;
  // Candidates whose odometry put them in B1 by mistake, searched around a B1 pose. Rooms
  // alike in shape (B2 and B3 are B1's twins but for the furniture) can still fit: the score
  // is necessary, not sufficient, and the back end checks consistency as well.
  constexpr int kTrials = 20;
  int rejected = 0, far_below = 0;
  for (int trial = 0; trial < kTrials; ++trial) {
    RandomViewIn(scene, kOtherRooms[trial % 5], rng, &scan);
    matcher.SelectPoints(scan, &points);
    const Pose2 center = scene.T_map_world * RandomPoseIn(scene.office.world, kRoomB1, rng);
    const CorrelativeMatchResult result = matcher.Match(scene.grid, points, center);
    const CorrelativeMatchResult lower_result = reporter.Match(scene.grid, points, center);
    if (result.status == CorrelativeMatchStatus::kBelowMinScore) {
      ++rejected;
      EXPECT_TRUE(testing::PoseNear(result.pose, center, 0.0, 0.0));
      EXPECT_EQ(result.score, 0.0);
    }
    far_below += !lower_result.matched();
    // The same best pose whatever the threshold, once it is reached.
    if (lower_result.matched()) {
      EXPECT_EQ(result.matched(), lower_result.score >= matcher.options().min_score);
    } else {
      EXPECT_FALSE(result.matched());
    }
  }
  EXPECT_GE(rejected, 16);
  EXPECT_GE(far_below, kTrials / 2);
}

TEST(CorrelativeScanMatcherTest, EmptySubmapAndTooFewPointsAreStatuses) {
  const Scene& scene = OfficeScene();
  CorrelativeScanMatcher matcher;
  std::mt19937_64 rng(2);
  LaserScan scan;
  const Pose2 pose(5.0, 5.0, 0.0);
  SimulateLaserScan(scene.office.world, scene.laser, pose, rng, &scan);

  mapping::OccupancyGrid empty;
  CorrelationGrid empty_grid;
  EXPECT_EQ(empty_grid.Build(empty), 0);
  CorrelativeMatchResult result = matcher.Match(empty_grid, scan, pose);
  EXPECT_EQ(result.status, CorrelativeMatchStatus::kEmptyGrid);
  EXPECT_TRUE(testing::PoseNear(result.pose, pose, 0.0, 0.0));

  // All beams max-range: no usable point; then a handful of points.
  std::fill(scan.ranges_m.begin(), scan.ranges_m.end(), static_cast<float>(scan.range_max_m));
  result = matcher.Match(scene.grid, scan, pose);
  EXPECT_EQ(result.status, CorrelativeMatchStatus::kTooFewPoints);
  EXPECT_EQ(result.points, 0);
  const std::vector<Eigen::Vector2d> few(matcher.options().min_points - 1,
                                         Eigen::Vector2d(1.0, 0.0));
  result = matcher.Match(scene.grid, few, pose);
  EXPECT_EQ(result.status, CorrelativeMatchStatus::kTooFewPoints);
  EXPECT_FALSE(result.matched());

  // A centre far outside the submap: every point reads the outside value.
  SimulateLaserScan(scene.office.world, scene.laser, pose, rng, &scan);
  result = matcher.Match(scene.grid, scan, Pose2(5000.0, -3000.0, 1.0));
  EXPECT_EQ(result.status, CorrelativeMatchStatus::kBelowMinScore);
}

TEST(CorrelativeScanMatcherTest, OptionsAreValidated) {
  std::string why;
  EXPECT_TRUE(CorrelativeScanMatcherOptions().IsValid(&why)) << why;
  EXPECT_TRUE(CorrelationGridOptions().IsValid(&why)) << why;
  CorrelativeScanMatcherOptions bad;
  bad.min_score = 1.5;
  EXPECT_FALSE(bad.IsValid(&why));
  EXPECT_NE(why.find("min_score"), std::string::npos);
  bad = CorrelativeScanMatcherOptions();
  bad.branch_and_bound_depth = 0;
  EXPECT_FALSE(bad.IsValid(nullptr));
  bad = CorrelativeScanMatcherOptions();
  bad.min_points = bad.max_points + 1;
  EXPECT_FALSE(bad.IsValid(nullptr));
  CorrelationGridOptions bad_grid;
  bad_grid.smoothing_sigma_m = -1.0;
  EXPECT_FALSE(bad_grid.IsValid(&why));
}

}  // namespace
}  // namespace hslam::backend
