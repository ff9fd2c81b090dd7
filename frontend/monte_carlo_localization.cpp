// Monte Carlo localization: Thrun, Burgard & Fox, Probabilistic Robotics (2005), MCL
// (Table 8.2) with Augmented_MCL's random particles (Table 8.3), as run by the MCL of
// Kesper et al. (TAROS 2015) on the odometry model and a likelihood field.
#include "frontend/monte_carlo_localization.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "core/log_replay.h"
#include "core/odometry_interpolation.h"
#include "core/random.h"
#include "core/resource_usage.h"
#include "mapping/map_image.h"

namespace hslam::frontend {
namespace {

constexpr double kNegativeInfinity = -std::numeric_limits<double>::infinity();
using mapping::kFreePixel;
using mapping::kOccupiedPixel;
using mapping::kUnknownPixel;

// The pose moved by Gaussian noise (metres, radians, 1 sigma).
Pose2 Jitter(const Pose2& pose, double sigma_xy_m, double sigma_yaw_rad, std::mt19937_64& rng) {
  std::normal_distribution<double> unit(0.0, 1.0);
  const double dx = sigma_xy_m * unit(rng);
  const double dy = sigma_xy_m * unit(rng);
  return Pose2(pose.x + dx, pose.y + dy, pose.yaw + sigma_yaw_rad * unit(rng));
}

// Number of beams LikelihoodField::LogLikelihood scores in `scan`.
int ScoredBeams(const LaserScan& scan, const mapping::LikelihoodFieldOptions& options) {
  const float max_range_m = static_cast<float>(options.max_range_m);
  int scored = 0;
  for (int i = 0; i < scan.size(); i += options.beam_stride)
    scored += scan.IsHit(i) && scan.ranges_m[i] <= max_range_m ? 1 : 0;
  return scored;
}

// *out = scan with every hit lengthened by extension_m and every other reading NaN, so
// that the lengthened hits stay hits (the maximum range grows with them) and max-range
// returns do not become hits. Reuses out's storage.
void ExtendHits(const LaserScan& scan, double extension_m, LaserScan* out) {
  out->time_s = scan.time_s;
  out->sensor_id = scan.sensor_id;
  out->angle_min_rad = scan.angle_min_rad;
  out->angle_increment_rad = scan.angle_increment_rad;
  out->range_min_m = scan.range_min_m;
  out->range_max_m = scan.range_max_m + extension_m;
  out->T_robot_laser = scan.T_robot_laser;
  out->ranges_m.resize(scan.ranges_m.size());
  const float extension = static_cast<float>(extension_m);
  for (int i = 0; i < scan.size(); ++i)
    out->ranges_m[i] =
        scan.IsHit(i) ? scan.ranges_m[i] + extension : std::numeric_limits<float>::quiet_NaN();
}

// The map reduced to its obstacle surface: occupied pixels with a free pixel among their
// 8 neighbours stay occupied, the inside of thick walls becomes unknown. In the field of a
// solid wall an endpoint pushed into the wall still scores as a hit, so the likelihood is
// flat ahead of the true pose and falls only behind it, and the posterior mean runs ahead
// of the robot (2.2 cm in the office world with perfect odometry, 0.2 cm on the surface);
// measured from the surface, an endpoint behind a face is as far off as one in front.
mapping::MapImage SurfaceMap(const mapping::MapImage& map) {
  const cv::Mat trinary = mapping::TrinaryImage(map);
  cv::Mat near_free;
  cv::dilate(trinary == kFreePixel, near_free, cv::Mat::ones(3, 3, CV_8UC1));
  mapping::MapImage surface = map;
  surface.image = trinary.clone();
  surface.image.setTo(kUnknownPixel, (trinary == kOccupiedPixel) & ~near_free);
  surface.mode = mapping::MapMode::kTrinary;
  surface.negate = false;
  surface.occupied_thresh = 0.65;
  surface.free_thresh = 0.196;
  return surface;
}

// `map`, after checking it and the options; aborts with the reason when either is bad.
const mapping::MapImage& CheckedMap(const mapping::MapImage& map,
                                    const MonteCarloLocalizationOptions& options) {
  std::string why;
  if (!options.IsValid(&why) || !MonteCarloLocalization::IsUsableMap(map, options, &why)) {
    std::fprintf(stderr, "MonteCarloLocalization: %s\n", why.c_str());
    std::abort();
  }
  return map;
}

}  // namespace

bool MonteCarloLocalization::IsUsableMap(const mapping::MapImage& map,
                                         const MonteCarloLocalizationOptions& options,
                                         std::string* why) {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (map.image.empty() || map.image.type() != CV_8UC1) return fail("map is empty or not 8-bit");
  if (!(map.resolution_m > 0.0 && std::isfinite(map.resolution_m)))
    return fail("map resolution must be positive");
  // The fields add a margin of max_distance_m around the image.
  const double max_distance_m =
      std::max(options.likelihood.max_distance_m, options.global_likelihood.max_distance_m);
  const std::int64_t margin =
      2 * (static_cast<std::int64_t>(std::ceil(max_distance_m / map.resolution_m)) + 1);
  if ((map.image.cols + margin) * (map.image.rows + margin) > mapping::LikelihoodField::kMaxCells)
    return fail("map is too large for a likelihood field");
  const cv::Mat trinary = mapping::TrinaryImage(map);
  if (cv::countNonZero(trinary == kOccupiedPixel) == 0) return fail("map has no occupied pixel");
  if (cv::countNonZero(trinary == kFreePixel) == 0) return fail("map has no free pixel");
  return true;
}

MonteCarloLocalization::MonteCarloLocalization(const mapping::MapImage& map,
                                               const MonteCarloLocalizationOptions& options)
    : MonteCarloLocalization(map, options, SurfaceMap(CheckedMap(map, options))) {}

MonteCarloLocalization::MonteCarloLocalization(const mapping::MapImage& map,
                                               const MonteCarloLocalizationOptions& options,
                                               const mapping::MapImage& surface)
    : options_(options),
      map_(map),
      field_(mapping::LikelihoodField::FromMapImage(surface, options.likelihood)),
      global_field_(mapping::LikelihoodField::FromMapImage(surface, options.global_likelihood)),
      motion_(options.motion),
      rng_(options.seed) {
  const cv::Mat trinary = mapping::TrinaryImage(map_);
  for (int row = 0; row < trinary.rows; ++row) {
    const std::uint8_t* pixels = trinary.ptr<std::uint8_t>(row);
    for (int col = 0; col < trinary.cols; ++col)
      if (pixels[col] == kFreePixel) free_pixels_.push_back(row * trinary.cols + col);
  }
}

void MonteCarloLocalization::ResetRun() {
  rng_.seed(options_.seed);
  stats_ = MonteCarloLocalizationStats{};
  has_scan_ = false;
  scan_index_ = -1;
  first_converged_scan_ = -1;
  first_converged_time_s_ = std::numeric_limits<double>::quiet_NaN();
  calibration_ = OdometryCalibration(options_.calibration);
  calibration_sample_started_ = false;
}

void MonteCarloLocalization::ResetCloud(int count, double resample_threshold, Cloud* cloud) {
  cloud->particles = std::make_unique<ParticleSet>(ParticleSetOptions{count, resample_threshold});
  cloud->particles->Initialize(Pose2(), 0.0);
  cloud->log_likelihood.assign(count, 0.0);
  cloud->global = cloud->converged = false;
  cloud->position_spread_m = cloud->heading_spread_rad = 0.0;
}

void MonteCarloLocalization::ResetTracking(int count) {
  ResetCloud(count, options_.resample_threshold, &cloud_);
  search_ = Cloud{};
  lost_streak_ = 0;
  likelihood_averages_started_ = false;
}

void MonteCarloLocalization::StartTracking(const Pose2& pose) {
  ResetRun();
  ResetTracking(options_.particles);
  for (int i = 0; i < cloud_.particles->size(); ++i)
    cloud_.particles->SetPose(
        i, Jitter(pose, options_.initial_sigma_xy_m, options_.initial_sigma_yaw_rad, rng_));
  cloud_.estimate = pose;
}

void MonteCarloLocalization::StartGlobal() {
  ResetRun();
  ResetTracking(options_.global_particles);
  SpreadGlobally(&cloud_);
  ComputeEstimate(&cloud_);
}

void MonteCarloLocalization::SpreadGlobally(Cloud* cloud) {
  ResetCloud(options_.global_particles, options_.resample_threshold, cloud);
  for (int i = 0; i < cloud->particles->size(); ++i) cloud->particles->SetPose(i, RandomFreePose());
  cloud->global = true;
}

Pose2 MonteCarloLocalization::RandomFreePose() {
  const std::int32_t pixel = free_pixels_[UniformIndex(rng_, free_pixels_.size())];
  const int cols = map_.image.cols;
  const double u = UniformUnit(rng_), v = UniformUnit(rng_);
  const Eigen::Vector2d p =
      mapping::PixelToWorld(map_, cv::Point2d(pixel % cols + u, pixel / cols + v));
  return Pose2(p.x(), p.y(), (2.0 * UniformUnit(rng_) - 1.0) * M_PI);
}

Pose2 MonteCarloLocalization::Process(const LaserScan& scan, const Pose2& raw_odometry) {
  if (cloud_.particles == nullptr) {
    std::fprintf(stderr, "MonteCarloLocalization: Process before StartTracking/StartGlobal\n");
    std::abort();
  }
  ++stats_.scans;
  ++scan_index_;
  const Pose2 odometry = calibration_.Correct(raw_odometry);
  if (!has_scan_) {
    has_scan_ = true;
    update_odometry_ = estimate_odometry_ = odometry;
    ++stats_.updates;
    if (MeasurementUpdate(scan, cloud_.estimate)) ObserveCalibration(raw_odometry);
    return cloud_.estimate;
  }
  // sample_motion_model_odometry (Table 5.6) on the motion since the last update: one
  // draw for the whole motion carries its full noise, where many small draws would add up
  // to less (the variances grow with the square of each step).
  const Pose2 motion = Between(update_odometry_, odometry);
  if (motion.Norm() >= options_.update_distance_m ||
      std::abs(motion.yaw) >= options_.update_angle_rad) {
    ++stats_.updates;
    for (Cloud* cloud : {&cloud_, &search_}) {
      if (cloud->particles == nullptr) continue;
      ParticleSet& set = *cloud->particles;
      for (int i = 0; i < set.size(); ++i) {
        Pose2 pose = motion_.SampleRelative(set.particle(i).pose, motion, rng_);
        if (cloud->global)
          pose = Jitter(pose, options_.global_roughening_xy_m, options_.global_roughening_yaw_rad,
                        rng_);
        set.SetPose(i, pose);
      }
    }
    update_odometry_ = odometry;
    if (MeasurementUpdate(scan, cloud_.estimate * Between(estimate_odometry_, odometry))) {
      estimate_odometry_ = odometry;
      ObserveCalibration(raw_odometry);
    }
  }
  return cloud_.estimate * Between(estimate_odometry_, odometry);
}

void MonteCarloLocalization::ObserveCalibration(const Pose2& raw_odometry) {
  // While a search runs the track may be wrong: it teaches the calibration nothing.
  if (!cloud_.converged || cloud_.global || searching()) {
    calibration_sample_started_ = false;
    return;
  }
  if (calibration_sample_started_) {
    const Pose2 raw_motion = Between(sample_raw_odometry_, raw_odometry);
    if (raw_motion.Norm() < options_.calibration_sample_m &&
        std::abs(raw_motion.yaw) < options_.calibration_sample_rad)
      return;
    calibration_.Observe(raw_motion, Between(sample_estimate_, cloud_.estimate), true);
    stats_.calibration_samples = calibration_.samples();
    stats_.calibration_outliers = calibration_.outliers();
    stats_.odometry_scale = calibration_.scale();
    stats_.odometry_turn_gain = calibration_.turn_gain();
    stats_.odometry_turn_per_metre = calibration_.turn_per_metre();
  }
  calibration_sample_started_ = true;
  sample_raw_odometry_ = raw_odometry;
  sample_estimate_ = cloud_.estimate;
}

double MonteCarloLocalization::Weigh(const mapping::LikelihoodField& field, const LaserScan& scan,
                                     int scored_beams, Cloud* cloud) const {
  const ParticleSet& set = *cloud->particles;
  double max_term = kNegativeInfinity;
  for (int i = 0; i < set.size(); ++i) {
    const double ll = field.LogLikelihood(scan, set.particle(i).pose);
    cloud->log_likelihood[i] = ll;
    max_term = std::max(max_term, set.particle(i).log_weight + ll);
  }
  if (!std::isfinite(max_term)) return std::numeric_limits<double>::quiet_NaN();
  double sum = 0.0;
  for (int i = 0; i < set.size(); ++i) {
    const double term = set.particle(i).log_weight + cloud->log_likelihood[i];
    if (std::isfinite(term)) sum += std::exp(term - max_term);
  }
  return (max_term + std::log(sum)) / scored_beams;
}

void MonteCarloLocalization::Absorb(double min_effective_fraction, Cloud* cloud) {
  ParticleSet& set = *cloud->particles;
  const double scale = TemperingScale(min_effective_fraction, *cloud);
  for (int i = 0; i < set.size(); ++i) {
    const double ll = cloud->log_likelihood[i];
    set.AddLogWeight(i, std::isfinite(ll) ? scale * ll : kNegativeInfinity);
  }
  if (set.Normalize().collapsed) {
    // No weight was a number: nothing says where the robot is, so widen the cloud and go
    // on with the prediction (SPEC §2.5); Normalize made the weights uniform.
    ++stats_.collapses;
    for (int i = 0; i < set.size(); ++i)
      set.SetPose(i, Jitter(set.particle(i).pose, options_.collapse_sigma_xy_m,
                            options_.collapse_sigma_yaw_rad, rng_));
  }
  ComputeEstimate(cloud);
  UpdateConvergence(cloud);
}

bool MonteCarloLocalization::MeasurementUpdate(const LaserScan& raw_scan, Pose2 predicted) {
  const mapping::LikelihoodField& field = cloud_.global ? global_field_ : field_;
  ExtendHits(raw_scan, options_.hit_extension_cells * map_.resolution_m, &extended_scan_);
  const LaserScan& scan = extended_scan_;
  const int scored = ScoredBeams(scan, field.options());
  if (scored < options_.min_scored_beams) {
    ++stats_.blank_scans;
    return false;
  }
  // Table 8.3's w_avg as the scan's predictive log-likelihood per beam, and w_slow +=
  // a_slow (w_avg - w_slow), w_fast likewise: on this scale a lost robot drops by several
  // units, a tracked one varies by a fraction of one, whatever the beam count.
  const double log_average = Weigh(field, scan, scored, &cloud_);
  if (std::isfinite(log_average)) {
    if (!likelihood_averages_started_) {
      log_likelihood_slow_ = log_likelihood_fast_ = log_average;
      likelihood_averages_started_ = true;
    } else {
      // A scan that looks lost does not pull the long-term average down: otherwise a
      // filter locked onto a wrong place that fits a little worse would, after a while,
      // take that fit for normal and never call itself lost.
      if (cloud_.global || log_average > log_likelihood_slow_ - options_.lost_log_likelihood_drop)
        log_likelihood_slow_ += options_.alpha_slow * (log_average - log_likelihood_slow_);
      log_likelihood_fast_ += options_.alpha_fast * (log_average - log_likelihood_fast_);
    }
  }
  // While tracking: the share of random particles, max(0, 1 - w_fast / w_slow), and how
  // long the robot has looked lost.
  double random_fraction = 0.0;
  if (!cloud_.global) {
    const double drop = log_likelihood_slow_ - log_likelihood_fast_;
    random_fraction = std::min(1.0 - std::exp(-std::max(drop, 0.0)), options_.max_random_fraction);
    if (random_fraction < options_.min_random_fraction) random_fraction = 0.0;
    lost_streak_ = drop > options_.lost_log_likelihood_drop ? lost_streak_ + 1 : 0;
    if (options_.lost_updates > 0 && lost_streak_ >= options_.lost_updates && !searching()) {
      ++stats_.relocalizations;
      SpreadGlobally(&search_);
      search_evidence_ = 0.0;
      search_updates_ = search_trial_updates_ = 0;
    }
    DiscardUnconvincingJump(predicted, scored);
  }

  Absorb(cloud_.global ? options_.global_min_effective_fraction : options_.min_effective_fraction,
         &cloud_);
  NoteConvergence(scan.time_s);

  ParticleSet& set = *cloud_.particles;
  if (cloud_.global && cloud_.converged) {
    // Converged under the wide model: track with the narrow one, whose per-beam
    // likelihoods are on another scale, so the slow and fast averages restart.
    cloud_.global = false;
    likelihood_averages_started_ = false;
    if (set.size() > options_.particles) {
      ShrinkToTrackingSize(&cloud_);
      return true;
    }
  }
  if (random_fraction > 0.0) {
    set.Resample(rng_);
    ++stats_.resamplings;
    InjectRandomParticles(random_fraction);
  } else if (set.ResampleIfNeeded(rng_)) {
    ++stats_.resamplings;
  }
  // A search only starts while tracking (the tracked cloud is never global then).
  if (searching()) UpdateSearch(scan, log_average);
  return true;
}

void MonteCarloLocalization::NoteConvergence(double time_s) {
  if (cloud_.converged && first_converged_scan_ < 0) {
    first_converged_scan_ = scan_index_;
    first_converged_time_s_ = time_s;
  }
}

void MonteCarloLocalization::UpdateSearch(const LaserScan& scan, double tracked_fit) {
  const mapping::LikelihoodField& field = search_.global ? global_field_ : field_;
  const int scored = ScoredBeams(scan, field.options());
  if (scored < options_.min_scored_beams) return;
  const double fit = Weigh(field, scan, scored, &search_);
  Absorb(search_.global ? options_.global_min_effective_fraction : options_.min_effective_fraction,
         &search_);
  ++search_updates_;
  if (search_.global) {
    if (search_.converged) {
      // Converged: from now on weighed by the tracking model, like the tracked cloud.
      search_.global = false;
      ShrinkToTrackingSize(&search_);
    } else if (search_updates_ >= options_.max_search_updates) {
      EndSearch();  // nothing found: a new search may start from where the track is then
    } else if (search_.particles->ResampleIfNeeded(rng_)) {
      ++stats_.resamplings;
    }
    return;
  }
  if (search_.particles->ResampleIfNeeded(rng_)) ++stats_.resamplings;
  const Pose2 offset = Between(cloud_.estimate, search_.estimate);
  // Weigh gives NaN only when every weight of a cloud is zero: nothing to compare then.
  if ((offset.Norm() <= options_.estimate_radius_m &&
       std::abs(offset.yaw) <= 0.5 * options_.converged_heading_rad) ||
      !std::isfinite(fit) || !std::isfinite(tracked_fit)) {
    EndSearch();  // found where the tracked cloud is, or nothing to compare
    return;
  }
  search_evidence_ += fit - tracked_fit;
  ++search_trial_updates_;
  if (search_evidence_ >= options_.switch_evidence &&
      fit >= log_likelihood_slow_ - options_.jump_max_drop) {
    ++stats_.search_switches;
    std::swap(cloud_, search_);
    NoteConvergence(scan.time_s);
    // A new place, a new fit: the averages restart, and no calibration sample spans the jump.
    likelihood_averages_started_ = false;
    calibration_sample_started_ = false;
    EndSearch();
  } else if (search_evidence_ <= -options_.switch_evidence ||
             search_trial_updates_ >= options_.max_trial_updates) {
    EndSearch();
  }
}

void MonteCarloLocalization::EndSearch() {
  search_ = Cloud{};
  lost_streak_ = 0;
}

void MonteCarloLocalization::DiscardUnconvincingJump(const Pose2& predicted, int scored_beams) {
  const ParticleSet& set = *cloud_.particles;
  const int n = set.size();
  int best = -1;
  double best_term = kNegativeInfinity;
  for (int i = 0; i < n; ++i) {
    const double term = set.particle(i).log_weight + cloud_.log_likelihood[i];
    if (term > best_term) {
      best_term = term;
      best = i;
    }
  }
  if (best < 0) return;
  const double radius2 = options_.jump_radius_m * options_.jump_radius_m;
  const auto far = [&](const Pose2& pose) {
    const double dx = pose.x - predicted.x, dy = pose.y - predicted.y;
    return dx * dx + dy * dy > radius2;
  };
  if (!far(set.particle(best).pose) ||
      cloud_.log_likelihood[best] / scored_beams >= log_likelihood_slow_ - options_.jump_max_drop)
    return;
  // Only while something near remains (a cloud spread wide by a blind stretch may have
  // every particle that far).
  bool near_remains = false;
  for (int i = 0; i < n && !near_remains; ++i)
    near_remains = !far(set.particle(i).pose) && std::isfinite(set.particle(i).log_weight);
  if (!near_remains) return;
  ++stats_.discarded_jumps;
  for (int i = 0; i < n; ++i)
    if (far(set.particle(i).pose)) cloud_.log_likelihood[i] = kNegativeInfinity;
}

double MonteCarloLocalization::EffectiveSampleSize(const Cloud& cloud, double scale) {
  // N_eff = (sum w)^2 / sum w^2 with w_i = exp(l_i + scale ll_i - max): shifting by the
  // maximum keeps both sums finite whatever the magnitudes. A dropped particle (ll -inf)
  // counts for nothing at any scale.
  const std::vector<Particle>& particles = cloud.particles->particles();
  const auto term = [&](std::size_t i) {
    const double ll = cloud.log_likelihood[i];
    return std::isfinite(ll) ? particles[i].log_weight + scale * ll : kNegativeInfinity;
  };
  double max_term = kNegativeInfinity;
  for (std::size_t i = 0; i < particles.size(); ++i) max_term = std::max(max_term, term(i));
  if (!std::isfinite(max_term)) return 0.0;
  double sum = 0.0, sum_squares = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const double t = term(i) - max_term;
    if (!std::isfinite(t)) continue;
    const double w = std::exp(t);
    sum += w;
    sum_squares += w * w;
  }
  return sum * sum / sum_squares;
}

double MonteCarloLocalization::TemperingScale(double min_effective_fraction, const Cloud& cloud) {
  const double full = options_.log_likelihood_scale;
  const double target = min_effective_fraction * EffectiveSampleSize(cloud, 0.0);
  if (!(target > 0.0) || EffectiveSampleSize(cloud, full) >= target) return full;
  ++stats_.tempered_updates;
  // N_eff falls as the exponent grows (the weights spread apart): bisect for the largest
  // exponent that keeps the target, to 1/1024 of the full one.
  double low = 0.0, high = full;
  for (int step = 0; step < 10; ++step) {
    const double mid = 0.5 * (low + high);
    (EffectiveSampleSize(cloud, mid) >= target ? low : high) = mid;
  }
  return low;
}

void MonteCarloLocalization::ComputeEstimate(Cloud* cloud) const {
  const ParticleSet& set = *cloud->particles;
  const Pose2 best = set.particle(set.BestIndex()).pose;
  const double radius2 = options_.estimate_radius_m * options_.estimate_radius_m;
  double sum_w = 0.0, sum_dx = 0.0, sum_dy = 0.0, sum_cos = 0.0, sum_sin = 0.0;
  for (const Particle& p : set.particles()) {
    const double dx = p.pose.x - best.x, dy = p.pose.y - best.y;
    if (dx * dx + dy * dy > radius2 || !std::isfinite(p.log_weight)) continue;
    const double w = std::exp(p.log_weight);
    sum_w += w;
    sum_dx += w * dx;
    sum_dy += w * dy;
    sum_cos += w * std::cos(p.pose.yaw);
    sum_sin += w * std::sin(p.pose.yaw);
  }
  // The best particle is always in the window, but its weight may underflow.
  cloud->estimate = sum_w > 0.0 ? Pose2(best.x + sum_dx / sum_w, best.y + sum_dy / sum_w,
                                        std::atan2(sum_sin, sum_cos))
                                : best;
}

void MonteCarloLocalization::UpdateConvergence(Cloud* cloud) const {
  const ParticleSet& set = *cloud->particles;
  // Offsets from one particle keep the sums well conditioned far from the origin.
  const Pose2 reference = set.particle(0).pose;
  double sum_w = 0.0, sum_dx = 0.0, sum_dy = 0.0, sum_cos = 0.0, sum_sin = 0.0;
  for (const Particle& p : set.particles()) {
    if (!std::isfinite(p.log_weight)) continue;
    const double w = std::exp(p.log_weight);
    sum_w += w;
    sum_dx += w * (p.pose.x - reference.x);
    sum_dy += w * (p.pose.y - reference.y);
    sum_cos += w * std::cos(p.pose.yaw);
    sum_sin += w * std::sin(p.pose.yaw);
  }
  if (!(sum_w > 0.0)) {
    cloud->converged = false;
    return;
  }
  const double mean_dx = sum_dx / sum_w, mean_dy = sum_dy / sum_w;
  double variance = 0.0;
  for (const Particle& p : set.particles()) {
    if (!std::isfinite(p.log_weight)) continue;
    const double dx = p.pose.x - reference.x - mean_dx, dy = p.pose.y - reference.y - mean_dy;
    variance += std::exp(p.log_weight) * (dx * dx + dy * dy);
  }
  cloud->position_spread_m = 2.0 * std::sqrt(variance / sum_w);
  // Circular standard deviation sqrt(-2 ln R), R the mean resultant length.
  const double resultant = std::hypot(sum_cos, sum_sin) / sum_w;
  cloud->heading_spread_rad = 2.0 * std::sqrt(-2.0 * std::log(std::clamp(resultant, 1e-300, 1.0)));
  cloud->converged = cloud->position_spread_m < options_.converged_radius_m &&
                     cloud->heading_spread_rad < options_.converged_heading_rad;
}

void MonteCarloLocalization::InjectRandomParticles(double fraction) {
  // After a resampling the particles are in cumulative-weight order: random slots keep
  // the injection from always replacing the same hypotheses.
  ParticleSet& set = *cloud_.particles;
  const int count = static_cast<int>(std::lround(fraction * set.size()));
  for (int k = 0; k < count; ++k)
    set.SetPose(static_cast<int>(UniformIndex(rng_, set.size())), RandomFreePose());
  ++stats_.injections;
  stats_.random_particles += count;
}

void MonteCarloLocalization::ShrinkToTrackingSize(Cloud* cloud) {
  // Low-variance resampling of the large set, then every (N / M)-th copy: the same picks
  // as the low-variance resampler with M evenly spaced pointers.
  ParticleSet& large = *cloud->particles;
  large.Resample(rng_);
  ++stats_.resamplings;
  const std::int64_t n = large.size(), m = options_.particles;
  auto small = std::make_unique<ParticleSet>(
      ParticleSetOptions{options_.particles, options_.resample_threshold});
  small->Initialize(Pose2(), 0.0);
  for (std::int64_t j = 0; j < m; ++j)
    small->SetPose(static_cast<int>(j), large.particle(static_cast<int>(j * n / m)).pose);
  cloud->particles = std::move(small);
  cloud->log_likelihood.assign(options_.particles, 0.0);
}

Status RunMonteCarloLocalization(const LogSource& log, MonteCarloLocalization* localizer,
                                 const LaserOdometryOptions* laser_odometry,
                                 const RunControls& controls, Trajectory* trajectory) {
  trajectory->clear();
  const bool wheels = laser_odometry == nullptr || laser_odometry->use_odometry;
  if (wheels && log.counts().odometry == 0) return Status::Ok();
  // The replay's sink: each scan's motion (wheel odometry or the laser track), then the
  // localizer.
  struct Sink {
    MonteCarloLocalization* localizer;
    std::optional<LaserOdometry> track;
    bool wheels;
    StreamOdometry wheel;
    Trajectory trajectory;
    void AddOdometry(const OdometryReading& reading) {
      if (wheels) wheel.Add(reading);
    }
    void AddImu(const ImuReading&) {}
    Status AddScan(const LaserScan& scan) {
      std::optional<Pose2> odometry;
      if (wheels) odometry = wheel.At(scan);
      const Pose2 motion = track ? track->Process(scan, odometry) : odometry.value_or(Pose2());
      trajectory.push_back({scan.time_s, localizer->Process(scan, motion)});
      return Status::Ok();
    }
  } sink{localizer, std::nullopt, wheels, {}, {}};
  if (laser_odometry != nullptr) sink.track.emplace(*laser_odometry);
  sink.trajectory.reserve(log.counts().front_scans);
  const Status status = ReplayLog(log, controls, sink);
  *trajectory = std::move(sink.trajectory);
  return status;
}

}  // namespace hslam::frontend
