// Large loops with exact truth: a procedural building (hslam simulate --world random) with
// a 361-beam laser, one scan per metre or 20 degrees, and wheel odometry erring as the
// building suite's "moderate" level does. The hybrid must close its loops of hundreds of
// metres and stay near the truth.
#include <gtest/gtest.h>

#include "apps/config.h"
#include "backend/hybrid_slam.h"
#include "core/random_world.h"
#include "core/simulator.h"
#include "evaluation/trajectory_metrics.h"

namespace hslam {
namespace {

constexpr double kDegree = M_PI / 180.0;

TEST(RandomWorldAccuracyTest, ClosesLoopsOfHundredsOfMetres) {
  const BuiltinWorld world = MakeRandomWorld(3);
  SimulatorOptions options;
  options.seed = 3;
  options.laser = MakeLaserOptions(LaserPreset::kSickLms291);
  options.odometry_error = 0.0;
  options.turn_gain_error = 0.02;
  options.heading_drift_rad_per_m = 0.05 * kDegree;
  options.heading_walk_rad_per_sqrt_m = 0.3 * kDegree;
  options.scan_spacing_m = 1.0;
  options.scan_angle_rad = 20.0 * kDegree;
  SimulationResult sim;
  ASSERT_TRUE(Simulate(world, options, &sim).ok());
  ASSERT_GT(sim.distance_m, 1000.0);
  backend::HybridSlamRun run;
  ASSERT_TRUE(backend::RunHybridSlam(sim.log, apps::HslamConfig{}.HybridOptions(), &run).ok());
  const double ate = evaluation::ComputeAte(run.trajectory, sim.groundtruth).position_error_m.rmse;
  const backend::BackEndStats& stats = run.back_end->stats();
  std::printf("random world 3: %.0f m, hybrid ATE %.3f m, %d loops (%d from the drift search)\n",
              sim.distance_m, ate, stats.loops_added - stats.loops_rejected, stats.loops_drift);
  // Today 0.130 m, 213 loops.
  EXPECT_LT(ate, 0.20);
  EXPECT_GT(stats.loops_added - stats.loops_rejected, 100);
}

}  // namespace
}  // namespace hslam
