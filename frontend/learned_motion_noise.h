#ifndef HSLAM_FRONTEND_LEARNED_MOTION_NOISE_H_
#define HSLAM_FRONTEND_LEARNED_MOTION_NOISE_H_

#include <Eigen/Core>
#include <string>

#include "core/pose2.h"

// The noise of one source of relative motion (wheel odometry, a laser track, a predicted
// motion), learned on line per direction (forward, sideways, heading) from its residuals
// against verified motions that carry their own covariance. The model is a random walk:
// variance = rate · (distance + turn_metres_per_rad · |turn| + min_metres), the rate learned
// by exponential forgetting from a prior. No fixed trust: a source is believed as much as it
// has lately deserved.

namespace hslam::frontend {

struct LearnedMotionNoiseOptions {
  // Prior noise, as a random walk: sigma in metres (radians) per √m of Shape().
  double prior_sigma_m = 0.05;
  double prior_sigma_rad = 0.02;
  // A turn counts as this much path (metres per radian) and every step as at least
  // min_metres: a robot turning on the spot still accumulates error.
  double turn_metres_per_rad = 1.0;
  double min_metres = 0.1;
  // The prior weighs as this many observations; the learned variance forgets with the
  // same horizon (exponential forgetting over about this many observations).
  double prior_weight = 10.0;
  double horizon = 100.0;
  // A residual counts at most this many times its current variance (squared whitened
  // residual cap): one wild step moves the estimate, but only so far.
  double residual_cap = 16.0;
  // A residual beyond this squared Mahalanobis distance (chi-square, 3 dof, 99.9 %) is an
  // outlier, counted in outlier_rate().
  double outlier_chi2 = 16.27;

  bool IsValid(std::string* why) const;
};

// The squared Mahalanobis distance between two motions, in the sum of their covariances.
double MotionChi2(const Pose2& a, const Pose2& b, const Eigen::Matrix3d& covariance);

class LearnedMotionNoise {
 public:
  // The options must be valid; invalid options abort.
  explicit LearnedMotionNoise(const LearnedMotionNoiseOptions& options = {});

  // The learned covariance of the source's measurement of `motion` (diagonal, in the
  // frame of the motion's start).
  Eigen::Matrix3d Covariance(const Pose2& motion) const;
  // The learned sigmas per √m of forward, sideways and heading motion.
  Eigen::Vector3d Sigmas() const { return variance_.cwiseSqrt(); }

  // Learns from one measurement `guess` of a motion verified as `verified` with
  // covariance `verified_covariance`: the residual per direction, less the verified
  // motion's own variance. A direction the verified motion knows less well than the
  // source (a corridor's axis) is not judged. Returns whether the guess was an outlier.
  bool Observe(const Pose2& guess, const Pose2& verified,
               const Eigen::Matrix3d& verified_covariance);

  // How often the guesses disagreed with the verified motion (outlier_chi2), over the
  // horizon.
  double outlier_rate() const { return outlier_rate_; }
  int observations() const { return observations_; }

 private:
  double Shape(const Pose2& motion) const;

  LearnedMotionNoiseOptions options_;
  Eigen::Vector3d variance_;  // per unit of Shape(): forward, sideways, heading
  int observations_ = 0;
  double outlier_rate_ = 0.0;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_LEARNED_MOTION_NOISE_H_
