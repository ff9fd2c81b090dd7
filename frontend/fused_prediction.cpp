#include "frontend/fused_prediction.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "frontend/motion_fusion.h"

namespace hslam::frontend {
namespace {

FusedPrediction OdometryOnly(const Pose2& odometry_motion) { return {odometry_motion, 0.0, false}; }

// Eq. 1 of the first paper, with the corridor projection of the scalar mode.
FusedPrediction FuseScalar(const Pose2& odometry_motion, const PsmResult& psm,
                           const FusedPredictionOptions& options) {
  if (psm.corridor) {
    const Eigen::Vector2d along(std::cos(psm.corridor_direction_rad),
                                std::sin(psm.corridor_direction_rad));
    const Eigen::Vector2d across(-along.y(), along.x());
    const Eigen::Vector2d t = along.dot(odometry_motion.translation()) * along +
                              across.dot(psm.T_ref_cur.translation()) * across;
    return {Pose2(t.x(), t.y(), psm.T_ref_cur.yaw), 1.0, true};
  }
  const double w_s = ScalarScanWeight(psm.error_m, odometry_motion.yaw, options);
  return {Interpolate(odometry_motion, psm.T_ref_cur, w_s), w_s, true};
}

FusedPrediction FusePerDirection(const Pose2& odometry_motion, const PsmResult& psm,
                                 const FusedPredictionOptions& o) {
  const Eigen::Matrix3d odometry_information = MotionGuessInformation(
      odometry_motion, o.odometry_sigma_m, o.odometry_sigma_per_metre, o.odometry_sigma_rad,
      o.odometry_sigma_rad_per_metre, o.odometry_sigma_rad_per_rad);
  FusedPrediction fused;
  fused.motion = FuseMotions(psm.T_ref_cur, psm.information, odometry_motion, odometry_information);
  fused.used_psm = true;
  // The odometry information is positive definite (sigmas > 0), so the sum is too.
  const Eigen::Matrix3d share =
      (psm.information + odometry_information).ldlt().solve(psm.information);
  fused.scan_weight = share.allFinite() ? std::clamp(share.trace() / 3.0, 0.0, 1.0) : 0.0;
  return fused;
}

}  // namespace

bool FusedPredictionOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (mode != FusedPredictionMode::kPerDirection && mode != FusedPredictionMode::kScalar)
    return fail("fused prediction: unknown mode");
  if (!(scan_gain_m >= 0.0) || !std::isfinite(scan_gain_m))
    return fail("fused prediction: scan_gain_m must be finite and >= 0");
  if (!(odometry_sigma_m > 0.0) || !(odometry_sigma_rad > 0.0) ||
      !std::isfinite(odometry_sigma_m) || !std::isfinite(odometry_sigma_rad))
    return fail("fused prediction: odometry_sigma_m and odometry_sigma_rad must be positive");
  if (!(odometry_sigma_per_metre >= 0.0) || !(odometry_sigma_rad_per_metre >= 0.0) ||
      !(odometry_sigma_rad_per_rad >= 0.0) || !std::isfinite(odometry_sigma_per_metre) ||
      !std::isfinite(odometry_sigma_rad_per_metre) || !std::isfinite(odometry_sigma_rad_per_rad))
    return fail("fused prediction: odometry sigma growth rates must be finite and >= 0");
  if (!(low_weight_sum_threshold >= 0.0) || !std::isfinite(low_weight_sum_threshold))
    return fail("fused prediction: low_weight_sum_threshold must be finite and >= 0");
  return true;
}

bool IsLowWeightSum(double weight_sum, const FusedPredictionOptions& options) {
  return !(weight_sum > 0.0) || weight_sum < options.low_weight_sum_threshold;
}

double ScalarScanWeight(double psm_error_m, double odometry_turn_rad,
                        const FusedPredictionOptions& options) {
  if (!(psm_error_m > 0.0)) return 1.0;  // a perfect match: avoids K_p / 0
  // Eq. 1: w_s = K_p / e_psm + dtheta_odom, clamped to [0, 1].
  const double w_s = options.scan_gain_m / psm_error_m + std::abs(odometry_turn_rad);
  if (std::isnan(w_s)) return 0.0;  // an undefined turn: do not trust the blend
  return std::clamp(w_s, 0.0, 1.0);
}

FusedPrediction FuseOdometryAndPsm(const Pose2& odometry_motion, const PsmResult& psm,
                                   bool low_weight_sum, const FusedPredictionOptions& options) {
  if (!options.IsValid(nullptr)) {
    std::fprintf(stderr, "FuseOdometryAndPsm: invalid options\n");
    std::abort();
  }
  // The paper's condition 1, and a match that cannot be trusted at all.
  if (low_weight_sum || !psm.ok() || !std::isfinite(psm.error_m) || !psm.information.allFinite())
    return OdometryOnly(odometry_motion);
  return options.mode == FusedPredictionMode::kScalar
             ? FuseScalar(odometry_motion, psm, options)
             : FusePerDirection(odometry_motion, psm, options);
}

}  // namespace hslam::frontend
