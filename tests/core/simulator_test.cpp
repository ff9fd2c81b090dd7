#include "core/simulator.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "tests/core/simulation_helpers.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

// The heading change summed over consecutive samples: a yaw that does not wrap.
std::vector<double> Unwrapped(const std::vector<double>& yaws) {
  std::vector<double> out = {yaws.empty() ? 0.0 : yaws[0]};
  for (size_t i = 1; i < yaws.size(); ++i)
    out.push_back(out.back() + WrapAngle(yaws[i] - yaws[i - 1]));
  return out;
}

TEST(SimulatorOptionsTest, DefaultsAreValidAndPresetsMatchTheSpec) {
  std::string why;
  EXPECT_TRUE(SimulatorOptions().IsValid(&why)) << why;
  EXPECT_DOUBLE_EQ(SimulatorOptions().odometry_error, 0.10);
  const struct {
    LaserPreset preset;
    const char* name;
    int beams;
    double fov_deg, range_max_m;
  } presets[] = {{LaserPreset::kSickLms200, "lms200", 181, 180.0, 8.0},
                 {LaserPreset::kHokuyoUrg04lx, "urg04lx", 682, 240.0, 5.6},
                 {LaserPreset::kHokuyoUtm30lx, "utm30lx", 1081, 270.0, 30.0},
                 {LaserPreset::kSickLms291, "lms291", 361, 180.0, 30.0}};
  for (const auto& expected : presets) {
    const LaserOptions laser = MakeLaserOptions(expected.preset);
    EXPECT_EQ(laser.beams, expected.beams);
    EXPECT_NEAR(laser.field_of_view_rad, expected.fov_deg * M_PI / 180.0, 1e-12);
    EXPECT_DOUBLE_EQ(laser.range_max_m, expected.range_max_m);
    EXPECT_EQ(LaserPresetName(expected.preset), expected.name);
    LaserPreset parsed;
    ASSERT_TRUE(ParseLaserPreset(expected.name, &parsed));
    EXPECT_EQ(parsed, expected.preset);
    SimulatorOptions options;
    options.laser = laser;
    EXPECT_TRUE(options.IsValid(&why)) << expected.name << ": " << why;
  }
  LaserPreset parsed;
  EXPECT_FALSE(ParseLaserPreset("lms999", &parsed));
  EXPECT_FALSE(ParseLaserPreset("", &parsed));
}

TEST(SimulatorOptionsTest, RejectsBadValues) {
  const std::vector<std::pair<const char*, std::function<void(SimulatorOptions*)>>> cases = {
      {"laps 0", [](SimulatorOptions* o) { o->laps = 0; }},
      {"laps 101", [](SimulatorOptions* o) { o->laps = 101; }},
      {"1 beam", [](SimulatorOptions* o) { o->laser.beams = 1; }},
      {"fov 0", [](SimulatorOptions* o) { o->laser.field_of_view_rad = 0.0; }},
      {"range max <= min", [](SimulatorOptions* o) { o->laser.range_min_m = 9.0; }},
      {"7 Hz laser", [](SimulatorOptions* o) { o->laser.rate_hz = 7.0; }},
      {"negative noise", [](SimulatorOptions* o) { o->laser.range_noise_m = -0.01; }},
      {"dropout 1.5", [](SimulatorOptions* o) { o->laser.dropout_probability = 1.5; }},
      {"probabilities > 1",
       [](SimulatorOptions* o) {
         o->laser.dropout_probability = 0.6;
         o->laser.spurious_max_range_probability = 0.6;
       }},
      {"odometry error -1", [](SimulatorOptions* o) { o->odometry_error = -1.0; }},
      {"odometry error NaN", [](SimulatorOptions* o) { o->odometry_error = std::nan(""); }},
      {"wheel base 0", [](SimulatorOptions* o) { o->wheel_base_m = 0.0; }},
      {"speed inf", [](SimulatorOptions* o) { o->speed_mps = INFINITY; }},
      {"3 Hz odometry", [](SimulatorOptions* o) { o->odometry_rate_hz = 3.0; }},
      {"negative gyro noise", [](SimulatorOptions* o) { o->gyro_noise_radps = -1.0; }},
      {"step rate 0", [](SimulatorOptions* o) { o->step_rate_hz = 0.0; }},
      {"range step -0.05", [](SimulatorOptions* o) { o->laser.range_step_m = -0.05; }},
      {"range step NaN", [](SimulatorOptions* o) { o->laser.range_step_m = std::nan(""); }},
      {"range step 2", [](SimulatorOptions* o) { o->laser.range_step_m = 2.0; }},
      {"turn gain -1", [](SimulatorOptions* o) { o->turn_gain_error = -1.0; }},
      {"turn gain 1.5", [](SimulatorOptions* o) { o->turn_gain_error = 1.5; }},
      {"drift NaN", [](SimulatorOptions* o) { o->heading_drift_rad_per_m = std::nan(""); }},
      {"drift 2 rad/m", [](SimulatorOptions* o) { o->heading_drift_rad_per_m = -2.0; }},
      {"negative walk", [](SimulatorOptions* o) { o->heading_walk_rad_per_sqrt_m = -0.01; }},
      {"negative bump rate", [](SimulatorOptions* o) { o->heading_bumps_per_100m = -1.0; }},
      {"bump rate inf", [](SimulatorOptions* o) { o->heading_bumps_per_100m = INFINITY; }},
      {"negative bump", [](SimulatorOptions* o) { o->heading_bump_rad = -0.1; }},
      {"bump 4 rad", [](SimulatorOptions* o) { o->heading_bump_rad = 4.0; }},
      {"negative spacing", [](SimulatorOptions* o) { o->scan_spacing_m = -1.0; }},
      {"spacing NaN", [](SimulatorOptions* o) { o->scan_spacing_m = std::nan(""); }},
      {"negative scan angle", [](SimulatorOptions* o) { o->scan_angle_rad = -0.1; }},
      {"scan angle 7 rad", [](SimulatorOptions* o) { o->scan_angle_rad = 7.0; }},
      {"3 Hz laser", [](SimulatorOptions* o) { o->laser.rate_hz = 3.0; }},
  };
  for (const auto& [label, mutate] : cases) {
    SimulatorOptions options;
    mutate(&options);
    std::string why;
    EXPECT_FALSE(options.IsValid(&why)) << label;
    EXPECT_FALSE(why.empty()) << label;
    BuiltinWorld world;
    ASSERT_TRUE(MakeBuiltinWorld("office", &world).ok());
    SimulationResult result;
    EXPECT_EQ(Simulate(world, options, &result).code(), Status::Code::kInvalidInput) << label;
  }
}

TEST(SimulatorTest, RejectsRoutesThroughWallsOrOutsideTheWorld) {
  BuiltinWorld office;
  ASSERT_TRUE(MakeBuiltinWorld("office", &office).ok());
  SimulationResult result;
  Route route = office.route;
  route.waypoints_m = {{3.0, 3.0}};  // inside the B1 table
  EXPECT_EQ(Simulate(office.world, route, SimulatorOptions(), &result).code(),
            Status::Code::kInvalidInput);
  route.waypoints_m = {{40.0, 3.0}};
  EXPECT_EQ(Simulate(office.world, route, SimulatorOptions(), &result).code(),
            Status::Code::kInvalidInput);
  route.waypoints_m.clear();
  EXPECT_EQ(Simulate(office.world, route, SimulatorOptions(), &result).code(),
            Status::Code::kInvalidInput);
}

TEST(SimulatorTest, MessagesComeAtTheirRatesWithTheLaserGeometry) {
  SimulatorOptions options;
  options.imu = true;
  const SimulationResult result = SimulateBuiltin("office", options);
  const SensorLog& log = result.log;
  ASSERT_GT(log.scans.size(), 1000u);
  ASSERT_EQ(result.groundtruth.size(), log.scans.size());
  EXPECT_NEAR(log.odometry.size(), 2.0 * log.scans.size(), 2.0);
  EXPECT_NEAR(log.imu.size(), 10.0 * log.scans.size(), 10.0);
  EXPECT_EQ(log.events.size(), log.scans.size() + log.odometry.size() + log.imu.size());
  EXPECT_NEAR(log.Duration(), result.duration_s, 0.1);
  for (size_t i = 0; i < log.scans.size(); ++i) {
    const LaserScan& scan = log.scans[i];
    ASSERT_NEAR(scan.time_s, 0.1 * i, 1e-9);
    ASSERT_EQ(result.groundtruth[i].time_s, scan.time_s);
    ASSERT_EQ(scan.size(), 181);
    ASSERT_TRUE(scan.odom_pose.has_value());
    // Odometry runs at twice the laser rate: reading 2i shares the scan's instant.
    ASSERT_EQ(log.odometry[2 * i].time_s, scan.time_s);
    ASSERT_EQ(log.odometry[2 * i].pose.x, scan.odom_pose->x);
  }
  EXPECT_NEAR(log.scans[0].angle_min_rad, -M_PI / 2, 1e-12);
  EXPECT_NEAR(log.scans[0].angle_increment_rad, M_PI / 180, 1e-12);
  EXPECT_DOUBLE_EQ(log.scans[0].range_max_m, 8.0);
  EXPECT_NEAR(result.distance_m, 145.0, 5.0);  // the office route, corners cut slightly
}

// Noise-free ranges are exactly the world's ray casts from the true laser pose.
void ExpectRangesMatchWorld(const SimulationResult& result, const LaserOptions& laser) {
  int hits = 0;
  int misses = 0;
  for (size_t s = 0; s < result.log.scans.size(); s += 7) {
    const LaserScan& scan = result.log.scans[s];
    const Pose2 T_world_laser = result.groundtruth[s].pose * laser.T_robot_laser;
    for (int i = 0; i < scan.size(); ++i) {
      const double expected = result.world.CastRay(
          T_world_laser.translation(), T_world_laser.yaw + scan.Bearing(i), laser.range_max_m);
      if (std::isinf(expected)) {
        ASSERT_EQ(scan.ranges_m[i], static_cast<float>(laser.range_max_m));
        ++misses;
      } else {
        ASSERT_FLOAT_EQ(scan.ranges_m[i], static_cast<float>(expected)) << "scan " << s;
        ++hits;
      }
    }
  }
  EXPECT_GT(hits, misses);  // indoors, most beams hit
}

TEST(SimulatorTest, NoiseFreeRangesMatchCastRayExactly) {
  const SimulationResult result = SimulateBuiltin("office", NoiseFree());
  ExpectRangesMatchWorld(result, NoiseFree().laser);
}

TEST(SimulatorTest, LaserMountingIsApplied) {
  SimulatorOptions options = NoiseFree();
  options.laser = MakeLaserOptions(LaserPreset::kHokuyoUrg04lx);
  options.laser.range_noise_m = 0.0;
  options.laser.dropout_probability = 0.0;
  options.laser.spurious_max_range_probability = 0.0;
  options.laser.T_robot_laser = Pose2(0.2, 0.05, 0.1);
  const SimulationResult result = SimulateBuiltin("office", options);
  EXPECT_EQ(result.log.scans[0].T_robot_laser.x, 0.2);
  EXPECT_EQ(result.log.scans[0].size(), 682);
  ExpectRangesMatchWorld(result, options.laser);
}

TEST(SimulatorTest, RangeNoiseDropoutsAndSpuriousReturnsHaveTheirRates) {
  SimulatorOptions options;
  options.laser.range_noise_m = 0.03;
  options.laser.dropout_probability = 0.05;
  options.laser.spurious_max_range_probability = 0.02;
  const SimulationResult result = SimulateBuiltin("office", options);
  double sum = 0.0;
  double sum_squares = 0.0;
  int residuals = 0;
  int dropouts = 0;
  int spurious = 0;
  int beams_with_hits = 0;
  int beams = 0;
  for (size_t s = 0; s < result.log.scans.size(); ++s) {
    const LaserScan& scan = result.log.scans[s];
    const Pose2& pose = result.groundtruth[s].pose;
    for (int i = 0; i < scan.size(); ++i, ++beams) {
      const double expected =
          result.world.CastRay(pose.translation(), pose.yaw + scan.Bearing(i), 8.0);
      const float r = scan.ranges_m[i];
      if (std::isnan(r)) {
        ++dropouts;
        continue;
      }
      if (std::isinf(expected) || expected > 7.8) continue;  // no hit, or near max range
      ++beams_with_hits;
      if (r >= 8.0f) {
        ++spurious;
        continue;
      }
      sum += r - expected;
      sum_squares += (r - expected) * (r - expected);
      ++residuals;
    }
  }
  const double mean = sum / residuals;
  const double sigma = std::sqrt(sum_squares / residuals - mean * mean);
  EXPECT_NEAR(sigma, 0.03, 0.05 * 0.03);  // well inside the 20 % a regression would break
  EXPECT_NEAR(mean, 0.0, 0.001);
  EXPECT_NEAR(static_cast<double>(dropouts) / beams, 0.05, 0.003);
  EXPECT_NEAR(static_cast<double>(spurious) / beams_with_hits, 0.02 / 0.95, 0.002);
}

TEST(SimulatorTest, ZeroErrorOdometryMatchesGroundTruth) {
  const SimulationResult result = SimulateBuiltin("office", NoiseFree());
  for (size_t s = 0; s < result.log.scans.size(); ++s) {
    ASSERT_TRUE(
        testing::PoseNear(*result.log.scans[s].odom_pose, result.groundtruth[s].pose, 0.01, 0.001))
        << "scan " << s;
  }
}

TEST(SimulatorTest, LeftWheelErrorDriftsAsTheDriveEquationsPredict) {
  SimulatorOptions options;  // +10 % on the left wheel, default encoder noise
  const SimulationResult result = SimulateBuiltin("office", options);
  std::vector<double> odom_yaw;
  std::vector<double> true_yaw;
  double max_error_m = 0.0;
  double sum_error_m = 0.0;
  for (size_t s = 0; s < result.log.scans.size(); ++s) {
    const Pose2& odom = *result.log.scans[s].odom_pose;
    const Pose2& truth = result.groundtruth[s].pose;
    odom_yaw.push_back(odom.yaw);
    true_yaw.push_back(truth.yaw);
    const double error_m = (odom.translation() - truth.translation()).norm();
    max_error_m = std::max(max_error_m, error_m);
    sum_error_m += error_m;
  }
  // Differential drive: yaw = (right - left) / b, so measuring the left wheel as
  // (1 + e) x its distance L adds a heading error of -e * L / b (~ -37 rad here).
  const double predicted_rad =
      -options.odometry_error * result.left_wheel_distance_m / options.wheel_base_m;
  const double heading_error_rad = Unwrapped(odom_yaw).back() - Unwrapped(true_yaw).back();
  EXPECT_LT(predicted_rad, -30.0);
  EXPECT_NEAR(heading_error_rad, predicted_rad, 0.15);  // encoder noise: ~0.03 rad (1 sigma)
  EXPECT_GT(max_error_m, 3.0);                          // odometry alone drifts metres
  EXPECT_GT(sum_error_m / result.log.scans.size(), 5.0);
}

TEST(SimulatorTest, SameSeedSameRunDifferentSeedDifferentRun) {
  SimulatorOptions options;
  options.imu = true;
  options.seed = 7;
  const SimulationResult a = SimulateBuiltin("office", options);
  const SimulationResult b = SimulateBuiltin("office", options);
  ASSERT_EQ(a.log.scans.size(), b.log.scans.size());
  for (size_t s = 0; s < a.log.scans.size(); ++s) {
    const std::vector<float>& ra = a.log.scans[s].ranges_m;
    const std::vector<float>& rb = b.log.scans[s].ranges_m;
    // Bytewise, so that NaN dropouts compare equal too.
    ASSERT_EQ(std::memcmp(ra.data(), rb.data(), ra.size() * sizeof(float)), 0) << "scan " << s;
    ASSERT_EQ(a.groundtruth[s].pose.yaw, b.groundtruth[s].pose.yaw);
  }
  ASSERT_EQ(a.log.odometry.size(), b.log.odometry.size());
  for (size_t i = 0; i < a.log.odometry.size(); ++i)
    ASSERT_EQ(a.log.odometry[i].pose.x, b.log.odometry[i].pose.x);
  ASSERT_EQ(a.log.imu.size(), b.log.imu.size());
  for (size_t i = 0; i < a.log.imu.size(); ++i)
    ASSERT_EQ(a.log.imu[i].accel_y_mps2, b.log.imu[i].accel_y_mps2);

  options.seed = 8;
  const SimulationResult c = SimulateBuiltin("office", options);
  EXPECT_NE(c.log.scans[10].ranges_m, a.log.scans[10].ranges_m);
  EXPECT_NE(c.log.odometry.back().pose.x, a.log.odometry.back().pose.x);
  EXPECT_NE(c.log.imu[10].gyro_z_radps, a.log.imu[10].gyro_z_radps);
  // The IMU has its own random stream: recording it leaves the other sensors unchanged.
  options.seed = 7;
  options.imu = false;
  const SimulationResult d = SimulateBuiltin("office", options);
  EXPECT_TRUE(d.log.imu.empty());
  ASSERT_EQ(d.log.scans.size(), a.log.scans.size());
  EXPECT_EQ(std::memcmp(d.log.scans.back().ranges_m.data(), a.log.scans.back().ranges_m.data(),
                        a.log.scans.back().ranges_m.size() * sizeof(float)),
            0);
  EXPECT_EQ(d.log.odometry.back().pose.x, a.log.odometry.back().pose.x);
}

TEST(SimulatorTest, ImuIntegratesBackToTheTrueMotion) {
  SimulatorOptions options;
  options.imu = true;
  options.gyro_bias_radps = 0.0;
  options.accel_bias_x_mps2 = 0.0;
  options.accel_bias_y_mps2 = 0.0;
  options.accel_noise_mps2 = 0.0;
  const SimulationResult result = SimulateBuiltin("office", options);
  const double dt = 0.01;
  double yaw = result.groundtruth[0].pose.yaw;
  double speed = 0.0;
  size_t scan = 0;
  double max_yaw_error = 0.0;
  for (size_t i = 0; i < result.log.imu.size(); ++i) {
    const ImuReading& imu = result.log.imu[i];
    while (scan < result.groundtruth.size() && result.groundtruth[scan].time_s <= imu.time_s) {
      max_yaw_error =
          std::max(max_yaw_error, std::abs(WrapAngle(yaw - result.groundtruth[scan].pose.yaw)));
      ++scan;
    }
    speed += imu.accel_x_mps2 * dt;  // the sample's dv/dt reaches this step's speed
    // Centripetal acceleration v * w, with the noisy gyro's w.
    ASSERT_NEAR(imu.accel_y_mps2, speed * imu.gyro_z_radps, 0.5 * 0.05);
    ASSERT_GE(speed, -1e-9);
    ASSERT_LE(speed, options.speed_mps + 1e-9);
    yaw += imu.gyro_z_radps * dt;
  }
  EXPECT_LT(max_yaw_error, 0.05);  // white gyro noise only: ~0.01 rad random walk
  EXPECT_GT(max_yaw_error, 0.0);
}

TEST(SimulatorTest, GyroBiasDriftsTheIntegratedHeading) {
  SimulatorOptions options;
  options.imu = true;
  options.gyro_noise_radps = 0.0;
  const SimulationResult result = SimulateBuiltin("office", options);
  double yaw_change = 0.0;
  for (const ImuReading& imu : result.log.imu) yaw_change += imu.gyro_z_radps * 0.01;
  std::vector<double> true_yaw;
  for (const StampedPose& stamped : result.groundtruth) true_yaw.push_back(stamped.pose.yaw);
  const std::vector<double> unwrapped = Unwrapped(true_yaw);
  EXPECT_NEAR(yaw_change - (unwrapped.back() - unwrapped.front()),
              options.gyro_bias_radps * result.duration_s, 0.01);
}

TEST(SimulatorTest, LapsRepeatTheClosedRoute) {
  const SimulationResult one = SimulateBuiltin("corridor-loop", SimulatorOptions());
  SimulatorOptions options;
  options.laps = 2;
  const SimulationResult two = SimulateBuiltin("corridor-loop", options);
  EXPECT_GE(one.distance_m, 150.0);
  EXPECT_NEAR(two.distance_m, 2.0 * one.distance_m, 1.0);
  EXPECT_NEAR(static_cast<double>(two.log.scans.size()), 2.0 * one.log.scans.size(), 20.0);
  EXPECT_TRUE(
      testing::PoseNear(two.groundtruth.back().pose, two.groundtruth.front().pose, 0.2, M_PI));
}

TEST(SimulatorTest, RobotKeepsClearOfWalls) {
  for (const std::string& name : BuiltinWorldNames()) {
    const SimulationResult result = SimulateBuiltin(name, SimulatorOptions());
    for (const StampedPose& stamped : result.groundtruth) {
      ASSERT_GE(result.world.ClearanceM(stamped.pose.x, stamped.pose.y, 1.0), 0.35)
          << name << " at t = " << stamped.time_s;
    }
  }
}

}  // namespace
}  // namespace hslam
