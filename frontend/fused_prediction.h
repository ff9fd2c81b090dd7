#ifndef HSLAM_FRONTEND_FUSED_PREDICTION_H_
#define HSLAM_FRONTEND_FUSED_PREDICTION_H_

#include <string>

#include "core/pose2.h"
#include "frontend/polar_scan_matcher.h"

// The prediction step of "Fast SLAM using Polar Scan Matching and Particle Weight based
// Occupancy Grid Map for Mobile Robot" (the first paper), Eq. 1:
//   dX = (1 - w_s) dX_odom + w_s dX_psm,   w_s = K_p / e_psm + dtheta_odom,
// clamped to [0, 1], with its two conditions (low sum of particle weights, corridor) under
// which PSM is not trusted. The default mode goes beyond the scalar blend and fuses the two
// motions per direction by their information matrices (design §5).

namespace hslam::frontend {

enum class FusedPredictionMode {
  kPerDirection,  // information fusion: PSM decides where it is certain, odometry elsewhere
  kScalar,        // the paper's Eq. 1 scalar blend, kept for comparison
};

struct FusedPredictionOptions {
  // How odometry and PSM are combined.
  FusedPredictionMode mode = FusedPredictionMode::kPerDirection;
  // K_p of Eq. 1 (metres): w_s = K_p / e_psm + |dtheta_odom|; 0.01 gives w_s = 0.5 at
  // e_psm = 2 cm on a straight run, i.e. a typical indoor PSM error weighs half.
  double scan_gain_m = 0.01;
  // Odometry uncertainty (per-direction mode), as LaserOdometryOptions: sigma_xy =
  // odometry_sigma_m + odometry_sigma_per_metre * distance ...
  double odometry_sigma_m = 0.01;
  // ... growth of sigma_xy per metre travelled.
  double odometry_sigma_per_metre = 0.1;
  // Heading: sigma = rad + rad_per_metre * distance + rad_per_rad * |turn|.
  double odometry_sigma_rad = 0.02;
  // ... growth of the heading sigma per metre travelled.
  double odometry_sigma_rad_per_metre = 0.1;
  // ... growth of the heading sigma per radian turned.
  double odometry_sigma_rad_per_rad = 0.1;
  // The paper's condition 1: a mean unnormalised particle weight (Eq. 2, w_p =
  // exp(-c E), 1 for a perfect particle) below this means all particles lost track, and
  // the prediction trusts odometry alone. The filter tests it with IsLowWeightSum. 1e-6 is
  // E > 0.14 m at c = 100: a scan that fits nowhere. At 1e-3 (E > 0.07 m) clutter alone
  // triggered it on a third of intel's updates and the odometry-only predictions it
  // forced broke the map (relation error 0.14 m instead of 0.038 m).
  double low_weight_sum_threshold = 1e-6;

  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

struct FusedPrediction {
  // The predicted motion in the robot frame at the previous scan (T_prev_cur).
  Pose2 motion;
  // Scalar mode: the Eq. 1 weight w_s applied (0 when PSM is not used). Per-direction
  // mode: trace((I_psm + I_odom)^-1 I_psm) / 3, the mean share PSM had (a diagnostic).
  double scan_weight = 0.0;
  // False when the prediction is odometry alone (PSM failed or low weight sum).
  bool used_psm = false;
};

// The paper's condition 1 for a sum of unnormalised particle weights; a NaN, negative or
// zero sum counts as low.
bool IsLowWeightSum(double weight_sum, const FusedPredictionOptions& options);

// w_s of Eq. 1: K_p / e_psm + |turn|, clamped to [0, 1]. The turn enters by magnitude (a
// right turn degrades odometry as a left one does). e_psm <= 0 (a perfect match) gives 1.
double ScalarScanWeight(double psm_error_m, double odometry_turn_rad,
                        const FusedPredictionOptions& options);

// Fuses the odometry motion and the PSM match of the same scan pair (both T_prev_cur).
// - PSM failed (!psm.ok(), or a non-finite error or information) or low_weight_sum:
//   the odometry motion, exactly, with used_psm false.
// - kScalar: Eq. 1, heading blended on the shorter arc. In a corridor (psm.corridor) the
//   scalar rule cannot tell directions apart, so the translation is projected instead:
//   odometry along psm.corridor_direction_rad, PSM across it, PSM heading (scan_weight 1).
// - kPerDirection: FuseMotions of PSM (psm.information) and odometry (MotionGuessInformation
//   from the odometry sigmas); in a corridor odometry carries the along-corridor motion
//   because PSM has no information there.
// The options must be valid; invalid options abort.
FusedPrediction FuseOdometryAndPsm(const Pose2& odometry_motion, const PsmResult& psm,
                                   bool low_weight_sum, const FusedPredictionOptions& options);

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_FUSED_PREDICTION_H_
