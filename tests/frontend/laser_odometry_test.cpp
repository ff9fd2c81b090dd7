#include "frontend/laser_odometry.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/builtin_worlds.h"
#include "core/carmen_reader.h"
#include "core/odometry_interpolation.h"
#include "core/simulator.h"
#include "evaluation/trajectory_metrics.h"
#include "tests/testing/test_support.h"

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

// One lap of corridor-loop with the default wheel error, simulated once per process.
const SimulationResult& CorridorLoop() {
  static const SimulationResult* const run = [] {
    auto* result = new SimulationResult;
    BuiltinWorld world;
    EXPECT_TRUE(MakeBuiltinWorld("corridor-loop", &world).ok());
    EXPECT_TRUE(Simulate(world, SimulatorOptions{}, result).ok());
    return result;
  }();
  return *run;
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
  // The ATE is the drift of the track (most of it from the corridor at 280 s); the
  // RPE is what the matches get right scan by scan.
  EXPECT_LT(psm_ate.position_error_m.rmse, 0.27);
  EXPECT_LT(evaluation::ComputeRpe(psm, run.groundtruth).translation_error_m.mean, 0.015);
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

// corridor-loop's north corridor is 44 m of plain walls: there the track's along-corridor
// motion is the odometry's, and the +10 % left wheel makes it 5 % long. Calibrated
// against the matches of the three corridors before it, the odometry carries it right.
TEST(LaserOdometryTest, CalibratedOdometryCarriesAFeaturelessCorridor) {
  const SimulationResult& run = CorridorLoop();
  const Trajectory wheel = OdometryAtScans(run.log);
  const auto track = [&](bool calibrate, LaserOdometryStats* stats) {
    LaserOdometryOptions options;
    options.calibration.enabled = calibrate;
    LaserOdometry odometry(options);
    Trajectory trajectory;
    for (size_t i = 0; i < run.log.scans.size(); ++i)
      trajectory.push_back(
          {run.log.scans[i].time_s, odometry.Process(run.log.scans[i], wheel[i].pose)});
    *stats = odometry.stats();
    return evaluation::ComputeAte(trajectory, run.groundtruth).position_error_m.rmse;
  };
  LaserOdometryStats raw_stats, calibrated_stats;
  const double raw_ate = track(false, &raw_stats);
  const double calibrated_ate = track(true, &calibrated_stats);
  EXPECT_GT(raw_ate, 0.9);          // 1.16 m when measured
  EXPECT_LT(calibrated_ate, 0.45);  // 0.32 m
  EXPECT_EQ(raw_stats.calibration_samples, 0);
  EXPECT_GT(calibrated_stats.calibration_samples, 200);
  EXPECT_NEAR(calibrated_stats.odometry_scale, 1.0 / 1.05, 0.01);
}

// corridor-loop's south corridor, x = 15..60 m: doors and pilasters, but seldom one within
// the laser's range ahead. PSM's few constraints along it claim millimetres and are off by
// decimetres; with the wheel odometry deciding along the corridor the track keeps its length.
TEST(LaserOdometryTest, OdometryDecidesAlongACorridor) {
  const SimulationResult& run = CorridorLoop();
  const Trajectory wheel = OdometryAtScans(run.log);
  // The scans at 10 s and 100 s: 45 m straight east.
  const std::size_t first = 100, last = 1000;
  ASSERT_LT(last, run.groundtruth.size());
  ASSERT_NEAR(run.groundtruth[first].pose.x, 14.75, 0.1);
  ASSERT_NEAR(run.groundtruth[last].pose.x, 59.75, 0.1);
  const Pose2 truth = run.groundtruth[first].pose.Inverse() * run.groundtruth[last].pose;
  const auto along_error = [&](bool odometry_along_corridors) {
    LaserOdometryOptions options;
    options.odometry_along_corridors = odometry_along_corridors;
    LaserOdometry odometry(options);
    Trajectory trajectory;
    for (size_t i = 0; i <= last; ++i)
      trajectory.push_back(
          {run.log.scans[i].time_s, odometry.Process(run.log.scans[i], wheel[i].pose)});
    EXPECT_GT(odometry.stats().corridor_scans, 300);
    return (trajectory[first].pose.Inverse() * trajectory[last].pose).x - truth.x;
  };
  const double with = along_error(true);
  const double without = along_error(false);
  std::printf("along-corridor error over 45 m: %.3f m (PSM deciding: %.3f m)\n", with, without);
  EXPECT_LT(std::abs(with), 0.15);
  EXPECT_GT(std::abs(without), 0.3);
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

namespace hslam::frontend {
namespace {

// The largest error of one scan-to-scan step of `track` against the truth (metres), over
// the steps into scans [first, last).
double WorstStepError(const Trajectory& track, const Trajectory& truth, size_t first = 1,
                      size_t last = SIZE_MAX) {
  double worst = 0.0;
  for (size_t i = std::max<size_t>(first, 1); i < last && i < track.size() && i < truth.size();
       ++i) {
    const Pose2 step = Between(track[i - 1].pose, track[i].pose);
    const Pose2 true_step = Between(truth[i - 1].pose, truth[i].pose);
    worst = std::max(worst, Between(true_step, step).Norm());
  }
  return worst;
}

// Something appears close in front of the robot for one scan (a person stepping by, a
// door): a board 0.9 m ahead across the middle 30 % of the view, in every 37th scan.
// Seeded by odometry, PSM then often stops unconverged at a pose far from the guess that
// fits the scan no better than the guess; such a match must not move the track (its
// information is that of a wrong association and would win the fusion; as the new
// reference it would offset the rest of the track). Judged over the occluded scans and the
// ten after each (matched against it when it became the reference); elsewhere the track's
// steps are the matcher's business (the office corridor's along-axis slips reach 0.28 m).
TEST(LaserOdometryTest, AnOccluderDoesNotPullTheTrackAway) {
  const SimulationResult run = SimulateOffice(7);
  const Trajectory wheel = OdometryAtScans(run.log);
  std::vector<LaserScan> scans = run.log.scans;
  constexpr size_t kFirstOccluded = 20, kOccludedEvery = 37, kAfter = 10;
  for (size_t i = kFirstOccluded; i < scans.size(); i += kOccludedEvery) {
    LaserScan& scan = scans[i];
    const int width = static_cast<int>(0.3 * scan.size());
    const int first = (scan.size() - width) / 2;
    for (int j = first; j < first + width; ++j)
      scan.ranges_m[j] =
          std::min(scan.ranges_m[j], static_cast<float>(0.9 / std::cos(scan.Bearing(j))));
  }
  const auto worst_step = [&](const LaserOdometryOptions& options, LaserOdometryStats* stats) {
    LaserOdometry odometry(options);
    Trajectory track;
    for (size_t i = 0; i < scans.size(); ++i)
      track.push_back({scans[i].time_s, odometry.Process(scans[i], wheel[i].pose)});
    *stats = odometry.stats();
    double worst = 0.0;
    for (size_t i = kFirstOccluded; i < scans.size(); i += kOccludedEvery)
      worst = std::max(worst, WorstStepError(track, run.groundtruth, i, i + kAfter + 1));
    return worst;
  };
  LaserOdometryStats stats;
  EXPECT_LT(worst_step(LaserOdometryOptions{}, &stats), 0.2);
  const int gated = stats.gated;
  // Without the check (every unconverged match inside the gate kept) the track jumps.
  LaserOdometryOptions trusting;
  trusting.unconverged_gate_chi2 = trusting.gate_chi2;
  EXPECT_GT(worst_step(trusting, &stats), 0.5);
  EXPECT_GT(gated, stats.gated);
}

// The case found on Freiburg 079: at 2109.72 s a person steps in front of the stopping
// robot (a third of the view at 1 m); the odometry-seeded match stops unconverged 0.6 m
// and 0.14 rad from the guess, inside the gate. The hand-made relation over it says
// 0.199 m / -0.021 rad.
TEST(LaserOdometryTest, Fr079PersonInFrontOfTheStoppingRobot) {
  HSLAM_REQUIRE_DATA("radish/fr079.clf.bz2", log_path);
  SensorLog log;
  ASSERT_TRUE(ReadCarmenLog(log_path, {}, &log).ok());
  const Trajectory wheel = OdometryAtScans(log);
  ASSERT_EQ(wheel.size(), log.scans.size());
  // From the reference scan in use at 2109.72 s in the whole-log run.
  const auto track = [&](const LaserOdometryOptions& options) {
    LaserOdometry odometry(options);
    Trajectory poses;
    for (size_t i = 0; i < log.scans.size(); ++i)
      if (log.scans[i].time_s > 2103.9 && log.scans[i].time_s < 2110.4)
        poses.push_back({log.scans[i].time_s, odometry.Process(log.scans[i], wheel[i].pose)});
    return poses;
  };
  const auto relation_error = [](const Trajectory& poses) {
    const auto at = [&](double time_s) {
      for (const StampedPose& p : poses)
        if (std::abs(p.time_s - time_s) < 1e-3) return p.pose;
      ADD_FAILURE() << "no pose at " << time_s;
      return Pose2();
    };
    return Between(Pose2(0.199100, 0.006800, -0.020580), Between(at(2109.080240), at(2110.370270)));
  };
  const Pose2 error = relation_error(track(LaserOdometryOptions{}));
  EXPECT_LT(error.Norm(), 0.05);
  EXPECT_LT(std::abs(error.yaw), 0.03);
  LaserOdometryOptions trusting;
  trusting.unconverged_gate_chi2 = trusting.gate_chi2;
  EXPECT_GT(relation_error(track(trusting)).Norm(), 0.3);  // the old behaviour
}

}  // namespace
}  // namespace hslam::frontend
