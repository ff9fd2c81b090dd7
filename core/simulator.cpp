// Simulated runs for the experiments of design §3: a differential-drive robot with
// erroneous wheel encoders (the +10 % left-wheel error of the PSM-FastSLAM paper, §3.1),
// a laser range finder and an optional IMU (the sensors of the IMU/laser paper).
#include "core/simulator.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

namespace hslam {
namespace {

constexpr double kDegree = M_PI / 180.0;
constexpr int kMaxLaps = 100;

// The presets of design §3, in LaserPreset order. Range noise and minimum range from the
// data sheets (LMS200: 10 mm; URG-04LX: 20 mm class, 20 mm minimum; UTM-30LX: 10 mm,
// 0.1 m minimum).
struct LaserPresetRow {
  const char* name;
  int beams;
  double field_of_view_deg, range_min_m, range_max_m, rate_hz, range_noise_m;
};
constexpr LaserPresetRow kPresets[] = {{"lms200", 181, 180.0, 0.0, 8.0, 10.0, 0.01},
                                       {"urg04lx", 682, 240.0, 0.02, 5.6, 10.0, 0.02},
                                       {"utm30lx", 1081, 270.0, 0.1, 30.0, 20.0, 0.01},
                                       {"lms291", 361, 180.0, 0.0, 30.0, 5.0, 0.01}};
constexpr int kPresetCount = static_cast<int>(sizeof(kPresets) / sizeof(kPresets[0]));

// A SplitMix64 step (Steele et al., "Fast splittable pseudorandom number generators",
// OOPSLA 2014): turns one user seed into well-separated seeds for independent streams,
// so that enabling the IMU, say, leaves the laser and encoder noise unchanged.
std::uint64_t StreamSeed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t z = seed + (stream + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

// Steps of the integration per message when `rate_hz` divides `step_rate_hz`, else 0.
int StepsPerMessage(double rate_hz, double step_rate_hz) {
  if (!(rate_hz > 0.0) || !(step_rate_hz > 0.0)) return 0;
  const double ratio = step_rate_hz / rate_hz;
  const double steps = std::round(ratio);
  return steps >= 1.0 && std::abs(ratio - steps) < 1e-9 * ratio ? static_cast<int>(steps) : 0;
}

std::string Format(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6g", value);
  return text;
}

// Follows the waypoints of `route` lap after lap: heads for the current waypoint, slows
// down before a turn so that it reaches the waypoint at the speed the next leg's bend
// allows, and turns on the spot when far off course. Speeds and yaw rates are
// acceleration-limited, so the IMU sees smooth signals.
class PursuitController {
 public:
  PursuitController(const Route& route, const SimulatorOptions& options)
      : route_(route), options_(options), targets_(route.waypoints_m.size() * options.laps) {}

  bool done() const { return next_ >= targets_; }
  int target_index() const { return static_cast<int>(next_); }

  // Commands (v, w) for the step that starts at `pose`; done() once the last waypoint
  // has been reached.
  void Step(const Pose2& pose, double dt_s, double* v_mps, double* w_radps) {
    double distance_m = (Target(next_) - pose.translation()).norm();
    while (distance_m < options_.waypoint_tolerance_m && !done()) {
      ++next_;
      if (!done()) distance_m = (Target(next_) - pose.translation()).norm();
    }
    double v_target = 0.0;
    double w_target = 0.0;
    if (!done()) {
      const Eigen::Vector2d to_target = Target(next_) - pose.translation();
      const double error_rad = WrapAngle(std::atan2(to_target.y(), to_target.x()) - pose.yaw);
      // Brake (at 80 % of the limit, so the rate limiter can follow) to reach the
      // waypoint's corner speed when it comes within the tolerance.
      const double brake = 0.8 * options_.max_accel_mps2;
      const double corner = CornerSpeed(next_);
      const double v_brake =
          std::sqrt(corner * corner +
                    2.0 * brake * std::max(0.0, distance_m - options_.waypoint_tolerance_m));
      const double align = std::max(0.0, std::cos(error_rad));
      v_target = std::min({options_.speed_mps * align * align, v_brake});
      // Proportional heading control, capped so the yaw rate can stop without overshoot.
      const double magnitude =
          std::min({options_.max_yaw_rate_radps, 2.0 * std::abs(error_rad),
                    std::sqrt(1.6 * options_.max_yaw_accel_radps2 * std::abs(error_rad))});
      w_target = std::copysign(magnitude, error_rad);
    }
    const double dv = options_.max_accel_mps2 * dt_s;
    const double dw = options_.max_yaw_accel_radps2 * dt_s;
    v_ = std::clamp(v_target, v_ - dv, v_ + dv);
    w_ = std::clamp(w_target, w_ - dw, w_ + dw);
    *v_mps = v_;
    *w_radps = w_;
  }

 private:
  static constexpr double kMinCornerSpeedMps = 0.05;

  Eigen::Vector2d Target(size_t k) const {
    return route_.waypoints_m[k % route_.waypoints_m.size()];
  }
  // The speed to pass waypoint k at: full speed straight on, down to a crawl for a turn
  // of 90 degrees or more, and a crawl at the last waypoint.
  double CornerSpeed(size_t k) const {
    if (k + 1 >= targets_) return kMinCornerSpeedMps;
    const Eigen::Vector2d in =
        Target(k) - (k == 0 ? route_.start_pose.translation() : Target(k - 1));
    const Eigen::Vector2d out = Target(k + 1) - Target(k);
    const double norms = in.norm() * out.norm();
    if (norms < 1e-9) return kMinCornerSpeedMps;
    const double cos_turn = std::max(0.0, in.dot(out) / norms);
    return std::max(kMinCornerSpeedMps, options_.speed_mps * cos_turn * cos_turn * cos_turn);
  }

  const Route& route_;
  const SimulatorOptions& options_;
  const size_t targets_;
  size_t next_ = 0;
  double v_ = 0.0;
  double w_ = 0.0;
};

// Moves `pose` along the circular arc of constant (v, w) for dt: exact for the commands
// the controller holds over one step.
void IntegrateArc(double v_mps, double w_radps, double dt_s, Pose2* pose) {
  const double yaw0 = pose->yaw;
  const double yaw1 = yaw0 + w_radps * dt_s;
  if (std::abs(w_radps) < 1e-9) {
    *pose = Pose2(pose->x + v_mps * dt_s * std::cos(yaw0), pose->y + v_mps * dt_s * std::sin(yaw0),
                  yaw1);
  } else {
    const double radius_m = v_mps / w_radps;
    *pose = Pose2(pose->x + radius_m * (std::sin(yaw1) - std::sin(yaw0)),
                  pose->y - radius_m * (std::cos(yaw1) - std::cos(yaw0)), yaw1);
  }
}

// Dead reckoning from the distance and turn measured over a step, as robot firmware does
// it: the chord of the step's arc taken at the mid-step heading.
void IntegrateOdometry(double ds_m, double dyaw_rad, Pose2* pose) {
  const double mid_yaw = pose->yaw + 0.5 * dyaw_rad;
  *pose = Pose2(pose->x + ds_m * std::cos(mid_yaw), pose->y + ds_m * std::sin(mid_yaw),
                pose->yaw + dyaw_rad);
}

// Uniform in [0, 1) from the engine's top 53 bits.
double UnitDraw(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

// The odometry's heading errors beyond the wheels' (SimulatorOptions::turn_gain_error
// and the heading_* fields): gain, drift, random walk and bumps, per step.
class HeadingErrors {
 public:
  HeadingErrors(const SimulatorOptions& options, std::uint64_t walk_seed, std::uint64_t bump_seed)
      : options_(options), walk_rng_(walk_seed), bump_rng_(bump_seed) {
    if (options.heading_bumps_per_100m > 0.0) next_bump_m_ = BumpGap();
  }

  bool enabled() const {
    return options_.turn_gain_error != 0.0 || options_.heading_drift_rad_per_m != 0.0 ||
           options_.heading_walk_rad_per_sqrt_m > 0.0 ||
           (options_.heading_bumps_per_100m > 0.0 && options_.heading_bump_rad > 0.0);
  }

  // The error added to the reported turn of a step of true turn `dyaw_rad` over `d_m`.
  double Step(double dyaw_rad, double d_m) {
    double error_rad = options_.turn_gain_error * dyaw_rad + options_.heading_drift_rad_per_m * d_m;
    // The walk's variance grows with distance: walk^2 * d per step sums to walk^2 * D.
    if (options_.heading_walk_rad_per_sqrt_m > 0.0)
      error_rad +=
          options_.heading_walk_rad_per_sqrt_m * std::sqrt(d_m) * walk_gaussian_(walk_rng_);
    if (options_.heading_bumps_per_100m > 0.0) {
      travelled_m_ += d_m;
      while (travelled_m_ >= next_bump_m_) {
        error_rad +=
            (bump_rng_() >> 63) != 0 ? options_.heading_bump_rad : -options_.heading_bump_rad;
        next_bump_m_ += BumpGap();
      }
    }
    return error_rad;
  }

 private:
  // Distance to the next bump: exponential with mean 100 m / rate (inverse transform).
  double BumpGap() {
    return -std::log(1.0 - UnitDraw(bump_rng_)) * 100.0 / options_.heading_bumps_per_100m;
  }

  const SimulatorOptions& options_;
  std::mt19937_64 walk_rng_;
  std::mt19937_64 bump_rng_;
  std::normal_distribution<double> walk_gaussian_{0.0, 1.0};
  double travelled_m_ = 0.0;
  double next_bump_m_ = 0.0;
};

// The range reported for a hit at `range_m`: rounded to the laser's range step, if any.
double QuantizedRange(const LaserOptions& laser, double range_m) {
  if (!(laser.range_step_m > 0.0)) return range_m;
  const double step = laser.range_step_m;
  const double rounded = std::round(range_m / step) * step;
  return rounded > laser.range_max_m ? std::floor(laser.range_max_m / step) * step : rounded;
}

// One scan from the true robot pose. Random draws happen in beam order, so a seed fixes
// the scan.
void SimulateScan(const World& world, const LaserOptions& laser, const Pose2& robot_pose,
                  std::mt19937_64& rng, LaserScan* scan) {
  const Pose2 T_world_laser = robot_pose * laser.T_robot_laser;
  const Eigen::Vector2d origin = T_world_laser.translation();
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double dropout = laser.dropout_probability;
  const double spurious = dropout + laser.spurious_max_range_probability;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < scan->size(); ++i) {
    const double range_m =
        world.CastRay(origin, T_world_laser.yaw + scan->Bearing(i), laser.range_max_m);
    const double u = uniform(rng);
    float reading;
    if (u < dropout) {
      reading = nan;
    } else if (u < spurious || !std::isfinite(range_m)) {
      reading = static_cast<float>(laser.range_max_m);
    } else {
      const double noisy_m = QuantizedRange(
          laser, laser.range_noise_m > 0.0 ? range_m + laser.range_noise_m * noise(rng) : range_m);
      reading = noisy_m > laser.range_min_m ? static_cast<float>(noisy_m) : nan;
    }
    scan->ranges_m[i] = reading;
  }
}

Status CheckRoute(const World& world, const Route& route) {
  if (route.waypoints_m.empty())
    return Status::InvalidInput("simulator: the route has no waypoints");
  const auto check = [&](const Eigen::Vector2d& p, const std::string& what) {
    const std::string where = what + " (" + Format(p.x()) + ", " + Format(p.y()) + ")";
    if (!world.Contains(p.x(), p.y()))  // false for NaN too
      return Status::InvalidInput("simulator: " + where + " lies outside the world");
    if (world.IsOccupied(p.x(), p.y()))
      return Status::InvalidInput("simulator: " + where + " lies inside a wall");
    return Status::Ok();
  };
  Status status = check(route.start_pose.translation(), "the start");
  for (size_t i = 0; i < route.waypoints_m.size() && status.ok(); ++i)
    status = check(route.waypoints_m[i], "waypoint " + std::to_string(i + 1));
  return status;
}

}  // namespace

LaserScan EmptyLaserScan(const LaserOptions& laser) {
  LaserScan scan;
  scan.angle_min_rad = -0.5 * laser.field_of_view_rad;
  scan.angle_increment_rad = laser.field_of_view_rad / (laser.beams - 1);
  scan.range_min_m = laser.range_min_m;
  scan.range_max_m = laser.range_max_m;
  scan.T_robot_laser = laser.T_robot_laser;
  scan.ranges_m.assign(laser.beams, 0.0f);
  return scan;
}

void SimulateLaserScan(const World& world, const LaserOptions& laser, const Pose2& robot_pose,
                       std::mt19937_64& rng, LaserScan* scan) {
  const double time_s = scan->time_s;
  *scan = EmptyLaserScan(laser);
  scan->time_s = time_s;
  scan->odom_pose = robot_pose;
  SimulateScan(world, laser, robot_pose, rng, scan);
}

std::string LaserPresetName(LaserPreset preset) { return kPresets[static_cast<int>(preset)].name; }

bool ParseLaserPreset(const std::string& name, LaserPreset* preset) {
  for (int i = 0; i < kPresetCount; ++i) {
    if (name != kPresets[i].name) continue;
    *preset = static_cast<LaserPreset>(i);
    return true;
  }
  return false;
}

LaserOptions MakeLaserOptions(LaserPreset preset) {
  const LaserPresetRow& row = kPresets[static_cast<int>(preset)];
  LaserOptions laser;
  laser.beams = row.beams;
  laser.field_of_view_rad = row.field_of_view_deg * kDegree;
  laser.range_min_m = row.range_min_m;
  laser.range_max_m = row.range_max_m;
  laser.rate_hz = row.rate_hz;
  laser.range_noise_m = row.range_noise_m;
  return laser;
}

bool SimulatorOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  const auto positive = [](double value) { return std::isfinite(value) && value > 0.0; };
  const auto non_negative = [](double value) { return std::isfinite(value) && value >= 0.0; };
  const auto probability = [](double p) { return std::isfinite(p) && p >= 0.0 && p <= 1.0; };
  if (laps < 1 || laps > kMaxLaps) return fail("laps must be in [1, 100]");
  if (!std::isfinite(start_time_s) || start_time_s < 0.0)
    return fail("start_time_s must be a finite time >= 0");
  if (!positive(step_rate_hz) || step_rate_hz > 10000.0)
    return fail("step_rate_hz must be in (0, 10000]");
  if (laser.beams < 2 || laser.beams > 10000) return fail("the laser needs 2 to 10000 beams");
  if (!positive(laser.field_of_view_rad) || laser.field_of_view_rad > 2.0 * M_PI)
    return fail("the laser's field of view must be in (0, 2 pi]");
  if (!non_negative(laser.range_min_m) || !positive(laser.range_max_m) ||
      laser.range_max_m <= laser.range_min_m)
    return fail("the laser needs 0 <= range_min_m < range_max_m");
  if (StepsPerMessage(laser.rate_hz, step_rate_hz) == 0)
    return fail("the laser rate must divide step_rate_hz (e.g. 10 or 20 Hz at 100 Hz)");
  if (!non_negative(laser.range_noise_m)) return fail("range_noise_m must be >= 0");
  if (!non_negative(laser.range_step_m) || laser.range_step_m > 1.0)
    return fail("range_step_m must be in [0, 1] (metres; 0: no quantisation)");
  if (!probability(laser.dropout_probability) ||
      !probability(laser.spurious_max_range_probability) ||
      laser.dropout_probability + laser.spurious_max_range_probability > 1.0)
    return fail("dropout and spurious max-range probabilities must be in [0, 1], sum <= 1");
  if (!std::isfinite(laser.T_robot_laser.x) || !std::isfinite(laser.T_robot_laser.y) ||
      !std::isfinite(laser.T_robot_laser.yaw))
    return fail("the laser mounting must be finite");
  if (!positive(speed_mps) || speed_mps > 5.0) return fail("speed_mps must be in (0, 5]");
  if (!positive(max_yaw_rate_radps)) return fail("max_yaw_rate_radps must be > 0");
  if (!positive(max_accel_mps2)) return fail("max_accel_mps2 must be > 0");
  if (!positive(max_yaw_accel_radps2)) return fail("max_yaw_accel_radps2 must be > 0");
  if (!positive(waypoint_tolerance_m)) return fail("waypoint_tolerance_m must be > 0");
  if (!positive(wheel_base_m)) return fail("wheel_base_m must be > 0");
  if (!std::isfinite(odometry_error) || odometry_error <= -1.0 || odometry_error > 1.0)
    return fail("odometry_error must be in (-1, 1] (a fraction, +0.10 = +10 %)");
  if (!non_negative(encoder_noise_fraction) || encoder_noise_fraction > 1.0)
    return fail("encoder_noise_fraction must be in [0, 1]");
  if (StepsPerMessage(odometry_rate_hz, step_rate_hz) == 0)
    return fail("the odometry rate must divide step_rate_hz (e.g. 20 Hz at 100 Hz)");
  if (!std::isfinite(turn_gain_error) || turn_gain_error <= -1.0 || turn_gain_error > 1.0)
    return fail("turn_gain_error must be in (-1, 1] (a fraction, +0.02 = +2 %)");
  if (!std::isfinite(heading_drift_rad_per_m) || std::abs(heading_drift_rad_per_m) > 1.0)
    return fail("heading_drift_rad_per_m must be in [-1, 1]");
  if (!non_negative(heading_walk_rad_per_sqrt_m) || heading_walk_rad_per_sqrt_m > 1.0)
    return fail("heading_walk_rad_per_sqrt_m must be in [0, 1]");
  if (!non_negative(heading_bumps_per_100m) || heading_bumps_per_100m > 1000.0)
    return fail("heading_bumps_per_100m must be in [0, 1000]");
  if (!non_negative(heading_bump_rad) || heading_bump_rad > M_PI)
    return fail("heading_bump_rad must be in [0, pi]");
  if (!non_negative(scan_spacing_m) || scan_spacing_m > 1000.0)
    return fail("scan_spacing_m must be in [0, 1000] (metres; 0: off)");
  if (!non_negative(scan_angle_rad) || scan_angle_rad > 2.0 * M_PI)
    return fail("scan_angle_rad must be in [0, 2 pi] (0: off)");
  for (double bias : {gyro_bias_radps, accel_bias_x_mps2, accel_bias_y_mps2})
    if (!std::isfinite(bias)) return fail("IMU biases must be finite");
  if (!non_negative(gyro_noise_radps) || !non_negative(accel_noise_mps2))
    return fail("IMU noise must be >= 0");
  return true;
}

Status Simulate(const World& world, const Route& route, const SimulatorOptions& options,
                SimulationResult* result) {
  std::string why;
  if (!options.IsValid(&why)) return Status::InvalidInput("simulator: " + why);
  if (world.empty()) return Status::InvalidInput("simulator: the world is empty");
  const Status route_status = CheckRoute(world, route);
  if (!route_status.ok()) return route_status;

  *result = SimulationResult();
  result->world = world;
  SensorLog& log = result->log;
  const LaserOptions& laser = options.laser;
  const double dt_s = 1.0 / options.step_rate_hz;
  const int laser_steps = StepsPerMessage(laser.rate_hz, options.step_rate_hz);
  const int odometry_steps = StepsPerMessage(options.odometry_rate_hz, options.step_rate_hz);
  // A generous time budget: the route at cruise speed plus a stop-and-turn per waypoint,
  // tripled. Past it the controller is stuck (e.g. circling a waypoint) and we fail.
  const size_t visits = route.waypoints_m.size() * options.laps;
  const double expected_s = options.laps * route.LengthM() / options.speed_mps +
                            visits * (M_PI / options.max_yaw_rate_radps +
                                      2.0 * options.speed_mps / options.max_accel_mps2);
  const long max_steps = static_cast<long>(3.0 * expected_s / dt_s) + 6000;
  const size_t expected_scans = static_cast<size_t>(expected_s * laser.rate_hz * 1.2) + 16;
  log.scans.reserve(expected_scans);
  result->groundtruth.reserve(expected_scans);

  log.params["robot_front_laser_max"] = Format(laser.range_max_m);
  log.params["laser_front_laser_fov"] = Format(laser.field_of_view_rad / kDegree);
  log.params["laser_front_laser_resolution"] =
      Format(laser.field_of_view_rad / (laser.beams - 1) / kDegree);
  log.params["robot_frontlaser_offset"] = Format(laser.T_robot_laser.x);
  log.params["robot_frontlaser_side_offset"] = Format(laser.T_robot_laser.y);
  log.params["robot_frontlaser_angular_offset"] = Format(laser.T_robot_laser.yaw);
  log.params["hslam_sim_seed"] = std::to_string(options.seed);
  log.params["hslam_sim_odometry_error"] = Format(options.odometry_error);
  // Only what differs from the defaults, so that default runs keep their files.
  const auto record_if = [&log](bool set, const char* name, double value) {
    if (set) log.params[name] = Format(value);
  };
  record_if(laser.range_step_m > 0.0, "hslam_sim_range_step", laser.range_step_m);
  record_if(options.turn_gain_error != 0.0, "hslam_sim_turn_gain_error", options.turn_gain_error);
  record_if(options.heading_drift_rad_per_m != 0.0, "hslam_sim_heading_drift_deg_per_m",
            options.heading_drift_rad_per_m / kDegree);
  record_if(options.heading_walk_rad_per_sqrt_m > 0.0, "hslam_sim_heading_walk_deg_per_sqrt_m",
            options.heading_walk_rad_per_sqrt_m / kDegree);
  record_if(options.heading_bumps_per_100m > 0.0, "hslam_sim_heading_bumps_per_100m",
            options.heading_bumps_per_100m);
  record_if(options.heading_bumps_per_100m > 0.0, "hslam_sim_heading_bump_deg",
            options.heading_bump_rad / kDegree);
  record_if(options.scan_spacing_m > 0.0, "hslam_sim_scan_spacing", options.scan_spacing_m);
  record_if(options.scan_angle_rad > 0.0, "hslam_sim_scan_angle_deg",
            options.scan_angle_rad / kDegree);

  const LaserScan scan_template = EmptyLaserScan(laser);

  std::mt19937_64 laser_rng(StreamSeed(options.seed, 0));
  std::mt19937_64 encoder_rng(StreamSeed(options.seed, 1));
  std::mt19937_64 imu_rng(StreamSeed(options.seed, 2));
  // One distribution per engine: std::normal_distribution caches the second value of
  // each pair it draws, so a shared one would couple the streams.
  std::normal_distribution<double> encoder_gaussian(0.0, 1.0);
  std::normal_distribution<double> imu_gaussian(0.0, 1.0);
  HeadingErrors heading_errors(options, StreamSeed(options.seed, 3), StreamSeed(options.seed, 4));
  const bool add_heading_errors = heading_errors.enabled();
  const bool thinning = options.scan_spacing_m > 0.0 || options.scan_angle_rad > 0.0;
  // The scan is due once the true pose is far enough from the last recorded scan's.
  const auto scan_due = [&](const Pose2& pose) {
    if (!thinning || log.scans.empty()) return true;
    const Pose2& last = result->groundtruth.back().pose;
    return (options.scan_spacing_m > 0.0 &&
            (pose.translation() - last.translation()).norm() >= options.scan_spacing_m) ||
           (options.scan_angle_rad > 0.0 &&
            std::abs(WrapAngle(pose.yaw - last.yaw)) >= options.scan_angle_rad);
  };
  OdometryReading last_odometry{options.start_time_s, route.start_pose, 0.0, 0.0};

  PursuitController controller(route, options);
  Pose2 true_pose = route.start_pose;
  Pose2 odom_pose = route.start_pose;
  double previous_v_mps = 0.0;
  double odom_ds_m = 0.0;  // measured motion since the last odometry message
  double odom_dyaw_rad = 0.0;
  const double half_base_m = 0.5 * options.wheel_base_m;
  long step = 0;
  for (;; ++step) {
    if (step > max_steps) {
      return Status::Internal("simulator: the robot did not reach waypoint " +
                              std::to_string(controller.target_index() + 1) + " in time");
    }
    // Integer step counts keep the message times exact multiples of their periods.
    const double time_s = options.start_time_s + step * dt_s;
    if (step % odometry_steps == 0) {
      const double period_s = odometry_steps * dt_s;
      last_odometry = {time_s, odom_pose, odom_ds_m / period_s, odom_dyaw_rad / period_s};
      if (!thinning) log.odometry.push_back(last_odometry);
      odom_ds_m = 0.0;
      odom_dyaw_rad = 0.0;
    }
    if (step % laser_steps == 0 && scan_due(true_pose)) {
      if (thinning) {
        log.odometry.push_back(last_odometry);
        log.odometry.back().time_s = time_s;
        log.odometry.back().pose = odom_pose;
      }
      log.scans.push_back(scan_template);
      LaserScan& scan = log.scans.back();
      scan.time_s = time_s;
      scan.odom_pose = odom_pose;
      SimulateScan(world, laser, true_pose, laser_rng, &scan);
      result->groundtruth.push_back({time_s, true_pose});
    }
    double v_mps = 0.0;
    double w_radps = 0.0;
    controller.Step(true_pose, dt_s, &v_mps, &w_radps);
    if (controller.done()) break;
    if (options.imu) {
      // Body-frame specific force of planar motion: tangential dv/dt along x and the
      // centripetal v * w along y.
      log.imu.push_back(
          {time_s,
           w_radps + options.gyro_bias_radps + options.gyro_noise_radps * imu_gaussian(imu_rng),
           (v_mps - previous_v_mps) / dt_s + options.accel_bias_x_mps2 +
               options.accel_noise_mps2 * imu_gaussian(imu_rng),
           v_mps * w_radps + options.accel_bias_y_mps2 +
               options.accel_noise_mps2 * imu_gaussian(imu_rng)});
    }
    previous_v_mps = v_mps;

    const double left_m = (v_mps - w_radps * half_base_m) * dt_s;
    const double right_m = (v_mps + w_radps * half_base_m) * dt_s;
    IntegrateArc(v_mps, w_radps, dt_s, &true_pose);
    result->left_wheel_distance_m += left_m;
    result->right_wheel_distance_m += right_m;
    result->distance_m += std::abs(v_mps) * dt_s;

    const double noise = options.encoder_noise_fraction;
    const double left_measured_m = left_m * (1.0 + options.odometry_error) +
                                   noise * std::abs(left_m) * encoder_gaussian(encoder_rng);
    const double right_measured_m =
        right_m + noise * std::abs(right_m) * encoder_gaussian(encoder_rng);
    const double ds_measured_m = 0.5 * (left_measured_m + right_measured_m);
    double dyaw_measured_rad = (right_measured_m - left_measured_m) / options.wheel_base_m;
    if (add_heading_errors)
      dyaw_measured_rad += heading_errors.Step(w_radps * dt_s, std::abs(v_mps) * dt_s);
    IntegrateOdometry(ds_measured_m, dyaw_measured_rad, &odom_pose);
    odom_ds_m += ds_measured_m;
    odom_dyaw_rad += dyaw_measured_rad;
  }
  result->duration_s = step * dt_s;
  log.BuildEventStream();
  return Status::Ok();
}

Status Simulate(const BuiltinWorld& world, const SimulatorOptions& options,
                SimulationResult* result) {
  const Status status = Simulate(world.world, world.route, options, result);
  if (status.ok()) result->log.params["hslam_sim_world"] = world.name;
  return status;
}

}  // namespace hslam
