#include "frontend/learned_motion_noise.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hslam::frontend {

double MotionChi2(const Pose2& a, const Pose2& b, const Eigen::Matrix3d& covariance) {
  const Eigen::Vector3d difference(a.x - b.x, a.y - b.y, WrapAngle(a.yaw - b.yaw));
  return difference.dot(covariance.ldlt().solve(difference));
}

bool LearnedMotionNoiseOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(prior_sigma_m > 0.0 && prior_sigma_rad > 0.0))
    return fail("prior_sigma_m and prior_sigma_rad must be > 0");
  if (!(turn_metres_per_rad >= 0.0 && min_metres > 0.0))
    return fail("turn_metres_per_rad must be >= 0 and min_metres > 0");
  if (!(prior_weight >= 1.0 && horizon >= prior_weight))
    return fail("prior_weight must be >= 1 and horizon >= prior_weight");
  if (!(residual_cap > 1.0 && outlier_chi2 > 0.0))
    return fail("residual_cap must be > 1 and outlier_chi2 > 0");
  return true;
}

LearnedMotionNoise::LearnedMotionNoise(const LearnedMotionNoiseOptions& options)
    : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "LearnedMotionNoise: invalid options: %s\n", why.c_str());
    std::abort();
  }
  const double m2 = options_.prior_sigma_m * options_.prior_sigma_m;
  variance_ = Eigen::Vector3d(m2, m2, options_.prior_sigma_rad * options_.prior_sigma_rad);
}

double LearnedMotionNoise::Shape(const Pose2& motion) const {
  return motion.Norm() + options_.turn_metres_per_rad * std::abs(motion.yaw) + options_.min_metres;
}

Eigen::Matrix3d LearnedMotionNoise::Covariance(const Pose2& motion) const {
  return (variance_ * Shape(motion)).asDiagonal();
}

bool LearnedMotionNoise::Observe(const Pose2& guess, const Pose2& verified,
                                 const Eigen::Matrix3d& verified_covariance) {
  const double shape = Shape(verified);
  const Eigen::Vector3d own = verified_covariance.diagonal();
  const Eigen::Vector3d residual(guess.x - verified.x, guess.y - verified.y,
                                 WrapAngle(guess.yaw - verified.yaw));
  const double weight =
      1.0 / std::min(options_.prior_weight + observations_ + 1.0, options_.horizon);
  const Eigen::Matrix3d spread = Covariance(guess) + verified_covariance;
  const bool outlier = residual.dot(spread.ldlt().solve(residual)) > options_.outlier_chi2;
  outlier_rate_ += weight * ((outlier ? 1.0 : 0.0) - outlier_rate_);
  for (int d = 0; d < 3; ++d) {
    // Where the verified motion knows less than the source (a corridor's axis), it
    // cannot judge it.
    if (own[d] > 0.25 * variance_[d] * shape) continue;
    const double sample = std::max(0.0, residual[d] * residual[d] - own[d]) / shape;
    variance_[d] +=
        weight * (std::min(sample, options_.residual_cap * variance_[d]) - variance_[d]);
    // Never below a millimetre / a hundredth of a degree per √m: a source that agreed
    // exactly so far is not exact.
    variance_[d] = std::max(variance_[d], d < 2 ? 1e-6 : 3e-8);
  }
  ++observations_;
  return outlier;
}

}  // namespace hslam::frontend
