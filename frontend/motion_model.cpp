#include "frontend/motion_model.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>

namespace hslam::frontend {
namespace {

// Keeps Gaussian log densities finite when a model's noise (or the motion) is zero.
constexpr double kMinVariance = 1e-12;
// Below this |w * dt| (radians) the arc is treated as a straight line.
constexpr double kMinArcAngle_rad = 1e-9;

bool AllNonNegative(std::initializer_list<double> values) {
  for (const double v : values)
    if (!(v >= 0.0) || !std::isfinite(v)) return false;
  return true;
}

// log N(error; 0, variance).
double LogGaussian(double error, double variance) {
  const double var = std::max(variance, kMinVariance);
  return -0.5 * (error * error / var + std::log(2.0 * M_PI * var));
}

// The pose reached by rotating rot1, driving trans, rotating rot2.
Pose2 Compose(const Pose2& pose, double rot1_rad, double trans_m, double rot2_rad) {
  return pose *
         Pose2(trans_m * std::cos(rot1_rad), trans_m * std::sin(rot1_rad), rot1_rad + rot2_rad);
}

template <typename Options>
void CheckOrAbort(const Options& options, const char* name) {
  std::string why;
  if (!options.IsValid(&why)) {
    std::fprintf(stderr, "%s: invalid options: %s\n", name, why.c_str());
    std::abort();
  }
}

}  // namespace

bool OdometryMotionModelOptions::IsValid(std::string* why) const {
  if (!AllNonNegative({alpha1, alpha2, alpha3, alpha4})) {
    if (why != nullptr) *why = "odometry motion model: alpha1..alpha4 must be finite and >= 0";
    return false;
  }
  if (!AllNonNegative({min_translation_m}) || min_translation_m > 0.1) {
    if (why != nullptr) *why = "odometry motion model: min_translation_m must be in [0, 0.1]";
    return false;
  }
  return true;
}

OdometryMotionModel::OdometryMotionModel(const OdometryMotionModelOptions& options)
    : options_(options) {
  CheckOrAbort(options_, "OdometryMotionModel");
}

OdometryDeltas OdometryMotionModel::Decompose(const Pose2& relative_motion) const {
  OdometryDeltas d;
  const double distance = relative_motion.Norm();
  if (distance < options_.min_translation_m) {
    // Turning in place: atan2 of encoder noise is no direction.
    d.trans_m = relative_motion.x;
    d.rot2_rad = relative_motion.yaw;
    return d;
  }
  d.rot1_rad = std::atan2(relative_motion.y, relative_motion.x);
  d.trans_m = distance;
  if (std::abs(d.rot1_rad) > M_PI / 2.0) {  // reversing
    d.rot1_rad = WrapAngle(d.rot1_rad + M_PI);
    d.trans_m = -distance;
  }
  d.rot2_rad = WrapAngle(relative_motion.yaw - d.rot1_rad);
  return d;
}

Pose2 OdometryMotionModel::Sample(const Pose2& pose, const Pose2& odom_from, const Pose2& odom_to,
                                  std::mt19937_64& rng) const {
  return SampleRelative(pose, Between(odom_from, odom_to), rng);
}

Pose2 OdometryMotionModel::SampleRelative(const Pose2& pose, const Pose2& relative_motion,
                                          std::mt19937_64& rng) const {
  const OdometryDeltas d = Decompose(relative_motion);
  const double rot1_2 = d.rot1_rad * d.rot1_rad;
  const double rot2_2 = d.rot2_rad * d.rot2_rad;
  const double trans_2 = d.trans_m * d.trans_m;
  const auto& o = options_;
  // Table 5.6: variances alpha1 rot1^2 + alpha2 trans^2, alpha3 trans^2 + alpha4 (rot1^2 +
  // rot2^2), alpha1 rot2^2 + alpha2 trans^2. A unit normal scaled by the standard
  // deviation allows zero noise (std::normal_distribution needs sigma > 0).
  std::normal_distribution<double> unit(0.0, 1.0);
  const double rot1 = d.rot1_rad + std::sqrt(o.alpha1 * rot1_2 + o.alpha2 * trans_2) * unit(rng);
  const double trans =
      d.trans_m + std::sqrt(o.alpha3 * trans_2 + o.alpha4 * (rot1_2 + rot2_2)) * unit(rng);
  const double rot2 = d.rot2_rad + std::sqrt(o.alpha1 * rot2_2 + o.alpha2 * trans_2) * unit(rng);
  return Compose(pose, rot1, trans, rot2);
}

double OdometryMotionModel::LogLikelihood(const Pose2& from, const Pose2& to,
                                          const Pose2& odom_from, const Pose2& odom_to) const {
  const OdometryDeltas u = Decompose(Between(odom_from, odom_to));
  const OdometryDeltas h = Decompose(Between(from, to));
  const double rot1_2 = u.rot1_rad * u.rot1_rad;
  const double rot2_2 = u.rot2_rad * u.rot2_rad;
  const double trans_2 = u.trans_m * u.trans_m;
  const auto& o = options_;
  // Table 5.5: p1 * p2 * p3, here as log p1 + log p2 + log p3.
  return LogGaussian(WrapAngle(u.rot1_rad - h.rot1_rad), o.alpha1 * rot1_2 + o.alpha2 * trans_2) +
         LogGaussian(u.trans_m - h.trans_m, o.alpha3 * trans_2 + o.alpha4 * (rot1_2 + rot2_2)) +
         LogGaussian(WrapAngle(u.rot2_rad - h.rot2_rad), o.alpha1 * rot2_2 + o.alpha2 * trans_2);
}

bool VelocityMotionModelOptions::IsValid(std::string* why) const {
  if (!AllNonNegative({alpha1, alpha2, alpha3, alpha4, alpha5, alpha6})) {
    if (why != nullptr) *why = "velocity motion model: alpha1..alpha6 must be finite and >= 0";
    return false;
  }
  return true;
}

VelocityMotionModel::VelocityMotionModel(const VelocityMotionModelOptions& options)
    : options_(options) {
  CheckOrAbort(options_, "VelocityMotionModel");
}

Pose2 VelocityMotionModel::Sample(const Pose2& pose, double v_mps, double w_radps, double dt_s,
                                  std::mt19937_64& rng) const {
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return pose;
  const double v2 = v_mps * v_mps;
  const double w2 = w_radps * w_radps;
  const auto& o = options_;
  std::normal_distribution<double> unit(0.0, 1.0);
  // Table 5.3: v_hat, w_hat and gamma_hat.
  const double v = v_mps + std::sqrt(o.alpha1 * v2 + o.alpha2 * w2) * unit(rng);
  const double w = w_radps + std::sqrt(o.alpha3 * v2 + o.alpha4 * w2) * unit(rng);
  const double gamma = std::sqrt(o.alpha5 * v2 + o.alpha6 * w2) * unit(rng);
  // The book's x' = x - v/w sin(th) + v/w sin(th + w dt) (and y') is the chord of the arc:
  // length 2 v/w sin(w dt / 2) along th + w dt / 2. Written so, it has no v/w blow-up and
  // tends to v dt as w -> 0.
  const double arc_rad = w * dt_s;
  const double chord_m =
      std::abs(arc_rad) < kMinArcAngle_rad ? v * dt_s : 2.0 * v / w * std::sin(0.5 * arc_rad);
  const double heading = pose.yaw + 0.5 * arc_rad;
  return Pose2(pose.x + chord_m * std::cos(heading), pose.y + chord_m * std::sin(heading),
               pose.yaw + arc_rad + gamma * dt_s);
}

}  // namespace hslam::frontend
