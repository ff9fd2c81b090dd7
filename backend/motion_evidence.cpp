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

const MotionEvidenceOptions& Checked(const MotionEvidenceOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    std::fprintf(stderr, "MotionEvidence: invalid options: %s\n", why.c_str());
    std::abort();
  }
  return options;
}

}  // namespace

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
  if (!noise.IsValid(why)) return false;
  if (!(outlier_rate_margin >= 0.0)) {
    if (why != nullptr) *why = "outlier_rate_margin must be >= 0";
    return false;
  }
  return true;
}

MotionEvidence::MotionEvidence(const MotionEvidenceOptions& options)
    : options_(Checked(options)),
      noise_{frontend::LearnedMotionNoise(options.noise),
             frontend::LearnedMotionNoise(options.noise),
             frontend::LearnedMotionNoise(options.noise)} {}

Eigen::Matrix3d MotionEvidence::Covariance(MotionSource source, const Pose2& motion) const {
  return noise_[Index(source)].Covariance(motion);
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
      const Eigen::Matrix3d spread = Covariance(static_cast<MotionSource>(a), *guesses[a]) +
                                     Covariance(static_cast<MotionSource>(b), *guesses[b]);
      if (frontend::MotionChi2(*guesses[a], *guesses[b], spread) > options_.noise.outlier_chi2)
        return false;
    }
  }
  return true;
}

void MotionEvidence::Observe(const Guesses& guesses, const MotionEstimate& verified) {
  for (int s = 0; s < kMotionSources; ++s)
    if (guesses[s]) noise_[s].Observe(*guesses[s], verified.motion, verified.covariance);
}

}  // namespace hslam::backend
