#ifndef HSLAM_BACKEND_MOTION_EVIDENCE_H_
#define HSLAM_BACKEND_MOTION_EVIDENCE_H_

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "core/pose2.h"
#include "frontend/learned_motion_noise.h"

// The motion between two keyframes as several sources measure it (the laser-odometry track,
// the particle filter's best particle, the wheel odometry), each with a noise level learned
// on line from its disagreement with the verified local matches, per direction: forward,
// sideways and heading. No fixed choice between the sources: where the local match fails,
// the sources are fused by their learned noise. Where they disagree, the scan decides
// between them (the filter follows the track it is predicted from, so a vote would not).

namespace hslam::backend {

enum class MotionSource { kTrack = 0, kFilter = 1, kOdometry = 2 };
constexpr int kMotionSources = 3;
const char* MotionSourceLabel(MotionSource source);

struct MotionEvidenceOptions {
  // Every source's noise model, prior and forgetting; its outlier_chi2 also tells when two
  // sources disagree.
  frontend::LearnedMotionNoiseOptions noise;
  // Where no match decides between disagreeing sources, one is taken over another only
  // when its outlier rate is lower by more than this.
  double outlier_rate_margin = 0.02;

  bool IsValid(std::string* why) const;
};

// One motion estimate with its covariance (the previous keyframe's frame).
struct MotionEstimate {
  Pose2 motion;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();
};

class MotionEvidence {
 public:
  using Guesses = std::array<std::optional<Pose2>, kMotionSources>;

  explicit MotionEvidence(const MotionEvidenceOptions& options = {});

  // The learned covariance of `source`'s measurement of `motion`.
  Eigen::Matrix3d Covariance(MotionSource source, const Pose2& motion) const;

  // The fusion of the guesses given, each by its learned covariance; nullopt without any.
  std::optional<MotionEstimate> Fuse(const Guesses& guesses) const;

  // Whether every two guesses agree within their learned covariances (outlier_chi2).
  bool Agree(const Guesses& guesses) const;

  // Learns from a verified motion (a local match with its covariance): each guess's
  // residual, per direction, less the verified motion's own variance.
  void Observe(const Guesses& guesses, const MotionEstimate& verified);

  // The learned noise of a source: sigma per √m of forward, sideways and heading motion.
  Eigen::Vector3d Sigmas(MotionSource source) const { return noise_[Index(source)].Sigmas(); }
  // How often the source disagreed with a verified motion (outlier_chi2), over the
  // horizon: a source that is right to a centimetre but fails now and then (a laser track
  // in a corridor) is not the one to take where the sources disagree and no match decides.
  double OutlierRate(MotionSource source) const { return noise_[Index(source)].outlier_rate(); }
  int observations(MotionSource source) const { return noise_[Index(source)].observations(); }

 private:
  static int Index(MotionSource source) { return static_cast<int>(source); }

  const MotionEvidenceOptions options_;
  std::array<frontend::LearnedMotionNoise, kMotionSources> noise_;
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_MOTION_EVIDENCE_H_
