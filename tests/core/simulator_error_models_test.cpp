// The simulator's LMS291 preset, range quantisation, odometry heading errors and scan
// thinning (core/simulator.h): each changes what it should and leaves the truth alone.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "core/simulator.h"
#include "tests/core/simulation_helpers.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

constexpr double kDegree = M_PI / 180.0;

// The odometry's heading minus the true heading at each scan, both unwrapped.
std::vector<double> HeadingErrors(const SimulationResult& result) {
  std::vector<double> errors;
  double odom = 0.0;
  double truth = 0.0;
  for (size_t s = 0; s < result.log.scans.size(); ++s) {
    if (s > 0) {
      odom +=
          WrapAngle(result.log.scans[s].odom_pose->yaw - result.log.scans[s - 1].odom_pose->yaw);
      truth += WrapAngle(result.groundtruth[s].pose.yaw - result.groundtruth[s - 1].pose.yaw);
    }
    errors.push_back(odom - truth);
  }
  return errors;
}

// Ground truth, bit for bit.
void ExpectSameTruth(const SimulationResult& a, const SimulationResult& b) {
  ASSERT_EQ(a.groundtruth.size(), b.groundtruth.size());
  for (size_t s = 0; s < a.groundtruth.size(); ++s) {
    ASSERT_EQ(a.groundtruth[s].time_s, b.groundtruth[s].time_s);
    ASSERT_EQ(a.groundtruth[s].pose.x, b.groundtruth[s].pose.x) << "scan " << s;
    ASSERT_EQ(a.groundtruth[s].pose.y, b.groundtruth[s].pose.y) << "scan " << s;
    ASSERT_EQ(a.groundtruth[s].pose.yaw, b.groundtruth[s].pose.yaw) << "scan " << s;
  }
}

TEST(SimulatorLaserTest, Lms291ScansHave361BeamsHalfADegreeApartAt5Hz) {
  const LaserOptions laser = MakeLaserOptions(LaserPreset::kSickLms291);
  EXPECT_EQ(laser.beams, 361);
  EXPECT_NEAR(laser.field_of_view_rad, M_PI, 1e-12);
  EXPECT_DOUBLE_EQ(laser.range_max_m, 30.0);
  EXPECT_DOUBLE_EQ(laser.range_noise_m, 0.01);
  EXPECT_DOUBLE_EQ(laser.rate_hz, 5.0);
  EXPECT_EQ(LaserPresetName(LaserPreset::kSickLms291), "lms291");
  SimulatorOptions options = NoiseFree();
  options.laser = laser;
  const SimulationResult result = SimulateBuiltin("office", options);
  ASSERT_GT(result.log.scans.size(), 1000u);
  for (size_t s = 0; s < result.log.scans.size(); s += 50) {
    const LaserScan& scan = result.log.scans[s];
    ASSERT_EQ(scan.size(), 361);
    ASSERT_NEAR(scan.time_s, 0.2 * s, 1e-9);
    EXPECT_NEAR(scan.angle_increment_rad, 0.5 * kDegree, 1e-12);
    EXPECT_NEAR(scan.Bearing(0), -M_PI / 2, 1e-12);
    EXPECT_NEAR(scan.Bearing(180), 0.0, 1e-12);
    EXPECT_NEAR(scan.Bearing(360), M_PI / 2, 1e-12);
    EXPECT_DOUBLE_EQ(scan.range_max_m, 30.0);
  }
  EXPECT_EQ(result.log.params.at("laser_front_laser_resolution"), "0.5");
}

// Every valid reading of `result` is a multiple of `step_m` (float precision) and at most
// the max range; returns how many were checked.
int ExpectMultiplesOf(const SimulationResult& result, double step_m, double range_max_m) {
  int checked = 0;
  for (const LaserScan& scan : result.log.scans) {
    for (const float r : scan.ranges_m) {
      if (std::isnan(r) || r == static_cast<float>(range_max_m)) continue;
      EXPECT_LE(r, range_max_m);
      const double steps = r / step_m;
      EXPECT_NEAR(steps, std::round(steps), 1e-5) << r;
      if (std::abs(steps - std::round(steps)) > 1e-5) return checked;
      ++checked;
    }
  }
  return checked;
}

TEST(SimulatorLaserTest, RangeStepRoundsEveryHitToTheNearestMultiple) {
  SimulatorOptions options = NoiseFree();
  options.laser.range_step_m = 0.05;
  const SimulationResult result = SimulateBuiltin("office", options);
  EXPECT_GT(ExpectMultiplesOf(result, 0.05, 8.0), 300000);
  // Noise-free, each reading is the cast range rounded: within half a step of it.
  double max_error_m = 0.0;
  for (size_t s = 0; s < result.log.scans.size(); s += 11) {
    const LaserScan& scan = result.log.scans[s];
    const Pose2& pose = result.groundtruth[s].pose;
    for (int i = 0; i < scan.size(); ++i) {
      const double cast = result.world.CastRay(pose.translation(), pose.yaw + scan.Bearing(i), 8.0);
      if (std::isinf(cast)) continue;
      const double error_m = std::abs(scan.ranges_m[i] - cast);
      ASSERT_LE(error_m, 0.025 + 1e-6) << "scan " << s << " beam " << i;
      max_error_m = std::max(max_error_m, error_m);
    }
  }
  EXPECT_GT(max_error_m, 0.02);  // the rounding is really there
  EXPECT_EQ(result.log.params.at("hslam_sim_range_step"), "0.05");

  // With noise, and a step that does not divide the max range: the last multiple below.
  SimulatorOptions noisy;
  noisy.laser.range_step_m = 0.3;
  const SimulationResult coarse = SimulateBuiltin("office", noisy);
  EXPECT_GT(ExpectMultiplesOf(coarse, 0.3, 8.0), 300000);
  // Off, the readings are not on a 5 cm grid.
  int off_grid = 0;
  // Named: a range-for over a member of the returned temporary would read it destroyed.
  const SimulationResult plain = SimulateBuiltin("office", NoiseFree());
  for (const float r : plain.log.scans[100].ranges_m) {
    const double steps = r / 0.05;
    off_grid += std::abs(steps - std::round(steps)) > 1e-3 ? 1 : 0;
  }
  EXPECT_GT(off_grid, 100);
}

TEST(SimulatorOdometryTest, TurnGainErrorScalesTheReportedTurnOnly) {
  SimulatorOptions options = NoiseFree();
  const SimulationResult exact = SimulateBuiltin("office", options);
  options.turn_gain_error = 0.05;
  const SimulationResult gained = SimulateBuiltin("office", options);
  ExpectSameTruth(exact, gained);
  // Between any two scans the odometry turns 1.05 x the true turn (exact wheels).
  double total_true_rad = 0.0;
  for (size_t s = 1; s < gained.log.scans.size(); ++s) {
    const double odom =
        WrapAngle(gained.log.scans[s].odom_pose->yaw - gained.log.scans[s - 1].odom_pose->yaw);
    const double truth =
        WrapAngle(gained.groundtruth[s].pose.yaw - gained.groundtruth[s - 1].pose.yaw);
    ASSERT_NEAR(odom, 1.05 * truth, 1e-9) << "scan " << s;
    total_true_rad += std::abs(truth);
  }
  EXPECT_GT(total_true_rad, 20.0);  // the office route turns a lot
  // The distances are the wheels': each odometry step's length is the true one.
  const Pose2 step_odom =
      Between(*gained.log.scans[500].odom_pose, *gained.log.scans[501].odom_pose);
  const Pose2 step_true = Between(gained.groundtruth[500].pose, gained.groundtruth[501].pose);
  EXPECT_NEAR(step_odom.Norm(), step_true.Norm(), 1e-4);
  EXPECT_EQ(std::memcmp(gained.log.scans[700].ranges_m.data(), exact.log.scans[700].ranges_m.data(),
                        181 * sizeof(float)),
            0);
}

TEST(SimulatorOdometryTest, HeadingDriftAddsItsRatePerMetreTravelled) {
  SimulatorOptions options = NoiseFree();
  options.heading_drift_rad_per_m = 0.5 * kDegree;
  const SimulationResult result = SimulateBuiltin("office", options);
  ExpectSameTruth(SimulateBuiltin("office", NoiseFree()), result);
  const std::vector<double> errors = HeadingErrors(result);
  // Between two scans the error grows by drift x the path driven, which is at least the
  // chord between the true positions and, turning at most 0.1 rad, under 0.2 % more (the
  // 1e-5 allows for the true arcs' rounding: nearly straight, their radius is huge).
  const double drift = options.heading_drift_rad_per_m;
  for (size_t s = 1; s < errors.size(); ++s) {
    const double chord_m =
        (result.groundtruth[s].pose.translation() - result.groundtruth[s - 1].pose.translation())
            .norm();
    ASSERT_GE(errors[s] - errors[s - 1], drift * chord_m * (1.0 - 1e-5) - 1e-12) << "scan " << s;
    ASSERT_LE(errors[s] - errors[s - 1], drift * chord_m * 1.002 + 1e-12) << "scan " << s;
  }
  // In all drift x distance (~1.27 rad), but for the last steps after the last scan.
  EXPECT_NEAR(errors.back(), drift * result.distance_m, drift * 0.05);
  EXPECT_GT(errors.back(), 1.0);
}

TEST(SimulatorOdometryTest, HeadingWalkHasItsVariancePerMetre) {
  SimulatorOptions options = NoiseFree();
  options.heading_walk_rad_per_sqrt_m = 0.3 * kDegree;
  const SimulationResult result = SimulateBuiltin("office", options);
  ExpectSameTruth(SimulateBuiltin("office", NoiseFree()), result);
  const std::vector<double> errors = HeadingErrors(result);
  // Between scans the error changes by N(0, walk^2 d): normalised by sqrt(d) (d the
  // distance between the two true positions, 5 cm at cruise speed) it is N(0, walk^2).
  double sum = 0.0;
  double sum_squares = 0.0;
  int n = 0;
  for (size_t s = 1; s < errors.size(); ++s) {
    const double d =
        (result.groundtruth[s].pose.translation() - result.groundtruth[s - 1].pose.translation())
            .norm();
    const double change = errors[s] - errors[s - 1];
    if (d < 0.02) continue;
    const double z = change / std::sqrt(d);
    sum += z;
    sum_squares += z * z;
    ++n;
  }
  ASSERT_GT(n, 2000);
  const double sigma = std::sqrt(sum_squares / n - (sum / n) * (sum / n));
  EXPECT_NEAR(sigma, options.heading_walk_rad_per_sqrt_m,
              0.06 * options.heading_walk_rad_per_sqrt_m);  // 1.5 % standard error
  EXPECT_LT(std::abs(sum / n), 4.0 * options.heading_walk_rad_per_sqrt_m / std::sqrt(n));
}

TEST(SimulatorOdometryTest, HeadingBumpsAreSuddenStepsOfTheGivenSizeAtTheirRate) {
  SimulatorOptions options = NoiseFree();
  options.heading_bumps_per_100m = 20.0;
  options.heading_bump_rad = 3.0 * kDegree;
  const SimulationResult result = SimulateBuiltin("office", options);
  ExpectSameTruth(SimulateBuiltin("office", NoiseFree()), result);
  const std::vector<double> errors = HeadingErrors(result);
  int bumps = 0;
  int positive = 0;
  int negative = 0;
  for (size_t s = 1; s < errors.size(); ++s) {
    const double change = errors[s] - errors[s - 1];
    const double steps = change / options.heading_bump_rad;
    ASSERT_NEAR(steps, std::round(steps), 1e-6) << "scan " << s;  // whole bumps, no drift
    bumps += static_cast<int>(std::abs(std::round(steps)));
    positive += steps > 0.5 ? 1 : 0;
    negative += steps < -0.5 ? 1 : 0;
  }
  // Poisson with mean 0.2 / m x 146 m = 29 (sd 5.4).
  const double expected = 0.2 * result.distance_m;
  EXPECT_GT(bumps, expected - 3.5 * std::sqrt(expected));
  EXPECT_LT(bumps, expected + 3.5 * std::sqrt(expected));
  EXPECT_GT(positive, 0);
  EXPECT_GT(negative, 0);
}

TEST(SimulatorOdometryTest, HeadingErrorsAddToTheWheelErrorsAndKeepTheOtherStreams) {
  SimulatorOptions options;  // +10 % left wheel, encoder noise
  options.imu = true;
  const SimulationResult plain = SimulateBuiltin("office", options);
  options.turn_gain_error = -0.05;
  options.heading_drift_rad_per_m = 0.2 * kDegree;
  options.heading_walk_rad_per_sqrt_m = 0.8 * kDegree;
  options.heading_bumps_per_100m = 5.0;
  const SimulationResult harsh = SimulateBuiltin("office", options);
  ExpectSameTruth(plain, harsh);
  ASSERT_EQ(plain.log.scans.size(), harsh.log.scans.size());
  EXPECT_EQ(std::memcmp(plain.log.scans.back().ranges_m.data(),
                        harsh.log.scans.back().ranges_m.data(), 181 * sizeof(float)),
            0);
  EXPECT_EQ(plain.log.imu.back().gyro_z_radps, harsh.log.imu.back().gyro_z_radps);
  // The distance travelled is the wheels' in both; the headings part.
  const Pose2 a = Between(*plain.log.scans[300].odom_pose, *plain.log.scans[301].odom_pose);
  const Pose2 b = Between(*harsh.log.scans[300].odom_pose, *harsh.log.scans[301].odom_pose);
  EXPECT_NEAR(a.Norm(), b.Norm(), 1e-4);
  EXPECT_GT(
      std::abs(WrapAngle(plain.log.odometry.back().pose.yaw - harsh.log.odometry.back().pose.yaw)),
      0.05);
  EXPECT_EQ(harsh.log.params.at("hslam_sim_turn_gain_error"), "-0.05");
  EXPECT_EQ(harsh.log.params.at("hslam_sim_heading_bumps_per_100m"), "5");
  EXPECT_EQ(plain.log.params.count("hslam_sim_turn_gain_error"), 0u);
}

TEST(SimulatorThinningTest, ScansAreRecordedOnceTheRobotMovedOrTurnedEnough) {
  SimulatorOptions options;
  options.scan_spacing_m = 1.0;
  options.scan_angle_rad = 20.0 * kDegree;
  const SimulationResult thinned = SimulateBuiltin("office", options);
  const SimulationResult every = SimulateBuiltin("office", SimulatorOptions());
  const auto& scans = thinned.log.scans;
  ASSERT_GT(scans.size(), 100u);
  ASSERT_EQ(thinned.groundtruth.size(), scans.size());
  // One odometry reading per scan, at its time with its pose.
  ASSERT_EQ(thinned.log.odometry.size(), scans.size());
  int by_distance = 0;
  int by_angle = 0;
  for (size_t s = 0; s < scans.size(); ++s) {
    ASSERT_EQ(thinned.log.odometry[s].time_s, scans[s].time_s);
    ASSERT_EQ(thinned.log.odometry[s].pose.x, scans[s].odom_pose->x);
    // The truth is that of the unthinned run (10 Hz) at the same instant.
    const size_t k = static_cast<size_t>(std::lround(scans[s].time_s * 10.0));
    ASSERT_EQ(every.groundtruth[k].pose.x, thinned.groundtruth[s].pose.x);
    ASSERT_EQ(every.groundtruth[k].pose.yaw, thinned.groundtruth[s].pose.yaw);
    if (s == 0) continue;
    const Pose2& a = thinned.groundtruth[s - 1].pose;
    const Pose2& b = thinned.groundtruth[s].pose;
    const double moved_m = (b.translation() - a.translation()).norm();
    const double turned_rad = std::abs(WrapAngle(b.yaw - a.yaw));
    ASSERT_TRUE(moved_m >= 1.0 || turned_rad >= options.scan_angle_rad) << "scan " << s;
    // The scan before was not yet due: at most one 0.1 s step (0.05 m, 0.1 rad) beyond
    // (1e-6: the rounding of the true arcs).
    ASSERT_LT(moved_m, 1.0 + 0.05 + 1e-6) << "scan " << s;
    ASSERT_LT(turned_rad, options.scan_angle_rad + 0.1 + 1e-9) << "scan " << s;
    by_distance += moved_m >= 1.0 ? 1 : 0;
    by_angle += turned_rad >= options.scan_angle_rad ? 1 : 0;
  }
  EXPECT_GT(by_distance, 80);  // ~146 m of route
  EXPECT_GT(by_angle, 20);     // its turns
  EXPECT_LT(scans.size(), every.log.scans.size() / 10);
}

TEST(SimulatorThinningTest, SlowLaserRatesWorkWithAndWithoutThinning) {
  for (const double rate_hz : {1.0, 2.0}) {
    SimulatorOptions options;
    options.laser = MakeLaserOptions(LaserPreset::kSickLms291);
    options.laser.rate_hz = rate_hz;
    const SimulationResult result = SimulateBuiltin("office", options);
    ASSERT_GT(result.log.scans.size(), 100u);
    for (size_t s = 1; s < result.log.scans.size(); ++s)
      ASSERT_NEAR(result.log.scans[s].time_s - result.log.scans[s - 1].time_s, 1.0 / rate_hz, 1e-9);
    EXPECT_NEAR(result.log.odometry.size(), 20.0 / rate_hz * result.log.scans.size(),
                20.0 / rate_hz);
    options.scan_spacing_m = 1.0;
    const SimulationResult thinned = SimulateBuiltin("office", options);
    for (size_t s = 1; s < thinned.groundtruth.size(); ++s) {
      const double moved_m = (thinned.groundtruth[s].pose.translation() -
                              thinned.groundtruth[s - 1].pose.translation())
                                 .norm();
      ASSERT_GE(moved_m, 1.0);
      ASSERT_LT(moved_m, 1.0 + 0.5 / rate_hz + 1e-6);  // one scan period at 0.5 m/s
    }
  }
}

}  // namespace
}  // namespace hslam
