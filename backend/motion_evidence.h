#ifndef HSLAM_BACKEND_MOTION_EVIDENCE_H_
#define HSLAM_BACKEND_MOTION_EVIDENCE_H_

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>

#include "core/pose2.h"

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
  // Prior noise of every source, as a random walk: variance = sigma² · (distance +
  // turn_metres_per_rad · |turn| + min_metres) per direction, sigma in units per √m.
  double prior_sigma_m = 0.05;
  double prior_sigma_rad = 0.02;
  // A turn counts as this much path (metres per radian) and every step as at least
  // min_metres: a robot turning on the spot still accumulates error.
  double turn_metres_per_rad = 1.0;
  double min_metres = 0.1;
  // The prior weighs as this many observations; the learned variance forgets with the
  // same horizon (exponential forgetting over about this many keyframes).
  double prior_weight = 10.0;
  double horizon = 100.0;
  // A residual counts at most this many times its current variance (squared whitened
  // residual cap): one wild step moves the estimate, but only so far.
  double residual_cap = 16.0;
  // Two estimates whose squared Mahalanobis distance exceeds this (chi-square, 3 dof,
  // 99.9 %) disagree.
  double outlier_chi2 = 16.27;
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

// The squared Mahalanobis distance between two motions, in the sum of their covariances.
double MotionChi2(const Pose2& a, const Pose2& b, const Eigen::Matrix3d& covariance);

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
  Eigen::Vector3d Sigmas(MotionSource source) const;
  // How often the source disagreed with a verified motion (outlier_chi2), over the
  // horizon: a source that is right to a centimetre but fails now and then (a laser track
  // in a corridor) is not the one to take where the sources disagree and no match decides.
  double OutlierRate(MotionSource source) const { return outlier_rate_[Index(source)]; }
  int observations(MotionSource source) const { return observations_[Index(source)]; }

 private:
  static int Index(MotionSource source) { return static_cast<int>(source); }
  double Shape(const Pose2& motion) const;

  const MotionEvidenceOptions options_;
  // Per source: the variance per unit of Shape() of forward, sideways and heading motion.
  std::array<Eigen::Vector3d, kMotionSources> variance_;
  std::array<int, kMotionSources> observations_{};
  std::array<double, kMotionSources> outlier_rate_{};
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_MOTION_EVIDENCE_H_
