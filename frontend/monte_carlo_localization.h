#ifndef HSLAM_FRONTEND_MONTE_CARLO_LOCALIZATION_H_
#define HSLAM_FRONTEND_MONTE_CARLO_LOCALIZATION_H_

#include <cstdint>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "core/trajectory_io.h"
#include "frontend/laser_odometry.h"
#include "frontend/monte_carlo_localization_options.h"
#include "frontend/motion_model.h"
#include "frontend/odometry_calibration.h"
#include "frontend/particle_set.h"
#include "mapping/likelihood_field.h"
#include "mapping/map_io.h"

// Monte Carlo localization in a known map (SPEC §2.7): the particle filter of the "generic
// SLAM, IMU + laser, no kinematic model" paper (Kesper et al., TAROS 2015) run on a saved
// map, with the odometry motion model (Thrun, Burgard & Fox, Probabilistic Robotics,
// Table 5.6) as p(x_t | u_t, x_t-1) and the likelihood field (Table 6.3) as p(z_t | x_t).
// Random particles follow Augmented_MCL (Table 8.3); when the robot looks lost a global
// search runs beside the tracked cloud and takes over only once it fits clearly better.

namespace hslam::frontend {

// Counters of a localization run.
struct MonteCarloLocalizationStats {
  int scans = 0;
  // Filter updates (motion sampled; the scan weighed unless blank).
  int updates = 0;
  // Updates whose scan had fewer than min_scored_beams scored beams.
  int blank_scans = 0;
  int resamplings = 0;
  // Updates that injected random particles, and how many particles in all.
  int injections = 0;
  long long random_particles = 0;
  // Updates whose tempering exponent was lowered below log_likelihood_scale.
  int tempered_updates = 0;
  // Updates whose weights had all collapsed.
  int collapses = 0;
  // Updates whose far-off heaviest particles were dropped (DiscardUnconvincingJump).
  int discarded_jumps = 0;
  // Searches started because the robot looked lost, and those that took over.
  int relocalizations = 0;
  int search_switches = 0;
  // The odometry calibration: samples used and rejected, and its final estimate.
  int calibration_samples = 0;
  int calibration_outliers = 0;
  double odometry_scale = 1.0;
  double odometry_turn_gain = 1.0;
  double odometry_turn_per_metre = 0.0;
};

// Monte Carlo localization of a robot in a fixed map from laser scans and odometry:
// tracking from a given pose, or global localization from a uniform spread, with a report
// of when the particle cloud converged. Not thread-safe; deterministic for given options,
// map and inputs.
class MonteCarloLocalization {
 public:
  // Builds the likelihood fields of `map` and the list of its free pixels; keeps a shallow
  // copy of the map. The options must be valid and the map usable (IsUsableMap); otherwise
  // the constructor aborts with the reason.
  MonteCarloLocalization(const mapping::MapImage& map,
                         const MonteCarloLocalizationOptions& options);
  MonteCarloLocalization(const MonteCarloLocalization&) = delete;
  MonteCarloLocalization& operator=(const MonteCarloLocalization&) = delete;

  // True when `map` can be localized in with `options`: a non-empty 8-bit image with a
  // positive resolution, occupied and free pixels, whose fields fit
  // LikelihoodField::kMaxCells; otherwise false with the reason.
  static bool IsUsableMap(const mapping::MapImage& map,
                          const MonteCarloLocalizationOptions& options, std::string* why);

  // Starts a run (counters, convergence and the random generator reset): tracking with
  // options.particles particles, Gaussian around `pose` ...
  void StartTracking(const Pose2& pose);
  // ... or global localization with options.global_particles particles uniform over the
  // free pixels, headings uniform, weighed with options.global_likelihood until they
  // converge.
  void StartGlobal();

  // Processes one scan with the (raw) odometry pose at its time and returns the robot's
  // pose estimate at that time (in the map's world frame). The odometry is calibrated
  // first (options.calibration). The first scan of a run weighs the particles without
  // moving them. Calling it before a Start call aborts.
  Pose2 Process(const LaserScan& scan, const Pose2& raw_odometry);

  // Whether the tracked cloud was within the convergence thresholds at the last weighed
  // update.
  bool converged() const { return cloud_.converged; }
  // Whether a global localization (a global start) is under way.
  bool global_phase() const { return cloud_.global; }
  // Whether a search for a lost robot runs beside the tracked cloud.
  bool searching() const { return search_.particles != nullptr; }
  // Whether the run ever converged, and the scan index (counted from the run's first scan)
  // and time when it first did (-1 and NaN before that).
  bool ever_converged() const { return first_converged_scan_ >= 0; }
  int first_converged_scan() const { return first_converged_scan_; }
  double first_converged_time_s() const { return first_converged_time_s_; }
  // Spread of the tracked cloud at the last weighed update (see the options).
  double position_spread_m() const { return cloud_.position_spread_m; }
  double heading_spread_rad() const { return cloud_.heading_spread_rad; }

  const MonteCarloLocalizationOptions& options() const { return options_; }
  const MonteCarloLocalizationStats& stats() const { return stats_; }
  // The tracked particle set; null before a Start call.
  const ParticleSet* particles() const { return cloud_.particles.get(); }

 private:
  // A particle cloud and what is known of it at the last weighed update.
  struct Cloud {
    std::unique_ptr<ParticleSet> particles;
    // The scan log-likelihood of each particle at the current update (storage reused).
    std::vector<double> log_likelihood;
    // Weighed with the wide global model and roughened, until it converges.
    bool global = false;
    bool converged = false;
    double position_spread_m = 0.0;
    double heading_spread_rad = 0.0;
    Pose2 estimate;
  };

  // `surface` is the map reduced to its obstacle surface (see the .cpp).
  MonteCarloLocalization(const mapping::MapImage& map, const MonteCarloLocalizationOptions& options,
                         const mapping::MapImage& surface);
  // Clears the counters and convergence of a run and reseeds the generator.
  void ResetRun();
  // A fresh cloud of `count` particles at the origin, and fresh tracking state.
  void ResetTracking(int count);
  static void ResetCloud(int count, double resample_threshold, Cloud* cloud);
  // Puts options.global_particles particles of `cloud` uniformly over the free pixels.
  void SpreadGlobally(Cloud* cloud);
  Pose2 RandomFreePose();
  // Weighs the clouds by the scan, then resamples, injects random particles, starts or
  // settles a search. Returns whether the estimate was recomputed (false for a blank scan:
  // the last estimate then goes on with odometry). `predicted` is the last estimate moved
  // by odometry.
  bool MeasurementUpdate(const LaserScan& scan, Pose2 predicted);
  // Fills cloud->log_likelihood from `scan` (hits extended) and returns the scan's
  // predictive log-likelihood per beam, log(sum_i w_i p(z | x_i)) / scored_beams (NaN
  // when no particle scores a number).
  double Weigh(const mapping::LikelihoodField& field, const LaserScan& scan, int scored_beams,
               Cloud* cloud) const;
  // Adds the tempered log-likelihoods to the weights (see min_effective_fraction),
  // normalises (jittering a collapsed cloud), and updates the estimate and convergence.
  void Absorb(double min_effective_fraction, Cloud* cloud);
  // While tracking: when the heaviest particle lies farther than options.jump_radius_m
  // from `predicted` yet fits the scan worse than options.jump_max_drop per beam below the
  // long-term average, every particle that far is dropped (its scan log-likelihood set to
  // -inf: weight zero until a resampling replaces it), unless none near would remain.
  void DiscardUnconvincingJump(const Pose2& predicted, int scored_beams);
  // One update of the search beside the tracked cloud, whose per-beam fit under the
  // tracking model was `tracked_fit` (see switch_evidence).
  void UpdateSearch(const LaserScan& scan, double tracked_fit);
  // Records the run's first convergence of the tracked cloud, at this scan.
  void NoteConvergence(double time_s);
  // Ends the search; the tracked cloud's lost count starts again.
  void EndSearch();
  // N_eff of the cloud's weights after adding scale x its log-likelihoods (not applied).
  static double EffectiveSampleSize(const Cloud& cloud, double scale);
  // The tempering exponent of this update.
  double TemperingScale(double min_effective_fraction, const Cloud& cloud);
  // cloud->estimate from its current (normalised) weights.
  void ComputeEstimate(Cloud* cloud) const;
  // Spread and convergence of the cloud from its current weights.
  void UpdateConvergence(Cloud* cloud) const;
  // Replaces a share of the tracked particles by random ones (right after a resampling).
  void InjectRandomParticles(double fraction);
  // Low-variance resampling of the cloud down to options.particles.
  void ShrinkToTrackingSize(Cloud* cloud);
  // After an update that recomputed the estimate: a calibration sample once the raw
  // odometry moved far enough while converged (a sample restarts whenever it is not).
  void ObserveCalibration(const Pose2& raw_odometry);

  const MonteCarloLocalizationOptions options_;
  const mapping::MapImage map_;
  const mapping::LikelihoodField field_;
  const mapping::LikelihoodField global_field_;
  const OdometryMotionModel motion_;
  // Free pixels of the map, as row * cols + col.
  std::vector<std::int32_t> free_pixels_;
  std::mt19937_64 rng_;
  // The tracked cloud, which gives the estimate, and the search for a lost robot (no
  // particles when none runs).
  Cloud cloud_;
  Cloud search_;
  // The search's updates; once it converged, its per-beam fit minus the tracked cloud's,
  // summed, and the updates since.
  int search_updates_ = 0;
  double search_evidence_ = 0.0;
  int search_trial_updates_ = 0;
  // The scan being scored, hits lengthened (storage reused: no allocation per update).
  LaserScan extended_scan_;

  bool has_scan_ = false;
  int scan_index_ = -1;
  Pose2 update_odometry_;    // odometry at the last update
  Pose2 estimate_odometry_;  // the odometry at the last weighed update (cloud_.estimate's)
  int lost_streak_ = 0;
  bool likelihood_averages_started_ = false;
  double log_likelihood_slow_ = 0.0;
  double log_likelihood_fast_ = 0.0;
  int first_converged_scan_ = -1;
  double first_converged_time_s_ = std::numeric_limits<double>::quiet_NaN();
  MonteCarloLocalizationStats stats_;
  OdometryCalibration calibration_;
  bool calibration_sample_started_ = false;
  Pose2 sample_raw_odometry_;  // raw odometry and estimate at the sample's start
  Pose2 sample_estimate_;
};

// Localizes every front-laser scan of `log` with `localizer` (already started), in one
// pass over the log's messages, as `controls` say: the motion of each scan is the wheel
// odometry at it, or, with `laser_odometry`, the laser-odometry track (seeded by the wheel
// odometry when its use_odometry is set; its time counts as the scan's). One pose per
// scan, at its time, in *trajectory: empty when the motion needs odometry the log lacks.
// Errors are the log reader's.
Status RunMonteCarloLocalization(const LogSource& log, MonteCarloLocalization* localizer,
                                 const LaserOdometryOptions* laser_odometry,
                                 const RunControls& controls, Trajectory* trajectory);
inline Trajectory RunMonteCarloLocalization(const SensorLog& log, MonteCarloLocalization* localizer,
                                            const LaserOdometryOptions* laser_odometry = nullptr,
                                            const RunControls& controls = {}) {
  Trajectory trajectory;
  RunMonteCarloLocalization(LoadedLogSource(log), localizer, laser_odometry, controls, &trajectory);
  return trajectory;
}

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_MONTE_CARLO_LOCALIZATION_H_
