#include "frontend/laser_odometry.h"

#include <gtest/gtest.h>

#include "core/builtin_worlds.h"
#include "core/odometry_interpolation.h"
#include "core/simulator.h"
#include "evaluation/trajectory_metrics.h"

namespace hslam::frontend {
namespace {

SimulationResult SimulateOffice(std::uint64_t seed) {
  BuiltinWorld office;
  EXPECT_TRUE(MakeBuiltinWorld("office", &office).ok());
  SimulatorOptions options;
  options.seed = seed;  // default +10 % left-wheel error
  SimulationResult run;
  EXPECT_TRUE(Simulate(office, options, &run).ok());
  return run;
}

Trajectory RunLaserOdometry(const SimulationResult& run, bool use_odometry,
                            LaserOdometryStats* stats) {
  LaserOdometryOptions options;
  options.use_odometry = use_odometry;
  LaserOdometry odometry(options);
  const Trajectory wheel = OdometryAtScans(run.log);
  Trajectory trajectory;
  for (size_t i = 0; i < run.log.scans.size(); ++i)
    trajectory.push_back(
        {run.log.scans[i].time_s, odometry.Process(run.log.scans[i], wheel[i].pose)});
  *stats = odometry.stats();
  return trajectory;
}

// The first paper's Fig. 2 setting: with +10 % left-wheel error odometry drifts metres,
// laser odometry seeded by it stays within decimetres.
TEST(LaserOdometryTest, CorrectsTheWheelErrorInTheOffice) {
  const SimulationResult run = SimulateOffice(1);
  const evaluation::AteResult odometry_ate =
      evaluation::ComputeAte(OdometryAtScans(run.log), run.groundtruth);
  LaserOdometryStats stats;
  const Trajectory psm = RunLaserOdometry(run, true, &stats);
  const evaluation::AteResult psm_ate = evaluation::ComputeAte(psm, run.groundtruth);
  EXPECT_GT(odometry_ate.position_error_m.rmse, 2.0);
  EXPECT_LT(psm_ate.position_error_m.rmse, 0.25);
  EXPECT_LT(stats.failed, stats.scans / 100);
  EXPECT_GT(stats.reference_updates, 50);  // the reference is kept, not replaced per scan
  EXPECT_LT(stats.reference_updates, stats.scans / 2);
}

// The second paper's setting without a kinematic model: the laser alone.
TEST(LaserOdometryTest, TracksWithoutOdometry) {
  const SimulationResult run = SimulateOffice(2);
  LaserOdometryStats stats;
  const Trajectory psm = RunLaserOdometry(run, false, &stats);
  const evaluation::AteResult ate = evaluation::ComputeAte(psm, run.groundtruth);
  EXPECT_LT(ate.position_error_m.rmse, 1.0);
  const evaluation::RpeResult rpe = evaluation::ComputeRpe(psm, run.groundtruth);
  EXPECT_LT(rpe.translation_error_m.median, 0.02);
}

TEST(LaserOdometryTest, SameInputGivesTheSameTrajectory) {
  const SimulationResult run = SimulateOffice(3);
  LaserOdometryStats stats;
  const Trajectory a = RunLaserOdometry(run, true, &stats);
  const Trajectory b = RunLaserOdometry(run, true, &stats);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].pose.x, b[i].pose.x);
    ASSERT_EQ(a[i].pose.yaw, b[i].pose.yaw);
  }
}

}  // namespace
}  // namespace hslam::frontend

namespace hslam::frontend {
namespace {

// A wheel-odometry jump of 1 m (slip, a logging glitch) at one scan: the match seeded by
// the constant-velocity extrapolation overrules it, so the track does not jump.
TEST(LaserOdometryTest, OdometryJumpIsOverruledByTheLaser) {
  const SimulationResult run = SimulateOffice(5);
  Trajectory wheel = OdometryAtScans(run.log);
  const Pose2 jump(1.0, 0.0, 0.0);
  for (size_t i = 600; i < wheel.size(); ++i) wheel[i].pose = jump * wheel[i].pose;
  const Trajectory truth(run.groundtruth.begin(), run.groundtruth.begin() + 800);
  const auto max_rpe = [&](const LaserOdometryOptions& options, int* overruled) {
    LaserOdometry odometry(options);
    Trajectory trajectory;
    for (size_t i = 0; i < truth.size(); ++i)
      trajectory.push_back(
          {run.log.scans[i].time_s, odometry.Process(run.log.scans[i], wheel[i].pose)});
    *overruled = odometry.stats().odometry_overruled;
    return evaluation::ComputeRpe(trajectory, truth).translation_error_m.max;
  };
  int overruled = 0;
  EXPECT_LT(max_rpe(LaserOdometryOptions{}, &overruled), 0.15);
  EXPECT_GE(overruled, 1);
  // Without the check the jump goes into the track.
  LaserOdometryOptions trusting;
  trusting.odometry_glitch_m = trusting.odometry_glitch_rad = 1e9;
  EXPECT_GT(max_rpe(trusting, &overruled), 0.5);
  EXPECT_EQ(overruled, 0);
}

}  // namespace
}  // namespace hslam::frontend
