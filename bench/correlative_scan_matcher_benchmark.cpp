// Loop-closure verification speed: one branch-and-bound match of a 181-beam LMS200 scan
// against a 20 m × 20 m office submap at 0.05 m, with the default ±4 m / ±30° window; the
// search centre is 0–3 m and 0–25° off the true pose. Also a scan from a room the submap
// does not hold (a wrong candidate, mostly rejected), and the correlation grid's build.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "backend/correlative_scan_matcher.h"
#include "core/builtin_worlds.h"
#include "core/simulator.h"

namespace hslam::backend {
namespace {

struct Query {
  std::vector<Eigen::Vector2d> points;
  Pose2 center;
  Pose2 truth;
};

struct Scene {
  BuiltinWorld office;
  mapping::OccupancyGrid submap;
  CorrelationGrid grid;
  std::vector<Query> queries;        // scans from inside the submap
  std::vector<Query> wrong_queries;  // scans from room T4, searched around submap poses
};

Pose2 RandomFreePose(const World& world, double x0, double y0, double x1, double y1,
                     std::mt19937_64& rng) {
  std::uniform_real_distribution<double> ux(x0, x1), uy(y0, y1), uyaw(-M_PI, M_PI);
  for (;;) {
    const Pose2 pose(ux(rng), uy(rng), uyaw(rng));
    if (world.ClearanceM(pose.x, pose.y, 1.0) >= 0.4) return pose;
  }
}

// A keyframe-like view: one whose median hit range is >= 2 m (it sees a room, not one
// wall at arm's length).
Pose2 RandomView(const World& world, const LaserOptions& laser, double x0, double y0, double x1,
                 double y1, std::mt19937_64& rng, LaserScan* scan) {
  for (;;) {
    const Pose2 pose = RandomFreePose(world, x0, y0, x1, y1, rng);
    SimulateLaserScan(world, laser, pose, rng, scan);
    std::vector<float> ranges;
    for (int i = 0; i < scan->size(); ++i)
      if (scan->IsHit(i)) ranges.push_back(scan->ranges_m[i]);
    if (ranges.empty()) continue;
    std::nth_element(ranges.begin(), ranges.begin() + ranges.size() / 2, ranges.end());
    if (ranges[ranges.size() / 2] >= 2.0) return pose;
  }
}

// The 20 m × 20 m box [0, 20] × [0, 20] m the correlation grid covers.
mapping::CellBox SubmapBox() { return {{0, 0}, {399, 399}}; }

// The submap: scans along the office route within [0, 20] × [0, 20] (rooms B1, B2, T3, the
// west half of the corridor) one every 1.5 m, and in rooms T1 and T2, at four headings.
const Scene& OfficeScene() {
  static const Scene* scene = [] {
    auto* s = new Scene;
    MakeBuiltinWorld("office", &s->office);
    const LaserOptions laser;
    std::mt19937_64 rng(1);
    LaserScan scan;
    std::vector<Eigen::Vector2d> route = s->office.route.waypoints_m;
    route.insert(route.begin(), s->office.route.start_pose.translation());
    std::vector<Pose2> poses;
    for (size_t i = 0; i + 1 < route.size(); ++i) {
      const Eigen::Vector2d d = route[i + 1] - route[i];
      for (double t = 0.0; t < d.norm(); t += 1.5) {
        const Eigen::Vector2d at = route[i] + t / d.norm() * d;
        if (at.x() > 19.5 || at.y() > 19.5) continue;
        poses.emplace_back(at.x(), at.y(), std::atan2(d.y(), d.x()));
      }
    }
    // Rooms T1 and T2, off the route.
    for (double x : {2.0, 5.0, 9.0, 12.5})
      for (double y : {13.5, 17.5}) poses.emplace_back(x, y, 0.0);
    for (const Pose2& p : poses)
      for (double turn : {0.0, M_PI / 2, M_PI, -M_PI / 2}) {
        const Pose2 pose(p.x, p.y, p.yaw + turn);
        SimulateLaserScan(s->office.world, laser, pose, rng, &scan);
        s->submap.InsertScan(scan, pose);
      }
    s->grid.Build(s->submap, SubmapBox());
    CorrelativeScanMatcher selector;
    std::uniform_real_distribution<double> distance(0.0, 3.0), angle(-M_PI, M_PI),
        turn(-25.0 * M_PI / 180.0, 25.0 * M_PI / 180.0);
    for (int i = 0; i < 16; ++i) {
      const Pose2 truth = RandomView(s->office.world, laser, 2.0, 2.0, 18.0, 18.0, rng, &scan);
      Query q;
      q.truth = truth;
      selector.SelectPoints(scan, &q.points);
      const double d = distance(rng), a = angle(rng);
      q.center = Pose2(truth.x + d * std::cos(a), truth.y + d * std::sin(a), truth.yaw + turn(rng));
      s->queries.push_back(q);
      q.truth = RandomView(s->office.world, laser, 22.6, 11.8, 28.5, 19.5, rng, &scan);
      selector.SelectPoints(scan, &q.points);
      q.center = RandomFreePose(s->office.world, 1.0, 1.0, 19.0, 19.0, rng);
      s->wrong_queries.push_back(q);
    }
    return s;
  }();
  return *scene;
}

void RunMatches(benchmark::State& state, const std::vector<Query>& queries) {
  const Scene& scene = OfficeScene();
  CorrelativeScanMatcher matcher;
  size_t i = 0;
  int matched = 0, correct = 0;
  double nodes = 0.0;
  for (auto _ : state) {
    const CorrelativeMatchResult result =
        matcher.Match(scene.grid, queries[i].points, queries[i].center);
    matched += result.matched();
    correct += result.matched() && Between(result.pose, queries[i].truth).Norm() <= 0.1 &&
               std::abs(WrapAngle(result.pose.yaw - queries[i].truth.yaw)) <= M_PI / 180.0;
    nodes += static_cast<double>(result.nodes_scored);
    benchmark::DoNotOptimize(result);
    i = (i + 1) % queries.size();
  }
  const mapping::CellBox& box = scene.grid.box();
  state.counters["submap_m"] = box.width() * scene.grid.resolution_m();
  state.counters["matched_%"] = 100.0 * matched / state.iterations();
  state.counters["correct_%"] = 100.0 * correct / state.iterations();
  state.counters["nodes"] = nodes / state.iterations();
}

void BM_CorrelativeMatch(benchmark::State& state) { RunMatches(state, OfficeScene().queries); }
void BM_CorrelativeMatchWrongCandidate(benchmark::State& state) {
  RunMatches(state, OfficeScene().wrong_queries);
}

void BM_CorrelationGridBuild(benchmark::State& state) {
  const Scene& scene = OfficeScene();
  CorrelationGrid grid;
  for (auto _ : state) benchmark::DoNotOptimize(grid.Build(scene.submap, SubmapBox()));
  state.counters["cells"] = static_cast<double>(grid.box().width()) * grid.box().height();
}

BENCHMARK(BM_CorrelativeMatch)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_CorrelativeMatchWrongCandidate)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);
BENCHMARK(BM_CorrelationGridBuild)
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(true);

}  // namespace
}  // namespace hslam::backend

BENCHMARK_MAIN();
