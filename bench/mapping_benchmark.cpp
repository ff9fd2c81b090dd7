// Occupancy-grid hot paths: scan insertion (per scan, per beam count) and virtual scans.
// Run: build/bin/mapping_benchmark --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "core/sensor_data.h"
#include "mapping/occupancy_grid.h"
#include "mapping/ray_casting.h"

namespace hslam::mapping {
namespace {

struct Segment {
  Eigen::Vector2d a;
  Eigen::Vector2d b;
};

// An office-like scene: a 12 m × 8 m room with a doorway into a 2 m corridor, a desk,
// a pillar and a cabinet, so ranges span 0.5 m to ~14 m as in the Intel and ACES logs.
std::vector<Segment> OfficeScene() {
  const auto box = [](double x0, double y0, double x1, double y1, std::vector<Segment>* s) {
    s->push_back({{x0, y0}, {x1, y0}});
    s->push_back({{x1, y0}, {x1, y1}});
    s->push_back({{x1, y1}, {x0, y1}});
    s->push_back({{x0, y1}, {x0, y0}});
  };
  std::vector<Segment> scene = {
      {{-6, -4}, {6, -4}}, {{6, -4}, {6, 4}},    {{-6, 4}, {-1, 4}}, {{1, 4}, {6, 4}},
      {{-6, -4}, {-6, 4}}, {{-1, 4}, {-1, 6}},   {{1, 4}, {1, 6}},   {{-1, 6}, {-12, 6}},
      {{1, 6}, {8, 6}},    {{-12, 6}, {-12, 8}}, {{-12, 8}, {8, 8}}, {{8, 8}, {8, 6}},
  };
  box(2.0, -1.0, 3.6, -0.2, &scene);    // desk
  box(-2.3, 1.2, -1.9, 1.6, &scene);    // pillar
  box(-5.8, -3.8, -4.9, -2.5, &scene);  // cabinet
  return scene;
}

double RayDistance(const std::vector<Segment>& scene, const Eigen::Vector2d& o,
                   const Eigen::Vector2d& d) {
  double best = std::numeric_limits<double>::infinity();
  for (const Segment& s : scene) {
    const Eigen::Vector2d e = s.b - s.a;
    const double denominator = d.x() * e.y() - d.y() * e.x();
    if (std::abs(denominator) < 1e-12) continue;
    const Eigen::Vector2d w = s.a - o;
    const double t = (w.x() * e.y() - w.y() * e.x()) / denominator;
    const double u = (w.x() * d.y() - w.y() * d.x()) / denominator;
    if (t > 0.0 && u >= 0.0 && u <= 1.0) best = std::min(best, t);
  }
  return best;
}

// A scan of the scene from `laser` with the field of view of the sensor of that beam
// count (LMS200 181 / 361 beams over 180°, UTM-30LX 1081 over 270°), 1 cm range noise.
LaserScan SceneScan(const std::vector<Segment>& scene, const Pose2& laser, int beams) {
  LaserScan scan;
  const double fov = beams == 1081 ? 1.5 * M_PI : M_PI;
  scan.angle_min_rad = -fov / 2.0;
  scan.angle_increment_rad = fov / (beams - 1);
  scan.range_max_m = beams == 1081 ? 30.0 : 8.0;
  std::mt19937 rng(42);
  std::normal_distribution<double> noise(0.0, 0.01);
  for (int i = 0; i < beams; ++i) {
    const double angle = laser.yaw + scan.Bearing(i);
    const double r = RayDistance(scene, laser.translation(), {std::cos(angle), std::sin(angle)});
    scan.ranges_m.push_back(
        static_cast<float>(r < scan.range_max_m ? r + noise(rng) : scan.range_max_m));
  }
  return scan;
}

// Steady state of mapping: the grid already holds the room, the robot moves a little
// between insertions (poses cycle through a small set, as successive scans would).
// Arguments: beams; 1 with the default weak-miss margin near walls, 0 without.
void BM_InsertScan(benchmark::State& state) {
  const int beams = static_cast<int>(state.range(0));
  OccupancyGridOptions options;
  if (state.range(1) == 0) options.miss_margin_m = 0.0;
  const std::vector<Segment> scene = OfficeScene();
  std::vector<Pose2> poses;
  std::vector<LaserScan> scans;
  for (int k = 0; k < 16; ++k) {
    poses.emplace_back(-1.5 + 0.2 * k, -0.5 + 0.05 * k, 0.3 + 0.1 * k);
    scans.push_back(SceneScan(scene, poses.back(), beams));
  }
  OccupancyGrid grid(options);
  for (int k = 0; k < 16; ++k) grid.InsertScan(scans[k], poses[k]);
  // Cells traced per scan (as InsertScan does: no-returns clear 5 m), for the cost per cell.
  double cells = 0.0;
  for (int j = 0; j < 16; ++j) {
    const CellIndex origin = grid.WorldToCell(poses[j].x, poses[j].y);
    for (int i = 0; i < beams; ++i) {
      const double r = scans[j].IsHit(i) ? scans[j].ranges_m[i] : 5.0;
      const double angle = poses[j].yaw + scans[j].Bearing(i);
      const CellIndex end =
          grid.WorldToCell(poses[j].x + r * std::cos(angle), poses[j].y + r * std::sin(angle));
      cells += std::max(std::abs(end.x - origin.x), std::abs(end.y - origin.y)) + 1;
    }
  }
  std::size_t k = 0;
  for (auto _ : state) {
    grid.InsertScan(scans[k], poses[k], 0.5);
    k = (k + 1) % scans.size();
  }
  state.SetItemsProcessed(state.iterations() * beams);
  state.counters["cells_per_scan"] = cells / 16.0;
}
BENCHMARK(BM_InsertScan)->ArgsProduct({{181, 361, 1081}, {0, 1}})->Unit(benchmark::kMicrosecond);

// A virtual scan of the mapped room (the per-particle cost of a ray-cast measurement).
void BM_CastScan(benchmark::State& state) {
  const int beams = static_cast<int>(state.range(0));
  const std::vector<Segment> scene = OfficeScene();
  const Pose2 laser(-0.5, 0.2, 0.4);
  const LaserScan scan = SceneScan(scene, laser, beams);
  OccupancyGrid grid;
  for (int k = 0; k < 5; ++k) grid.InsertScan(scan, laser);
  std::vector<float> ranges;
  for (auto _ : state) {
    CastScan(grid, laser, scan, 30.0, &ranges);
    benchmark::DoNotOptimize(ranges.data());
  }
  state.SetItemsProcessed(state.iterations() * beams);
}
BENCHMARK(BM_CastScan)->Arg(181)->Arg(1081)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hslam::mapping

BENCHMARK_MAIN();
