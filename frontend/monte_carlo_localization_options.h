#ifndef HSLAM_FRONTEND_MONTE_CARLO_LOCALIZATION_OPTIONS_H_
#define HSLAM_FRONTEND_MONTE_CARLO_LOCALIZATION_OPTIONS_H_

#include <cmath>
#include <cstdint>
#include <string>

#include "frontend/motion_model.h"
#include "frontend/odometry_calibration.h"
#include "mapping/likelihood_field.h"

namespace hslam::frontend {

// The settings of MonteCarloLocalization (monte_carlo_localization.h); the numbers quoted
// were measured on the simulated office world (+10 % left-wheel error) in its own map.
struct MonteCarloLocalizationOptions {
  // Particles while tracking: from 100 to 500 all track the office world with a ~1 cm
  // mean error; 200 cost ~0.2 ms per update.
  int particles = 200;
  // Particles of a global localization, uniform over the map's free pixels; the set
  // shrinks to `particles` once it has converged. 20000 is one per 0.04 m² of the 30 m x
  // 20 m office: from 60 starts tried there (10 places x 6 seeds) all converged to the true
  // pose, where 5000 converged to a look-alike place first in 3 of 30.
  int global_particles = 20000;
  // The filter updates (sample motion, weigh, resample) once odometry has moved this far
  // (metres) or turned this much (radians) since the last update; in between, each scan's
  // pose is the last estimate advanced by odometry. Successive scans of one place are not
  // independent evidence, and fewer updates cost less.
  double update_distance_m = 0.1;
  double update_angle_rad = 0.05;
  // Tracking start: Gaussian spread around the given pose (metres, radians, 1 sigma).
  double initial_sigma_xy_m = 0.2;
  double initial_sigma_yaw_rad = 0.1;
  // Resample when N_eff < resample_threshold * N (design §6: N/2).
  double resample_threshold = 0.5;
  // A scan's summed log-likelihood enters the weights multiplied by at most this (a
  // tempering exponent on p(z | x)) ...
  double log_likelihood_scale = 1.0;
  // ... and by less where needed to keep N_eff >= min_effective_fraction x its value
  // before the scan (adaptive tempering, as in annealed particle filters): neighbouring
  // beams are not independent, so a scan's product of beam likelihoods is far sharper than
  // its evidence, and one scan must not wipe out all but a handful of particles.
  double min_effective_fraction = 0.1;
  // Every hit is lengthened by this share of the map's pixel size before it is scored.
  // The field measures distances to obstacle pixel centres, but a beam ends on the
  // obstacle's face, which in a drawn map (the simulator's world, a floor plan) is the
  // pixel's edge: unextended, the likelihood peaks 4.5 cm ahead of the true pose in the
  // office world. In maps built from scans the face lies inside the hit pixels: on one
  // built from the simulated office's true poses the mean error is 2.5 cm with 0 and
  // 5.2 cm with 0.5; yet on the Intel log's FastSLAM map 0.5 tracks steadily (relation error
  // 0.037 m, no relocalization) where 0 loses the robot (2 to 6 relocalizations, 0.056 to
  // 0.075 m whatever the lost-robot thresholds), so 0.5 is the default for both.
  double hit_extension_cells = 0.5;
  // Scans with fewer scored beams than this (blank, all max-range) do not weigh the
  // particles; they only move them, and the cloud spreads with the motion noise.
  int min_scored_beams = 10;
  // Augmented_MCL on the per-beam scan log-likelihood: a slow and a fast exponential
  // average (per update); random particles replace a share max(0, 1 - exp(l_fast -
  // l_slow)) of the set, capped at max_random_fraction, once that share exceeds
  // min_random_fraction (small dips are noise, not a lost robot).
  double alpha_slow = 0.01;
  double alpha_fast = 0.3;
  double min_random_fraction = 0.1;
  double max_random_fraction = 0.2;
  // Lost robot (kidnapped, or tracking lost after a long blind stretch): after this many
  // consecutive weighed updates whose l_fast lies more than lost_log_likelihood_drop below
  // l_slow, a global search starts (0: never) beside the tracked cloud, which goes on and
  // gives the estimate. Random particles alone rarely fall close enough to the robot for
  // the narrow tracking model to notice them.
  int lost_updates = 10;
  double lost_log_likelihood_drop = 1.5;
  // Once the search has converged somewhere else than the tracked cloud (more than
  // estimate_radius_m or half of converged_heading_rad away) both clouds are weighed by the
  // tracking model; the search takes over when its per-beam scan log-likelihood has
  // exceeded the tracked cloud's by switch_evidence in sum over the updates since and it
  // fits within jump_max_drop of the long-term average l_slow (as a robot normally fits
  // there; a look-alike seldom does), and is
  // dropped when it has fallen as far behind, after max_trial_updates, or when it converged
  // where the tracked cloud is; one that has not converged after max_search_updates ends
  // too (a search in ACES's featureless corridors took 42 s), and the next may start
  // from where the track is then. A robot that only looks lost (people, moved furniture, a
  // stretch the map got wrong: fr079 at 1452-1500 s fits 2-3 per beam below normal at the
  // right place) keeps its track, while a look-alike the search found first soon fits
  // worse; a kidnapped robot fits several per beam worse than its new place and switches
  // within a few updates. An infinite switch_evidence never switches.
  double switch_evidence = 5.0;
  int max_trial_updates = 100;
  int max_search_updates = 500;
  // While tracking, a heaviest particle farther than jump_radius_m from the estimate moved
  // by odometry (a random particle on a look-alike place) may take over only if it fits the
  // scan within jump_max_drop per beam of the long-term average l_slow; otherwise the far
  // particles are dropped (weight zero until a resampling replaces them). An infinite
  // jump_max_drop turns this off.
  double jump_radius_m = 1.0;
  double jump_max_drop = 0.5;
  // When every weight collapses (NaN scores), every particle is jittered by this spread
  // (metres, radians, 1 sigma) and the weights restart uniform.
  double collapse_sigma_xy_m = 0.3;
  double collapse_sigma_yaw_rad = 0.2;
  // Converged: the weighted cloud's 2-sigma position radius, 2 sqrt(var x + var y), and
  // its 2-sigma circular heading spread, 2 sqrt(-2 ln R), are below these.
  double converged_radius_m = 0.5;
  double converged_heading_rad = 10.0 * M_PI / 180.0;
  // The estimate is the weighted mean of the particles within this distance of the
  // heaviest one (circular mean for the heading), taken before resampling: smooth like a
  // mean, and never the midpoint of two far-apart hypotheses, as the mean of the whole
  // cloud would be before convergence; the best particle alone jumps by the cloud's width
  // from update to update.
  double estimate_radius_m = 0.5;
  // Motion noise, wider than the model's defaults: a +10 % left-wheel error turns the
  // heading by 0.25 rad per metre driven, which the rotation noise must cover.
  OdometryMotionModelOptions motion = DefaultMotionOptions();
  // The measurement model while tracking; only every beam_stride-th beam is scored.
  mapping::LikelihoodFieldOptions likelihood = DefaultLikelihoodOptions();
  // The measurement model of a global localization until it converges: a wide Gaussian
  // (0.25 m), so that a particle drawn decimetres from the robot already scores well; the
  // narrow tracking model is flat beyond ~0.2 m and lets a look-alike place win.
  mapping::LikelihoodFieldOptions global_likelihood = DefaultGlobalLikelihoodOptions();
  // During a global localization N_eff may fall at most to this share per update, and
  // every particle is jittered by this much per update (roughening, Gordon et al. 1993):
  // evidence comes in slowly while each hypothesis explores its neighbourhood, so the true
  // pose is not outbid by a look-alike (the office corridor seen from its other end) whose
  // first particle happened to sit closer.
  double global_min_effective_fraction = 0.5;
  double global_roughening_xy_m = 0.1;
  double global_roughening_yaw_rad = 0.05;
  // Online calibration of the wheel odometry (scale, turn gain, turn per metre) against the
  // filter's own estimate while it is converged: each sample spans calibration_sample_m of
  // odometry travel or calibration_sample_rad of turn. The laser odometry of the mapping
  // methods calibrates the same way against its matches; a localized robot has the map.
  OdometryCalibrationOptions calibration;
  double calibration_sample_m = 0.5;
  double calibration_sample_rad = 0.35;
  // Seed of the filter's one random generator (std::mt19937_64).
  std::uint64_t seed = 1;

  static OdometryMotionModelOptions DefaultMotionOptions();
  static mapping::LikelihoodFieldOptions DefaultLikelihoodOptions();
  static mapping::LikelihoodFieldOptions DefaultGlobalLikelihoodOptions();
  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_MONTE_CARLO_LOCALIZATION_OPTIONS_H_
