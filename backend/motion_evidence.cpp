#include "backend/motion_evidence.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hslam::backend {
namespace {

// (x, y, yaw - reference_yaw) of a pose, the angle on the shorter arc.
Eigen::Vector3d Relative(const Pose2& pose, double reference_yaw) {
  return Eigen::Vector3d(pose.x, pose.y, WrapAngle(pose.yaw - reference_yaw));
}

}  // namespace

double MotionChi2(const Pose2& a, const Pose2& b, const Eigen::Matrix3d& covariance) {
  const Eigen::Vector3d difference(a.x - b.x, a.y - b.y, WrapAngle(a.yaw - b.yaw));
  return difference.dot(covariance.ldlt().solve(difference));
}

const char* MotionSourceLabel(MotionSource source) {
  switch (source) {
    case MotionSource::kTrack:
      return "track";
    case MotionSource::kFilter:
      return "filter";
    case MotionSource::kOdometry:
      return "odometry";
  }
  return "?";
}

bool MotionEvidenceOptions::IsValid(std::string* why) const {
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

MotionEvidence::MotionEvidence(const MotionEvidenceOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "MotionEvidence: invalid options: %s\n", why.c_str());
    std::abort();
  }
  const double m2 = options_.prior_sigma_m * options_.prior_sigma_m;
  const double rad2 = options_.prior_sigma_rad * options_.prior_sigma_rad;
  variance_.fill(Eigen::Vector3d(m2, m2, rad2));
}

double MotionEvidence::Shape(const Pose2& motion) const {
  return motion.Norm() + options_.turn_metres_per_rad * std::abs(motion.yaw) + options_.min_metres;
}

Eigen::Matrix3d MotionEvidence::Covariance(MotionSource source, const Pose2& motion) const {
  return (variance_[Index(source)] * Shape(motion)).asDiagonal();
}

Eigen::Vector3d MotionEvidence::Sigmas(MotionSource source) const {
  return variance_[Index(source)].cwiseSqrt();
}

std::optional<MotionEstimate> MotionEvidence::Fuse(const Guesses& guesses) const {
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  std::optional<double> reference_yaw;
  for (int s = 0; s < kMotionSources; ++s) {
    if (!guesses[s]) continue;
    if (!reference_yaw) reference_yaw = guesses[s]->yaw;
    const Eigen::Matrix3d information =
        Covariance(static_cast<MotionSource>(s), *guesses[s]).inverse();
    sum += information;
    weighted += information * Relative(*guesses[s], *reference_yaw);
  }
  if (!reference_yaw) return std::nullopt;
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(sum);
  const Eigen::Vector3d mean = ldlt.solve(weighted);
  return MotionEstimate{Pose2(mean.x(), mean.y(), *reference_yaw + mean.z()),
                        ldlt.solve(Eigen::Matrix3d::Identity())};
}

bool MotionEvidence::Agree(const Guesses& guesses) const {
  for (int a = 0; a < kMotionSources; ++a) {
    for (int b = a + 1; b < kMotionSources; ++b) {
      if (!guesses[a] || !guesses[b]) continue;
      const Eigen::Vector3d difference(guesses[a]->x - guesses[b]->x, guesses[a]->y - guesses[b]->y,
                                       WrapAngle(guesses[a]->yaw - guesses[b]->yaw));
      const Eigen::Matrix3d spread = Covariance(static_cast<MotionSource>(a), *guesses[a]) +
                                     Covariance(static_cast<MotionSource>(b), *guesses[b]);
      if (difference.dot(spread.ldlt().solve(difference)) > options_.outlier_chi2) return false;
    }
  }
  return true;
}

void MotionEvidence::Observe(const Guesses& guesses, const MotionEstimate& verified) {
  const double shape = Shape(verified.motion);
  const Eigen::Vector3d own = verified.covariance.diagonal();
  for (int s = 0; s < kMotionSources; ++s) {
    if (!guesses[s]) continue;
    Eigen::Vector3d residual(guesses[s]->x - verified.motion.x, guesses[s]->y - verified.motion.y,
                             WrapAngle(guesses[s]->yaw - verified.motion.yaw));
    Eigen::Vector3d& variance = variance_[s];
    const double weight =
        1.0 / std::min(options_.prior_weight + observations_[s] + 1.0, options_.horizon);
    const Eigen::Matrix3d spread =
        Covariance(static_cast<MotionSource>(s), *guesses[s]) + verified.covariance;
    const bool outlier = residual.dot(spread.ldlt().solve(residual)) > options_.outlier_chi2;
    outlier_rate_[s] += weight * ((outlier ? 1.0 : 0.0) - outlier_rate_[s]);
    for (int d = 0; d < 3; ++d) {
      // Where the verified motion knows less than the source (a corridor's axis), it
      // cannot judge it.
      if (own[d] > 0.25 * variance[d] * shape) continue;
      const double sample = std::max(0.0, residual[d] * residual[d] - own[d]) / shape;
      variance[d] += weight * (std::min(sample, options_.residual_cap * variance[d]) - variance[d]);
      // Never below a millimetre / a hundredth of a degree per √m: a source that agreed
      // exactly so far is not exact.
      variance[d] = std::max(variance[d], d < 2 ? 1e-6 : 3e-8);
    }
    ++observations_[s];
  }
}

}  // namespace hslam::backend
