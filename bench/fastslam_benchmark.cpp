// The FastSLAM front end per scan (laser odometry, Eq. 1 prediction, refinement, Eq. 2
// weights, map update, resampling), by particle count and map mode, on the simulated
// office (LMS200, 181 beams). items_per_second is scans per second (CPU time): its
// inverse is the mean time per scan.
// Run: build/bin/fastslam_benchmark --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>

#include "core/builtin_worlds.h"
#include "core/simulator.h"
#include "frontend/fastslam.h"
#include "frontend/fastslam_runner.h"

namespace hslam::frontend {
namespace {

// The first 60 s of the office run: 600 scans, about 25 m of driving.
const SensorLog& OfficeLog() {
  static const SensorLog* const log = [] {
    BuiltinWorld world;
    SimulationResult sim;
    if (!MakeBuiltinWorld("office", &world).ok() || !Simulate(world, {}, &sim).ok()) {
      std::fprintf(stderr, "fastslam_benchmark: simulation failed\n");
      std::exit(1);
    }
    auto* result = new SensorLog(std::move(sim.log));
    result->scans.resize(600);
    result->BuildEventStream();
    return result;
  }();
  return *log;
}

void BM_FastSlamPerScan(benchmark::State& state) {
  FastSlamOptions options;
  options.particles.count = static_cast<int>(state.range(0));
  options.map_mode = state.range(1) == 0 ? MapMode::kWeighted : MapMode::kPerParticle;
  const SensorLog& log = OfficeLog();
  int updates = 0;
  for (auto _ : state) {
    FastSlam filter(options);
    if (!RunFastSlam(log, LaserOdometryOptions{}, &filter).ok()) state.SkipWithError("run failed");
    updates = filter.stats().updates;
    benchmark::DoNotOptimize(filter.BestPose());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(log.scans.size()));
  state.counters["updates"] = updates;
}
BENCHMARK(BM_FastSlamPerScan)
    ->ArgNames({"particles", "per_particle"})
    ->Args({10, 0})
    ->Args({30, 0})
    ->Args({50, 0})
    ->Args({50, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hslam::frontend

BENCHMARK_MAIN();
