// The FastSLAM front end on the simulated office of the first paper (30 m x 20 m, +10 %
// left-wheel error): its Fig. 2 as a test, the IMU-only modes of the second paper, both
// map modes and both measurement models, determinism, and recovery from blank scans.
#include "frontend/fastslam.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/builtin_worlds.h"
#include "core/odometry_interpolation.h"
#include "core/simulator.h"
#include "evaluation/trajectory_metrics.h"
#include "frontend/fastslam_runner.h"

namespace hslam::frontend {
namespace {

const SimulationResult& Office() {
  static const SimulationResult* const result = [] {
    auto* sim = new SimulationResult;
    BuiltinWorld world;
    EXPECT_TRUE(MakeBuiltinWorld("office", &world).ok());
    SimulatorOptions options;
    options.seed = 1;
    options.imu = true;
    EXPECT_TRUE(Simulate(world, options, sim).ok());
    return sim;
  }();
  return *result;
}

struct FilterRun {
  Trajectory trajectory;
  FastSlamStats stats;
  double ate_rmse_m = std::numeric_limits<double>::infinity();
};

FilterRun RunOn(const SensorLog& log, const Trajectory& groundtruth, FastSlamOptions options) {
  FastSlam filter(options);
  FilterRun run;
  EXPECT_TRUE(RunFastSlam(log, LaserOdometryOptions{}, &filter).ok());
  run.trajectory = filter.BestTrajectory();
  run.stats = filter.stats();
  EXPECT_EQ(run.trajectory.size(), groundtruth.size());
  run.ate_rmse_m = evaluation::ComputeAte(run.trajectory, groundtruth).position_error_m.rmse;
  return run;
}

FastSlamOptions Options(MotionSource motion, int particles = 30) {
  FastSlamOptions options;
  options.motion = motion;
  options.particles.count = particles;
  return options;
}

TEST(FastSlamTest, CorrectsTheWheelErrorThatMakesOdometryDriftMetres) {
  const SimulationResult& sim = Office();
  const double odometry_ate =
      evaluation::ComputeAte(OdometryAtScans(sim.log), sim.groundtruth).position_error_m.rmse;
  // The default filter (50 particles): the product's configuration.
  const FilterRun run = RunOn(sim.log, sim.groundtruth, FastSlamOptions{});
  EXPECT_GT(odometry_ate, 3.0);
  EXPECT_LE(run.ate_rmse_m, 0.10);
  EXPECT_GT(run.stats.updates, 300);
  EXPECT_GT(run.stats.resamplings, 0);
  EXPECT_EQ(run.stats.collapses, 0);
}

TEST(FastSlamTest, LaserAloneTracks) {
  const SimulationResult& sim = Office();
  EXPECT_LE(RunOn(sim.log, sim.groundtruth, Options(MotionSource::kLaser)).ate_rmse_m, 0.15);
}

TEST(FastSlamTest, ImuVelocityModeWithoutWheelOdometry) {
  const SimulationResult& sim = Office();
  EXPECT_LE(RunOn(sim.log, sim.groundtruth, Options(MotionSource::kImuVelocity)).ate_rmse_m, 0.20);
}

TEST(FastSlamTest, ImuPsmModeWithoutWheelOdometry) {
  const SimulationResult& sim = Office();
  EXPECT_LE(RunOn(sim.log, sim.groundtruth, Options(MotionSource::kImuPsm)).ate_rmse_m, 0.20);
}

TEST(FastSlamTest, LikelihoodFieldWeightsTrack) {
  const SimulationResult& sim = Office();
  FastSlamOptions options = Options(MotionSource::kOdometry);
  options.measurement = MeasurementModel::kLikelihoodField;
  EXPECT_LE(RunOn(sim.log, sim.groundtruth, options).ate_rmse_m, 0.15);
}

TEST(FastSlamTest, PerParticleMapsTrack) {
  const SimulationResult& sim = Office();
  FastSlamOptions options = Options(MotionSource::kOdometry, 8);
  options.map_mode = MapMode::kPerParticle;
  const FilterRun run = RunOn(sim.log, sim.groundtruth, options);
  EXPECT_LE(run.ate_rmse_m, 0.15);
}

TEST(FastSlamTest, SameSeedSameTrajectoryOtherSeedAnother) {
  const SimulationResult& sim = Office();
  SensorLog log = sim.log;
  log.scans.resize(800);
  log.BuildEventStream();
  Trajectory truth(sim.groundtruth.begin(), sim.groundtruth.begin() + 800);
  FastSlamOptions options = Options(MotionSource::kOdometry, 20);
  const FilterRun a = RunOn(log, truth, options);
  const FilterRun b = RunOn(log, truth, options);
  options.seed = 2;
  const FilterRun c = RunOn(log, truth, options);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  bool any_difference = false;
  for (std::size_t k = 0; k < a.trajectory.size(); ++k) {
    EXPECT_EQ(a.trajectory[k].pose.x, b.trajectory[k].pose.x) << k;
    EXPECT_EQ(a.trajectory[k].pose.yaw, b.trajectory[k].pose.yaw) << k;
    any_difference |= a.trajectory[k].pose.x != c.trajectory[k].pose.x;
  }
  EXPECT_TRUE(any_difference);
}

TEST(FastSlamTest, BlankScansNeverCrashAndTrackingResumes) {
  const SimulationResult& sim = Office();
  SensorLog log = sim.log;
  // 1 s of all-max-range scans: no measurement, the filter coasts on odometry (whose
  // +10 % wheel error turns the heading by 0.25 rad per metre, so a much longer blind
  // stretch leaves the refinement's reach).
  for (int k = 1200; k < 1210; ++k)
    for (float& r : log.scans[k].ranges_m) r = static_cast<float>(log.scans[k].range_max_m);
  // ... and 1 s of NaN readings.
  for (int k = 2000; k < 2010; ++k)
    for (float& r : log.scans[k].ranges_m) r = std::numeric_limits<float>::quiet_NaN();
  const FilterRun run = RunOn(log, sim.groundtruth, Options(MotionSource::kOdometry));
  for (const StampedPose& p : run.trajectory)
    ASSERT_TRUE(std::isfinite(p.pose.x) && std::isfinite(p.pose.y) && std::isfinite(p.pose.yaw));
  EXPECT_LE(run.ate_rmse_m, 0.30);
}

TEST(FastSlamTest, KidnappedScansDoNotBreakTheFilter) {
  const SimulationResult& sim = Office();
  SensorLog log = sim.log;
  // From scan 1500 on, the laser sees the world from 2 m further east while odometry
  // does not: the scans fit nowhere until the map around them is rebuilt.
  for (int k = 1500; k < 1560; ++k) {
    std::mt19937_64 rng(k);
    const Pose2 elsewhere = sim.groundtruth[k].pose * Pose2(0.0, 0.0, 1.2);
    LaserOptions laser;
    SimulateLaserScan(sim.world, laser, elsewhere, rng, &log.scans[k]);
  }
  const FilterRun run = RunOn(log, sim.groundtruth, Options(MotionSource::kOdometry));
  for (const StampedPose& p : run.trajectory)
    ASSERT_TRUE(std::isfinite(p.pose.x) && std::isfinite(p.pose.y));
  EXPECT_GT(run.stats.updates, 300);
}

TEST(FastSlamTest, MissingInputsAreAnError) {
  SensorLog log = Office().log;
  log.imu.clear();
  log.BuildEventStream();
  FastSlam filter(Options(MotionSource::kImuVelocity));
  const Status status = RunFastSlam(log, LaserOdometryOptions{}, &filter);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("IMU"), std::string::npos);
}

TEST(FastSlamTest, InvalidOptionsAreRejected) {
  FastSlamOptions options;
  options.energy_c = 0.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("energy_c"), std::string::npos);
  MotionSource motion;
  EXPECT_FALSE(ParseMotionSource("wheels", &motion));
  EXPECT_TRUE(ParseMotionSource("imu-psm", &motion));
  EXPECT_EQ(motion, MotionSource::kImuPsm);
}

}  // namespace
}  // namespace hslam::frontend
