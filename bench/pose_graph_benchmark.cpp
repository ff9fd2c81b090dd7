// Pose-graph optimisation speed: a simulated Manhattan-world graph (tests/backend/
// simulated_pose_graph.h: unit steps, ±90° turns, 5 cm / 0.01 rad edge noise, three loop
// edges per node, about 1.6 visits per grid cell) optimised from its noisy odometry with the
// default options (the linear initial guess, Cauchy loss on the loops,
// SPARSE_NORMAL_CHOLESKY with SuiteSparse, one thread). Building the Ceres problem is not
// timed; the optimisation, initial guess included, is. CPU time is the whole process's, so
// that OpenMP threads of CHOLMOD's would show (with one thread there are none).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "backend/pose_graph_2d.h"
#include "tests/backend/simulated_pose_graph.h"

namespace hslam::backend {
namespace {

void BM_PoseGraphOptimize(benchmark::State& state) {
  testing::SimulatedPoseGraphOptions simulation;
  simulation.num_nodes = static_cast<int>(state.range(0));
  simulation.num_loop_edges = 3 * simulation.num_nodes;
  // The same density of revisits at every size: about 1.6 nodes per grid cell.
  simulation.box_steps = static_cast<int>(std::lround(std::sqrt(simulation.num_nodes / 1.6)));
  const testing::SimulatedPoseGraph simulated = testing::MakeSimulatedPoseGraph(simulation);
  PoseGraphSummary summary;
  for (auto _ : state) {
    state.PauseTiming();
    auto graph = std::make_unique<PoseGraph2D>();
    if (!testing::AddSimulatedPoseGraph(simulated, 0, simulation.num_nodes, graph.get()).ok()) {
      state.SkipWithError("could not build the graph");
      break;
    }
    state.ResumeTiming();
    if (!graph->Optimize(&summary).ok()) {
      state.SkipWithError("optimisation failed");
      break;
    }
    state.PauseTiming();
    graph.reset();
    state.ResumeTiming();
  }
  state.counters["nodes"] = simulation.num_nodes;
  state.counters["edges"] = static_cast<double>(simulated.edges.size());
  state.counters["iterations"] = summary.iterations;
  state.counters["converged"] = summary.converged;
  state.counters["final_cost"] = summary.final_cost;
}
BENCHMARK(BM_PoseGraphOptimize)
    ->Arg(1000)
    ->Arg(5000)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime();

}  // namespace
}  // namespace hslam::backend

BENCHMARK_MAIN();
