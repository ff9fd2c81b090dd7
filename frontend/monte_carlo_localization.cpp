// Monte Carlo localization: Thrun, Burgard & Fox, Probabilistic Robotics (2005), MCL
// (Table 8.2) with Augmented_MCL's random particles (Table 8.3), as run by the MCL of
// Kesper et al. (TAROS 2015) on the odometry model and a likelihood field.
#include "frontend/monte_carlo_localization.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

#include "core/odometry_interpolation.h"
#include "core/resource_usage.h"
#include "mapping/map_image.h"

namespace hslam::frontend {
namespace {

constexpr double kNegativeInfinity = -std::numeric_limits<double>::infinity();
// 2^-53: the top 53 bits of a 64-bit draw map onto [0, 1) exactly, the same on every
// standard library (std::uniform_real_distribution is implementation-defined).
constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
// TrinaryImage values.
constexpr std::uint8_t kOccupiedPixel = 0;
constexpr std::uint8_t kUnknownPixel = 205;
constexpr std::uint8_t kFreePixel = 254;

double UniformUnit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * kTwoToMinus53;
}

// A uniform index in [0, n), n >= 1.
std::size_t UniformIndex(std::mt19937_64& rng, std::size_t n) {
  return std::min(n - 1, static_cast<std::size_t>(UniformUnit(rng) * static_cast<double>(n)));
}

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
  position_spread_m_ = heading_spread_rad_ = 0.0;
  calibration_ = OdometryCalibration(options_.calibration);
  calibration_sample_started_ = false;
}

void MonteCarloLocalization::ResetParticles(int count) {
  particles_ =
      std::make_unique<ParticleSet>(ParticleSetOptions{count, options_.resample_threshold});
  particles_->Initialize(Pose2(), 0.0);
  scratch_log_likelihood_.assign(count, 0.0);
  global_phase_ = false;
  lost_streak_ = 0;
  likelihood_averages_started_ = false;
  converged_ = false;
}

void MonteCarloLocalization::StartTracking(const Pose2& pose) {
  ResetRun();
  ResetParticles(options_.particles);
  for (int i = 0; i < particles_->size(); ++i)
    particles_->SetPose(
        i, Jitter(pose, options_.initial_sigma_xy_m, options_.initial_sigma_yaw_rad, rng_));
  estimate_ = pose;
}

void MonteCarloLocalization::StartGlobal() {
  ResetRun();
  SpreadGlobally();
  ComputeEstimate();
}

void MonteCarloLocalization::SpreadGlobally() {
  ResetParticles(options_.global_particles);
  for (int i = 0; i < particles_->size(); ++i) particles_->SetPose(i, RandomFreePose());
  global_phase_ = true;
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
  if (particles_ == nullptr) {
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
    if (MeasurementUpdate(scan)) ObserveCalibration(raw_odometry);
    return estimate_;
  }
  // sample_motion_model_odometry (Table 5.6) on the motion since the last update: one
  // draw for the whole motion carries its full noise, where many small draws would add up
  // to less (the variances grow with the square of each step).
  const Pose2 motion = Between(update_odometry_, odometry);
  if (motion.Norm() >= options_.update_distance_m ||
      std::abs(motion.yaw) >= options_.update_angle_rad) {
    ++stats_.updates;
    for (int i = 0; i < particles_->size(); ++i) {
      Pose2 pose = motion_.SampleRelative(particles_->particle(i).pose, motion, rng_);
      if (global_phase_)
        pose =
            Jitter(pose, options_.global_roughening_xy_m, options_.global_roughening_yaw_rad, rng_);
      particles_->SetPose(i, pose);
    }
    update_odometry_ = odometry;
    if (MeasurementUpdate(scan)) {
      estimate_odometry_ = odometry;
      ObserveCalibration(raw_odometry);
    }
  }
  return estimate_ * Between(estimate_odometry_, odometry);
}

void MonteCarloLocalization::ObserveCalibration(const Pose2& raw_odometry) {
  if (!converged_ || global_phase_) {
    calibration_sample_started_ = false;
    return;
  }
  if (calibration_sample_started_) {
    const Pose2 raw_motion = Between(sample_raw_odometry_, raw_odometry);
    if (raw_motion.Norm() < options_.calibration_sample_m &&
        std::abs(raw_motion.yaw) < options_.calibration_sample_rad)
      return;
    calibration_.Observe(raw_motion, Between(sample_estimate_, estimate_), true);
    stats_.calibration_samples = calibration_.samples();
    stats_.calibration_outliers = calibration_.outliers();
    stats_.odometry_scale = calibration_.scale();
    stats_.odometry_turn_gain = calibration_.turn_gain();
    stats_.odometry_turn_per_metre = calibration_.turn_per_metre();
  }
  calibration_sample_started_ = true;
  sample_raw_odometry_ = raw_odometry;
  sample_estimate_ = estimate_;
}

bool MonteCarloLocalization::MeasurementUpdate(const LaserScan& raw_scan) {
  const mapping::LikelihoodField& field = global_phase_ ? global_field_ : field_;
  ExtendHits(raw_scan, options_.hit_extension_cells * map_.resolution_m, &extended_scan_);
  const LaserScan& scan = extended_scan_;
  const int scored = ScoredBeams(scan, field.options());
  if (scored < options_.min_scored_beams) {
    ++stats_.blank_scans;
    return false;
  }
  ParticleSet& set = *particles_;
  const int n = set.size();
  double max_term = kNegativeInfinity;
  for (int i = 0; i < n; ++i) {
    const double ll = field.LogLikelihood(scan, set.particle(i).pose);
    scratch_log_likelihood_[i] = ll;
    max_term = std::max(max_term, set.particle(i).log_weight + ll);
  }
  // Table 8.3's w_avg as the scan's predictive log-likelihood per beam,
  // log(sum_i w_i p(z | x_i)) / beams, and w_slow += a_slow (w_avg - w_slow), w_fast
  // likewise: on this scale a lost robot drops by several units, a tracked one varies by a
  // fraction of one, whatever the beam count.
  if (std::isfinite(max_term)) {
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double term = set.particle(i).log_weight + scratch_log_likelihood_[i];
      if (std::isfinite(term)) sum += std::exp(term - max_term);
    }
    const double log_average = (max_term + std::log(sum)) / scored;
    if (!likelihood_averages_started_) {
      log_likelihood_slow_ = log_likelihood_fast_ = log_average;
      likelihood_averages_started_ = true;
    } else {
      // A scan that looks lost does not pull the long-term average down: otherwise a
      // filter locked onto a wrong place that fits a little worse would, after a while,
      // take that fit for normal and never call itself lost.
      if (global_phase_ || log_average > log_likelihood_slow_ - options_.lost_log_likelihood_drop)
        log_likelihood_slow_ += options_.alpha_slow * (log_average - log_likelihood_slow_);
      log_likelihood_fast_ += options_.alpha_fast * (log_average - log_likelihood_fast_);
    }
  }
  // While tracking: the share of random particles, max(0, 1 - w_fast / w_slow), and how
  // long the robot has looked lost. A global phase draws its own particles.
  double random_fraction = 0.0;
  if (!global_phase_) {
    const double drop = log_likelihood_slow_ - log_likelihood_fast_;
    random_fraction = std::min(1.0 - std::exp(-std::max(drop, 0.0)), options_.max_random_fraction);
    if (random_fraction < options_.min_random_fraction) random_fraction = 0.0;
    lost_streak_ = drop > options_.lost_log_likelihood_drop ? lost_streak_ + 1 : 0;
    if (options_.lost_updates > 0 && lost_streak_ >= options_.lost_updates) {
      ++stats_.relocalizations;
      SpreadGlobally();
      return false;
    }
  }

  const double scale = TemperingScale();
  for (int i = 0; i < n; ++i) set.AddLogWeight(i, scale * scratch_log_likelihood_[i]);
  if (set.Normalize().collapsed) {
    // No weight was a number: nothing says where the robot is, so widen the cloud and go
    // on with the prediction (SPEC §2.5); Normalize made the weights uniform.
    ++stats_.collapses;
    for (int i = 0; i < n; ++i)
      set.SetPose(i, Jitter(set.particle(i).pose, options_.collapse_sigma_xy_m,
                            options_.collapse_sigma_yaw_rad, rng_));
  }
  ComputeEstimate();
  UpdateConvergence(scan.time_s);

  if (global_phase_ && converged_) {
    // Converged under the wide model: track with the narrow one, whose per-beam
    // likelihoods are on another scale, so the slow and fast averages restart.
    global_phase_ = false;
    likelihood_averages_started_ = false;
    if (n > options_.particles) {
      ShrinkToTrackingSize();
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
  return true;
}

double MonteCarloLocalization::EffectiveSampleSize(double scale) const {
  // N_eff = (sum w)^2 / sum w^2 with w_i = exp(l_i + scale ll_i - max): shifting by the
  // maximum keeps both sums finite whatever the magnitudes.
  const std::vector<Particle>& particles = particles_->particles();
  double max_term = kNegativeInfinity;
  for (std::size_t i = 0; i < particles.size(); ++i)
    max_term = std::max(max_term, particles[i].log_weight + scale * scratch_log_likelihood_[i]);
  if (!std::isfinite(max_term)) return 0.0;
  double sum = 0.0, sum_squares = 0.0;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const double term = particles[i].log_weight + scale * scratch_log_likelihood_[i] - max_term;
    if (!std::isfinite(term)) continue;
    const double w = std::exp(term);
    sum += w;
    sum_squares += w * w;
  }
  return sum * sum / sum_squares;
}

double MonteCarloLocalization::TemperingScale() {
  const double full = options_.log_likelihood_scale;
  const double fraction =
      global_phase_ ? options_.global_min_effective_fraction : options_.min_effective_fraction;
  const double target = fraction * EffectiveSampleSize(0.0);
  if (!(target > 0.0) || EffectiveSampleSize(full) >= target) return full;
  ++stats_.tempered_updates;
  // N_eff falls as the exponent grows (the weights spread apart): bisect for the largest
  // exponent that keeps the target, to 1/1024 of the full one.
  double low = 0.0, high = full;
  for (int step = 0; step < 10; ++step) {
    const double mid = 0.5 * (low + high);
    (EffectiveSampleSize(mid) >= target ? low : high) = mid;
  }
  return low;
}

void MonteCarloLocalization::ComputeEstimate() {
  const ParticleSet& set = *particles_;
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
  if (!(sum_w > 0.0)) {
    estimate_ = best;
    return;
  }
  estimate_ = Pose2(best.x + sum_dx / sum_w, best.y + sum_dy / sum_w, std::atan2(sum_sin, sum_cos));
}

void MonteCarloLocalization::UpdateConvergence(double time_s) {
  const ParticleSet& set = *particles_;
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
    converged_ = false;
    return;
  }
  const double mean_dx = sum_dx / sum_w, mean_dy = sum_dy / sum_w;
  double variance = 0.0;
  for (const Particle& p : set.particles()) {
    if (!std::isfinite(p.log_weight)) continue;
    const double dx = p.pose.x - reference.x - mean_dx, dy = p.pose.y - reference.y - mean_dy;
    variance += std::exp(p.log_weight) * (dx * dx + dy * dy);
  }
  position_spread_m_ = 2.0 * std::sqrt(variance / sum_w);
  // Circular standard deviation sqrt(-2 ln R), R the mean resultant length.
  const double resultant = std::hypot(sum_cos, sum_sin) / sum_w;
  heading_spread_rad_ = 2.0 * std::sqrt(-2.0 * std::log(std::clamp(resultant, 1e-300, 1.0)));
  converged_ = position_spread_m_ < options_.converged_radius_m &&
               heading_spread_rad_ < options_.converged_heading_rad;
  if (converged_ && first_converged_scan_ < 0) {
    first_converged_scan_ = scan_index_;
    first_converged_time_s_ = time_s;
  }
}

void MonteCarloLocalization::InjectRandomParticles(double fraction) {
  // After a resampling the particles are in cumulative-weight order: random slots keep
  // the injection from always replacing the same hypotheses.
  ParticleSet& set = *particles_;
  const int count = static_cast<int>(std::lround(fraction * set.size()));
  for (int k = 0; k < count; ++k)
    set.SetPose(static_cast<int>(UniformIndex(rng_, set.size())), RandomFreePose());
  ++stats_.injections;
  stats_.random_particles += count;
}

void MonteCarloLocalization::ShrinkToTrackingSize() {
  // Low-variance resampling of the large set, then every (N / M)-th copy: the same picks
  // as the low-variance resampler with M evenly spaced pointers.
  ParticleSet& large = *particles_;
  large.Resample(rng_);
  ++stats_.resamplings;
  const std::int64_t n = large.size(), m = options_.particles;
  auto small = std::make_unique<ParticleSet>(
      ParticleSetOptions{options_.particles, options_.resample_threshold});
  small->Initialize(Pose2(), 0.0);
  for (std::int64_t j = 0; j < m; ++j)
    small->SetPose(static_cast<int>(j), large.particle(static_cast<int>(j * n / m)).pose);
  particles_ = std::move(small);
  scratch_log_likelihood_.assign(options_.particles, 0.0);
}

Trajectory RunMonteCarloLocalization(const SensorLog& log, MonteCarloLocalization* localizer,
                                     std::vector<double>* scan_ms, const Trajectory* motion) {
  // A given motion is read in place, not copied.
  const Trajectory wheel = motion != nullptr ? Trajectory{} : OdometryAtScans(log);
  const Trajectory& odometry = motion != nullptr ? *motion : wheel;
  const std::vector<const LaserScan*> scans = log.ScansOf(0);
  Trajectory trajectory;
  if (odometry.size() != scans.size()) return trajectory;
  trajectory.reserve(scans.size());
  if (scan_ms != nullptr) scan_ms->reserve(scan_ms->size() + scans.size());
  for (std::size_t i = 0; i < scans.size(); ++i) {
    const Stopwatch watch;
    trajectory.push_back({scans[i]->time_s, localizer->Process(*scans[i], odometry[i].pose)});
    if (scan_ms != nullptr) scan_ms->push_back(watch.ElapsedMs());
  }
  return trajectory;
}

}  // namespace hslam::frontend
