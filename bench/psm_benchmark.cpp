// Polar Scan Matching speed: one match of a simulated office scan pair per iteration, for
// the three laser presets (181, 682 and 1081 beams) and an LMS200 at 0.5° (361 beams, as
// in Freiburg 079), and the preprocessing alone.
#include <benchmark/benchmark.h>

#include <random>

#include "core/builtin_worlds.h"
#include "core/simulator.h"
#include "frontend/polar_scan_matcher.h"

namespace hslam::frontend {
namespace {

LaserPreset PresetFor(int beams) {
  if (beams >= 1000) return LaserPreset::kHokuyoUtm30lx;
  if (beams >= 600) return LaserPreset::kHokuyoUrg04lx;
  return LaserPreset::kSickLms200;
}

struct Pair {
  LaserScan reference_scan, current_scan;
  Pose2 motion;
};

// Pairs at poses around the office, current scan 0.15 m / 3 degrees from the reference.
std::vector<Pair> MakePairs(int beams, int count) {
  BuiltinWorld office;
  MakeBuiltinWorld("office", &office);
  LaserOptions laser = MakeLaserOptions(PresetFor(beams));
  laser.beams = beams;  // 361: the LMS200 at half-degree resolution
  std::mt19937_64 rng(1);
  std::vector<Pair> pairs(count);
  for (int i = 0; i < count; ++i) {
    const Eigen::Vector2d at = office.route.waypoints_m[i % office.route.waypoints_m.size()];
    const Pose2 pose(at.x(), at.y(), 0.7 * i);
    pairs[i].motion = Pose2(0.12, 0.09, 0.05);
    SimulateLaserScan(office.world, laser, pose, rng, &pairs[i].reference_scan);
    SimulateLaserScan(office.world, laser, pose * pairs[i].motion, rng, &pairs[i].current_scan);
  }
  return pairs;
}

void BM_PsmMatch(benchmark::State& state) {
  const std::vector<Pair> pairs = MakePairs(static_cast<int>(state.range(0)), 16);
  PolarScanMatcher matcher;
  std::vector<PolarScan> references(pairs.size()), currents(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    matcher.Prepare(pairs[i].reference_scan, &references[i]);
    matcher.Prepare(pairs[i].current_scan, &currents[i]);
  }
  size_t i = 0;
  int converged = 0;
  for (auto _ : state) {
    // Start from the zero-motion guess: the matcher has the whole motion to find.
    const PsmResult result = matcher.Match(references[i], currents[i], Pose2());
    converged += result.ok();
    benchmark::DoNotOptimize(result);
    i = (i + 1) % pairs.size();
  }
  state.counters["beams"] = static_cast<double>(pairs[0].reference_scan.size());
  state.counters["converged_%"] = 100.0 * converged / state.iterations();
}
BENCHMARK(BM_PsmMatch)->Arg(181)->Arg(361)->Arg(682)->Arg(1081)->Unit(benchmark::kMicrosecond);

void BM_PsmPrepare(benchmark::State& state) {
  const std::vector<Pair> pairs = MakePairs(static_cast<int>(state.range(0)), 4);
  PolarScanMatcher matcher;
  PolarScan out;
  size_t i = 0;
  for (auto _ : state) {
    matcher.Prepare(pairs[i].reference_scan, &out);
    benchmark::DoNotOptimize(out.valid_count);
    i = (i + 1) % pairs.size();
  }
}
BENCHMARK(BM_PsmPrepare)->Arg(181)->Arg(361)->Arg(682)->Arg(1081)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hslam::frontend

BENCHMARK_MAIN();
