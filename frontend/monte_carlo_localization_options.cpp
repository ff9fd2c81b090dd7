#include "frontend/monte_carlo_localization_options.h"

namespace hslam::frontend {
namespace {

bool InRange(double value, double low, double high) { return value >= low && value <= high; }

}  // namespace

OdometryMotionModelOptions MonteCarloLocalizationOptions::DefaultMotionOptions() {
  OdometryMotionModelOptions motion;
  motion.alpha1 = 0.05;  // 22 % sigma on each turn
  motion.alpha2 = 0.05;  // 0.022 rad on each of rot1, rot2 per 0.1 m update
  motion.alpha3 = 0.02;  // 14 % sigma on each distance
  motion.alpha4 = 1e-3;  // 3 cm per radian turned
  return motion;
}

mapping::LikelihoodFieldOptions MonteCarloLocalizationOptions::DefaultLikelihoodOptions() {
  mapping::LikelihoodFieldOptions likelihood;
  likelihood.sigma_hit_m = 0.05;
  likelihood.beam_stride = 4;
  return likelihood;
}

mapping::LikelihoodFieldOptions MonteCarloLocalizationOptions::DefaultGlobalLikelihoodOptions() {
  mapping::LikelihoodFieldOptions likelihood;
  likelihood.sigma_hit_m = 0.25;
  likelihood.max_distance_m = 2.0;
  likelihood.beam_stride = 4;
  return likelihood;
}

bool MonteCarloLocalizationOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = "monte carlo localization: " + reason;
    return false;
  };
  if (!(particles >= 1 && particles <= 1000000) ||
      !(global_particles >= 1 && global_particles <= 1000000))
    return fail("particles and global_particles must be in [1, 1000000]");
  if (!InRange(update_distance_m, 0.0, 100.0) || !InRange(update_angle_rad, 0.0, 2.0 * M_PI))
    return fail("update_distance_m and update_angle_rad must be in [0, 100] m / [0, 2 pi]");
  if (!InRange(initial_sigma_xy_m, 0.0, 100.0) || !InRange(initial_sigma_yaw_rad, 0.0, 10.0))
    return fail("initial sigmas must be in [0, 100] m / [0, 10] rad");
  if (!InRange(resample_threshold, 0.0, 1.0)) return fail("resample_threshold must be in [0, 1]");
  if (!(log_likelihood_scale > 0.0 && log_likelihood_scale <= 100.0))
    return fail("log_likelihood_scale must be in (0, 100]");
  if (!InRange(min_effective_fraction, 0.0, 1.0) ||
      !InRange(global_min_effective_fraction, 0.0, 1.0))
    return fail("effective fractions must be in [0, 1]");
  if (!InRange(hit_extension_cells, 0.0, 10.0))
    return fail("hit_extension_cells must be in [0, 10]");
  if (!(min_scored_beams >= 1)) return fail("min_scored_beams must be at least 1");
  if (!InRange(alpha_slow, 0.0, 1.0) || !InRange(alpha_fast, 0.0, 1.0) ||
      !(alpha_slow <= alpha_fast))
    return fail("need 0 <= alpha_slow <= alpha_fast <= 1");
  if (!InRange(min_random_fraction, 0.0, 1.0) || !InRange(max_random_fraction, 0.0, 1.0))
    return fail("random fractions must be in [0, 1]");
  if (!(lost_updates >= 0) || !(lost_log_likelihood_drop > 0.0))
    return fail("lost_updates must be >= 0 and lost_log_likelihood_drop positive");
  if (!(jump_radius_m > 0.0) || !(jump_max_drop >= 0.0))
    return fail("jump_radius_m must be positive and jump_max_drop >= 0");
  if (!(switch_evidence > 0.0) || !(max_trial_updates >= 1) || !(max_search_updates >= 1))
    return fail("switch_evidence must be positive, max_trial_updates and max_search_updates >= 1");
  if (!InRange(collapse_sigma_xy_m, 0.0, 100.0) || !InRange(collapse_sigma_yaw_rad, 0.0, 10.0) ||
      !InRange(global_roughening_xy_m, 0.0, 100.0) ||
      !InRange(global_roughening_yaw_rad, 0.0, 10.0))
    return fail("collapse and roughening sigmas must be in [0, 100] m / [0, 10] rad");
  if (!(converged_radius_m > 0.0) || !(converged_heading_rad > 0.0))
    return fail("convergence thresholds must be positive");
  if (!(estimate_radius_m > 0.0)) return fail("estimate_radius_m must be positive");
  if (!(calibration_sample_m > 0.0) || !(calibration_sample_rad > 0.0))
    return fail("calibration_sample_m and calibration_sample_rad must be positive");
  return calibration.IsValid(why) && motion.IsValid(why) && likelihood.IsValid(why) &&
         global_likelihood.IsValid(why);
}

}  // namespace hslam::frontend
