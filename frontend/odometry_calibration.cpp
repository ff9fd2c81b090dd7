#include "frontend/odometry_calibration.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hslam::frontend {
namespace {

// Forward distance of a motion: negative when driving backwards.
double SignedDistance(const Pose2& motion) {
  return motion.x < 0.0 ? -motion.Norm() : motion.Norm();
}

}  // namespace

bool OdometryCalibrationOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(forgetting_m > 0.0) || !std::isfinite(forgetting_m))
    return fail("odometry calibration: forgetting_m must be positive");
  if (!(prior_path_m2 > 0.0) || !(prior_turn_rad2 > 0.0) || !std::isfinite(prior_path_m2) ||
      !std::isfinite(prior_turn_rad2))
    return fail("odometry calibration: prior weights must be positive");
  if (!(max_scale_error >= 0.0 && max_scale_error < 1.0))
    return fail("odometry calibration: max_scale_error must be in [0, 1)");
  if (!(max_turn_per_metre >= 0.0) || !std::isfinite(max_turn_per_metre))
    return fail("odometry calibration: max_turn_per_metre must be finite and >= 0");
  if (!(outlier_m > 0.0) || !(outlier_rad > 0.0) || !std::isfinite(outlier_m) ||
      !std::isfinite(outlier_rad))
    return fail("odometry calibration: outlier thresholds must be positive");
  if (!(max_increment_m > 0.0))
    return fail("odometry calibration: max_increment_m must be positive");
  return true;
}

OdometryCalibration::OdometryCalibration(const OdometryCalibrationOptions& options)
    : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "OdometryCalibration: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

Pose2 OdometryCalibration::Apply(const Pose2& raw_motion) const {
  return Pose2(scale_ * raw_motion.x, scale_ * raw_motion.y,
               turn_gain_ * raw_motion.yaw + turn_per_metre_ * SignedDistance(raw_motion));
}

Pose2 OdometryCalibration::Correct(const Pose2& raw) {
  if (!options_.enabled) return raw;
  if (!started_) {
    started_ = true;
    last_raw_ = last_calibrated_ = raw;
    return raw;
  }
  const Pose2 increment = Between(last_raw_, raw);
  last_calibrated_ = last_calibrated_ *
                     (increment.Norm() <= options_.max_increment_m ? Apply(increment) : increment);
  last_raw_ = raw;
  return last_calibrated_;
}

bool OdometryCalibration::Observe(const Pose2& raw_motion, const Pose2& laser_motion,
                                  bool translation_observable) {
  if (!options_.enabled) return false;
  const double d_o = SignedDistance(raw_motion);
  const double th_o = raw_motion.yaw;
  if (d_o == 0.0 && th_o == 0.0) return false;
  const double d_l = SignedDistance(laser_motion);
  const double th_l = laser_motion.yaw;
  if (!std::isfinite(d_o) || !std::isfinite(th_o) || !std::isfinite(d_l) || !std::isfinite(th_l))
    return false;
  // Explainable by some calibration within the bounds?
  const double turn_slack = options_.outlier_rad + options_.max_scale_error * std::abs(th_o) +
                            options_.max_turn_per_metre * std::abs(d_o);
  const double distance_slack = options_.outlier_m + options_.max_scale_error * std::abs(d_o);
  if (std::abs(WrapAngle(th_l - th_o)) > turn_slack ||
      (translation_observable && std::abs(d_l - d_o) > distance_slack)) {
    ++outliers_;
    return false;
  }
  const double keep = std::exp(-std::abs(d_o) / options_.forgetting_m);
  t_lo_ *= keep;
  t_oo_ *= keep;
  r_aa_ *= keep;
  r_ab_ *= keep;
  r_bb_ *= keep;
  r_la_ *= keep;
  r_lb_ *= keep;
  if (translation_observable) {
    t_lo_ += d_l * d_o;
    t_oo_ += d_o * d_o;
  }
  r_aa_ += th_o * th_o;
  r_ab_ += th_o * d_o;
  r_bb_ += d_o * d_o;
  r_la_ += th_l * th_o;
  r_lb_ += th_l * d_o;
  ++samples_;
  Solve();
  return true;
}

void OdometryCalibration::Solve() {
  const double lp = options_.prior_path_m2;
  const double lt = options_.prior_turn_rad2;
  const double e = options_.max_scale_error;
  scale_ = std::clamp((t_lo_ + lp) / (t_oo_ + lp), 1.0 - e, 1.0 + e);
  // [r_aa + lt, r_ab; r_ab, r_bb + lp] [k; c] = [r_la + lt; r_lb]: positive definite.
  const double a = r_aa_ + lt, b = r_ab_, d = r_bb_ + lp;
  const double det = a * d - b * b;
  if (!(det > 0.0)) return;
  const double k = (d * (r_la_ + lt) - b * r_lb_) / det;
  const double c = (a * r_lb_ - b * (r_la_ + lt)) / det;
  turn_gain_ = std::clamp(k, 1.0 - e, 1.0 + e);
  turn_per_metre_ = std::clamp(c, -options_.max_turn_per_metre, options_.max_turn_per_metre);
}

}  // namespace hslam::frontend
