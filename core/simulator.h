#ifndef HSLAM_CORE_SIMULATOR_H_
#define HSLAM_CORE_SIMULATOR_H_

#include <cstdint>
#include <random>
#include <string>

#include "core/builtin_worlds.h"
#include "core/pose2.h"
#include "core/sensor_data.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "core/world.h"

namespace hslam {

// The laser range finders of design §3, and the SICK LMS291 of the building suite's
// 361-beam logs.
enum class LaserPreset { kSickLms200, kHokuyoUrg04lx, kHokuyoUtm30lx, kSickLms291 };

// "lms200", "urg04lx", "utm30lx", "lms291".
std::string LaserPresetName(LaserPreset preset);
// Parses a preset name (as LaserPresetName writes it); false on an unknown name.
bool ParseLaserPreset(const std::string& name, LaserPreset* preset);

// A simulated laser. The defaults are the SICK LMS200 preset.
struct LaserOptions {
  // Number of beams, spread evenly over the field of view (first and last on its edges).
  int beams = 181;
  // Angle between the first and last beam, centred on the laser's x axis.
  double field_of_view_rad = M_PI;
  // Readings below this are invalid (NaN).
  double range_min_m = 0.0;
  // Beams hitting nothing within this range return exactly range_max_m.
  double range_max_m = 8.0;
  // Scans per second; must divide SimulatorOptions::step_rate_hz.
  double rate_hz = 10.0;
  // Standard deviation of the Gaussian noise added to each hit's range.
  double range_noise_m = 0.01;
  // Probability that a beam returns nothing usable (written as NaN).
  double dropout_probability = 0.002;
  // Probability that a beam reports a spurious max-range reading despite a hit.
  double spurious_max_range_probability = 0.001;
  // Hit ranges are rounded to the nearest multiple of this (after the noise; 0: off), as
  // a laser that reports whole centimetres or, like the ACES log's, 5 cm steps. A rounded
  // range above range_max_m is rounded down instead; max-range returns stay range_max_m.
  double range_step_m = 0.0;
  // Mounting of the laser on the robot.
  Pose2 T_robot_laser;
};

// The documented parameters of a preset: LMS200 181 beams / 180 deg / 8 m / 10 Hz /
// 0.01 m; URG-04LX 682 / 240 deg / 0.02-5.6 m / 10 Hz / 0.02 m; UTM-30LX 1081 / 270 deg /
// 0.1-30 m / 20 Hz / 0.01 m (the real 40 Hz doubles the log size for little gain);
// LMS291 361 / 180 deg (0.5 deg steps) / 30 m / 5 Hz / 0.01 m (the LMS291 reaches 80 m on
// bright targets, ~30 m on dark walls, and the building suite's 361-beam logs rarely
// exceed 30 m; with 0.5 deg steps it interlaces scans, so a full scan comes at ~5 Hz).
LaserOptions MakeLaserOptions(LaserPreset preset);

// How the simulated robot drives and what its sensors report. Every field has a default.
struct SimulatorOptions {
  // Seeds the random streams (laser, encoders, IMU); the same seed gives the same run
  // with the same standard library (its normal distribution is implementation-defined).
  std::uint64_t seed = 1;
  // Times the route is driven.
  int laps = 1;
  // Time stamp of the first message.
  double start_time_s = 0.0;
  // Controller, motion and IMU sample rate: the robot is integrated at this rate.
  double step_rate_hz = 100.0;

  // The laser (preset LMS200 unless changed with MakeLaserOptions).
  LaserOptions laser;

  // Cruise speed along the route.
  double speed_mps = 0.5;
  // Largest yaw rate the controller commands.
  double max_yaw_rate_radps = 1.0;
  // Largest linear acceleration (and braking) the controller commands.
  double max_accel_mps2 = 0.5;
  // Largest yaw acceleration the controller commands.
  double max_yaw_accel_radps2 = 3.0;
  // A waypoint counts as reached within this distance.
  double waypoint_tolerance_m = 0.15;
  // Distance between the two drive wheels.
  double wheel_base_m = 0.4;

  // Systematic left-wheel encoder error: +0.10 reports 1.10 x the true distance (the
  // +10 % of the PSM-FastSLAM paper, §3.1).
  double odometry_error = 0.10;
  // Standard deviation of each step's encoder reading, as a fraction of the step's
  // wheel distance (independent per wheel and step).
  double encoder_noise_fraction = 0.01;
  // Odometry messages per second; must divide step_rate_hz.
  double odometry_rate_hz = 20.0;

  // Heading errors of the odometry on top of the wheel errors above, modelled like the
  // building suite's synthesized odometry (data/buildings/README.md). Each step of true
  // turn dtheta and true travel d (metres, |v| dt) adds to the reported turn
  //   turn_gain_error * dtheta + heading_drift_rad_per_m * d + N(0, walk^2 * d) + bumps,
  // so with exact wheels the reported turn is (1 + turn_gain_error) x the true one and
  // the heading error grows by the drift per metre and a random walk of
  // heading_walk_rad_per_sqrt_m per square-root metre. Bumps (a caster hitting a sill)
  // come as a Poisson process in distance, heading_bumps_per_100m per 100 m, each a sudden
  // heading error of +-heading_bump_rad (either sign, equally likely). The walk and the
  // bumps draw from their own random streams: the other sensors do not change.
  double turn_gain_error = 0.0;
  double heading_drift_rad_per_m = 0.0;
  double heading_walk_rad_per_sqrt_m = 0.0;
  double heading_bumps_per_100m = 0.0;
  double heading_bump_rad = 2.0 * M_PI / 180.0;

  // Thinning, like the building suite's one scan about every metre or 10-20 degrees: a
  // scan (due at the laser rate) is recorded only once the true pose has moved at least
  // scan_spacing_m (straight-line distance) or turned at least scan_angle_rad since the
  // last recorded scan; the first scan always is. 0 turns a criterion off; both 0 (the
  // default) records every scan. While thinning, odometry is recorded only with the
  // scans, one reading at each scan's time (its pose the scan's odometry pose, its
  // velocities those of the last odometry period).
  double scan_spacing_m = 0.0;
  double scan_angle_rad = 0.0;

  // Whether to record IMU messages, one per step. The sample at step k holds the yaw rate
  // w_k commanded over [t_k, t_k + dt), accel_x = (v_k - v_{k-1}) / dt and the
  // centripetal accel_y = v_k * w_k, plus bias and noise: integrating the samples
  // forward (x += sample * dt) recovers the true motion when both are zero.
  bool imu = false;
  // Constant gyro bias (a MEMS gyro after start-up calibration, ~0.1 deg/s).
  double gyro_bias_radps = 0.002;
  // Standard deviation of the white noise on each gyro sample.
  double gyro_noise_radps = 0.005;
  // Constant accelerometer bias along the robot's x axis (forward).
  double accel_bias_x_mps2 = 0.02;
  // Constant accelerometer bias along the robot's y axis (left).
  double accel_bias_y_mps2 = -0.01;
  // Standard deviation of the white noise on each accelerometer sample (per axis).
  double accel_noise_mps2 = 0.02;

  // False, with the reason in `why` (if not null), when a field is out of range.
  bool IsValid(std::string* why) const;
};

// What a run produced.
struct SimulationResult {
  // Laser (with the odometry pose), odometry and IMU messages; the event stream is built.
  // Log parameters (PARAM hslam_sim_*) record the seed, the error model and, when set,
  // the range step, heading errors and thinning.
  SensorLog log;
  // The true robot pose at each laser scan's time stamp, one per scan.
  Trajectory groundtruth;
  // The world driven through.
  World world;
  // Length of the true path.
  double distance_m = 0.0;
  // Time from the first to the last step.
  double duration_s = 0.0;
  // True distances rolled by each wheel (signed sums), for drift predictions.
  double left_wheel_distance_m = 0.0;
  double right_wheel_distance_m = 0.0;
};

// Drives a differential-drive robot along `route` (repeated options.laps times) through
// `world` and records what its sensors report. The robot starts at rest at the route's
// start pose, and so does its odometry; scans are instantaneous (no motion distortion).
// Deterministic: the same inputs and seed give identical results. Fails (InvalidInput)
// on invalid options, an empty route or a waypoint outside the world or inside a wall, and
// (Internal) if the controller cannot reach a waypoint in reasonable time.
// A scan of `laser` with its geometry set and no readings yet.
LaserScan EmptyLaserScan(const LaserOptions& laser);
// One scan of `world` seen from `robot_pose` (noise, dropouts and max-range returns as
// configured), e.g. for scan-matching tests; keeps scan->time_s, sets odom_pose to the
// true pose.
void SimulateLaserScan(const World& world, const LaserOptions& laser, const Pose2& robot_pose,
                       std::mt19937_64& rng, LaserScan* scan);

Status Simulate(const World& world, const Route& route, const SimulatorOptions& options,
                SimulationResult* result);
Status Simulate(const BuiltinWorld& world, const SimulatorOptions& options,
                SimulationResult* result);

}  // namespace hslam

#endif  // HSLAM_CORE_SIMULATOR_H_
