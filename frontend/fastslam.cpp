#include "frontend/fastslam.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <thread>

namespace hslam::frontend {
namespace {

OdometryMotionModelOptions ScaledProposal(OdometryMotionModelOptions options, double scale) {
  const double variance_scale = scale * scale;
  options.alpha1 *= variance_scale;
  options.alpha2 *= variance_scale;
  options.alpha3 *= variance_scale;
  options.alpha4 *= variance_scale;
  return options;
}

double AngleDistance(double a_rad, double b_rad) { return std::abs(WrapAngle(a_rad - b_rad)); }

}  // namespace

bool ParseMotionSource(const std::string& name, MotionSource* out) {
  if (name == "odometry")
    *out = MotionSource::kOdometry;
  else if (name == "laser")
    *out = MotionSource::kLaser;
  else if (name == "imu-velocity")
    *out = MotionSource::kImuVelocity;
  else if (name == "imu-psm")
    *out = MotionSource::kImuPsm;
  else
    return false;
  return true;
}

bool ParseMeasurementModel(const std::string& name, MeasurementModel* out) {
  if (name == "energy")
    *out = MeasurementModel::kEnergy;
  else if (name == "likelihood-field")
    *out = MeasurementModel::kLikelihoodField;
  else
    return false;
  return true;
}

bool ParseMapMode(const std::string& name, MapMode* out) {
  if (name == "weighted")
    *out = MapMode::kWeighted;
  else if (name == "per-particle")
    *out = MapMode::kPerParticle;
  else
    return false;
  return true;
}

const char* MotionSourceName(MotionSource source) {
  switch (source) {
    case MotionSource::kOdometry:
      return "odometry";
    case MotionSource::kLaser:
      return "laser";
    case MotionSource::kImuVelocity:
      return "imu-velocity";
    case MotionSource::kImuPsm:
      return "imu-psm";
  }
  return "?";
}

const char* MeasurementModelName(MeasurementModel model) {
  return model == MeasurementModel::kEnergy ? "energy" : "likelihood-field";
}

const char* MapModeName(MapMode mode) {
  return mode == MapMode::kWeighted ? "weighted" : "per-particle";
}

bool FastSlamOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  std::string inner;
  if (!particles.IsValid(&inner)) return fail("particles: " + inner);
  if (!proposal.IsValid(&inner)) return fail("proposal: " + inner);
  if (!velocity.IsValid(&inner)) return fail("velocity: " + inner);
  if (!fusion.IsValid(&inner)) return fail("fusion: " + inner);
  if (!matcher.IsValid(&inner)) return fail("matcher: " + inner);
  if (!distance_map.IsValid(&inner)) return fail("distance_map: " + inner);
  if (!grid.IsValid(&inner)) return fail("grid: " + inner);
  if (!(update_distance_m >= 0.0 && update_angle_rad >= 0.0 && update_interval_s >= 0.0))
    return fail("update thresholds must be >= 0");
  if (!(prior_sigma_m > 0.0 && prior_sigma_rad > 0.0 && prior_sigma_per_metre >= 0.0 &&
        prior_sigma_rad_per_rad >= 0.0 && prior_sigma_rad_per_metre >= 0.0))
    return fail("prior sigmas must be positive (growth rates >= 0)");
  if (!(sample_scale >= 0.0 && sample_scale <= 10.0))
    return fail("sample_scale must be in [0, 10]");
  if (!(imu_prior_scale >= 1.0 && imu_prior_scale <= 100.0))
    return fail("imu_prior_scale must be in [1, 100]");
  if (!(recovery_noise_scale >= 1.0 && recovery_noise_scale <= 100.0))
    return fail("recovery_noise_scale must be in [1, 100]");
  if (!(energy_c > 0.0 && energy_k_t >= 0.0 && energy_k_r >= 0.0))
    return fail("energy_c must be > 0, energy_k_t and energy_k_r >= 0");
  if (!(likelihood.sigma_m > 0.0 && likelihood.z_hit > 0.0 && likelihood.z_rand > 0.0 &&
        likelihood.z_max_m > 0.0 && likelihood_scale > 0.0))
    return fail("likelihood parameters must be positive");
  if (!(map_gain > 0.0 && map_gain <= 10.0)) return fail("map_gain must be in (0, 10]");
  if (!(insertion_merge_m >= 0.0 && insertion_merge_rad >= 0.0))
    return fail("insertion merge tolerances must be >= 0");
  if (!(max_insertions >= 1)) return fail("max_insertions must be >= 1");
  if (!(min_insertion_share >= 0.0 && min_insertion_share < 1.0))
    return fail("min_insertion_share must be in [0, 1)");
  if (!(threads >= 1 && threads <= 256)) return fail("threads must be in [1, 256]");
  return true;
}

FastSlam::FastSlam(const FastSlamOptions& options)
    : options_(options),
      particles_(options.particles),
      matcher_(options.matcher),
      proposal_(options.proposal),
      recovery_proposal_(ScaledProposal(options.proposal, options.recovery_noise_scale)),
      velocity_model_(options.velocity),
      distance_map_(options.distance_map),
      resample_rng_(options.seed) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "FastSlam: invalid options: %s\n", why.c_str());
    std::abort();
  }
  const int n = options_.particles.count;
  predicted_.resize(n);
  refined_.resize(n);
  outcomes_.resize(n);
  order_.resize(n);
}

std::mt19937_64 FastSlam::ParticleRng(int particle) const {
  // One stream per (seed, update, particle): results do not depend on the order in which
  // particles are processed, hence not on the thread count. The three are mixed into one
  // 64-bit seed (SplitMix64's finaliser after each): std::seed_seq would cost 5 us per
  // particle and update, 9 % of a hybrid run.
  const auto mix = [](std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  };
  std::uint64_t key = mix(static_cast<std::uint64_t>(options_.seed) + 0x9e3779b97f4a7c15ULL);
  key = mix(key ^ static_cast<std::uint64_t>(stats_.updates));
  key = mix(key ^ (static_cast<std::uint64_t>(particle) << 32));
  return std::mt19937_64(key);
}

void FastSlam::AddScan(const LaserScan& scan, const FastSlamInput& input) {
  const int scan_index = stats_.scans++;
  scan_times_.push_back(scan.time_s);
  scan_tracks_.push_back(input.track);
  if (scan_index == 0) {
    Start(scan, input);
    return;
  }
  const Pose2 motion = update_track_.Inverse() * input.track;
  const bool moved = motion.Norm() >= options_.update_distance_m ||
                     std::abs(motion.yaw) >= options_.update_angle_rad;
  const bool timed_out = options_.update_interval_s > 0.0 &&
                         scan.time_s - update_time_s_ >= options_.update_interval_s;
  if (moved || timed_out) Update(scan, input, scan_index);
}

void FastSlam::Start(const LaserScan& scan, const FastSlamInput& input) {
  const Pose2 start = input.odometry.value_or(Pose2());
  particles_.Initialize(start, scan.time_s, 0);
  grids_.clear();
  const int grid_count = options_.map_mode == MapMode::kWeighted ? 1 : particles_.size();
  grids_.emplace_back(options_.grid);
  grids_[0].InsertScan(scan, start, options_.map_gain);
  for (int i = 1; i < grid_count; ++i) grids_.push_back(grids_[0].Clone());
  update_track_ = input.track;
  update_odometry_ = input.odometry;
  update_time_s_ = scan.time_s;
}

Pose2 FastSlam::PredictedMotion(const FastSlamInput& input) const {
  const Pose2 track_motion = update_track_.Inverse() * input.track;
  if (options_.motion != MotionSource::kOdometry || !input.odometry || !update_odometry_)
    return track_motion;
  // Eq. 1 between the two updates: the laser track stands for PSM's motion, with the
  // last match's error, information and corridor flag.
  const Pose2 odometry_motion = update_odometry_->Inverse() * *input.odometry;
  PsmResult psm;
  if (input.psm != nullptr) {
    psm = *input.psm;
    psm.T_ref_cur = track_motion;
  }
  return FuseOdometryAndPsm(odometry_motion, psm, low_weight_sum_, options_.fusion).motion;
}

void FastSlam::Update(const LaserScan& scan, const FastSlamInput& input, int scan_index) {
  UpdateContext context;
  context.dt = scan.time_s - update_time_s_;
  context.motion = PredictedMotion(input);
  context.proposal = low_weight_sum_ ? &recovery_proposal_ : &proposal_;
  context.weighted_map = options_.map_mode == MapMode::kWeighted;
  matcher_.SelectPoints(scan, &points_);
  context.prior_information = PriorInformation(context.motion);
  const Eigen::Vector2d mean_position = Predict(context.motion);
  SetMatchWindow(mean_position, &context);
  ScoreParticles(context);
  Weigh(scan.time_s, scan_index);
  InsertScan(scan, context.weighted_map);
  Resample(context.weighted_map);
  EndUpdate(input, scan.time_s, context.dt);
}

Eigen::Matrix3d FastSlam::PriorInformation(const Pose2& motion) const {
  // The prediction's uncertainty, the prior of each refinement; widened in recovery.
  const double distance = motion.Norm();
  // IMU dead reckoning is a far weaker prediction than PSM or wheel odometry.
  const double recovery =
      (low_weight_sum_ ? options_.recovery_noise_scale : 1.0) *
      (options_.motion == MotionSource::kImuVelocity ? options_.imu_prior_scale : 1.0);
  const double sigma_xy =
      recovery * (options_.prior_sigma_m + options_.prior_sigma_per_metre * distance);
  const double sigma_yaw = recovery * (options_.prior_sigma_rad +
                                       options_.prior_sigma_rad_per_rad * std::abs(motion.yaw) +
                                       options_.prior_sigma_rad_per_metre * distance);
  return Eigen::Vector3d(1.0 / (sigma_xy * sigma_xy), 1.0 / (sigma_xy * sigma_xy),
                         1.0 / (sigma_yaw * sigma_yaw))
      .asDiagonal();
}

Eigen::Vector2d FastSlam::Predict(const Pose2& motion) {
  // Prediction: every particle moves by the fused motion (Eq. 1).
  const int n = particles_.size();
  Eigen::Vector2d mean_position = Eigen::Vector2d::Zero();
  for (int i = 0; i < n; ++i) {
    predicted_[i] = particles_.particle(i).pose * motion;
    mean_position += predicted_[i].translation();
  }
  return mean_position / n;
}

void FastSlam::SetMatchWindow(const Eigen::Vector2d& mean_position, UpdateContext* context) {
  // The window covers the scan's end points at the mean prediction, plus the distance
  // field's reach and the particles' spread.
  Eigen::Vector2d& box_min = context->box_min;
  Eigen::Vector2d& box_max = context->box_max;
  box_min = box_max = mean_position;
  const Pose2 mean_pose(mean_position.x(), mean_position.y(), predicted_[0].yaw);
  for (const Eigen::Vector2d& p : points_.points_robot) {
    const Eigen::Vector2d q = mean_pose * p;
    box_min = box_min.cwiseMin(q);
    box_max = box_max.cwiseMax(q);
  }
  const double margin = options_.distance_map.max_distance_m + 1.0;
  box_min.array() -= margin;
  box_max.array() += margin;
  if (context->weighted_map) distance_map_.Build(grids_[0], box_min, box_max);
}

void FastSlam::ScoreParticles(const UpdateContext& context) {
  // Each particle is independent given the shared map (weighted mode): the loop runs on
  // options_.threads threads. Every draw comes from the particle's own stream and every
  // sum is taken afterwards in index order, so any thread count gives the same result.
  // Per-particle maps share one distance-map buffer: that mode runs on one thread.
  const int n = particles_.size();
  const int threads = context.weighted_map ? std::max(1, std::min(options_.threads, n)) : 1;
  if (threads > 1) {
    // Contiguous blocks, the first on this thread. Plain threads, started per update
    // (tens of microseconds against a millisecond of work), never spin while they wait.
    std::vector<std::thread> workers;
    workers.reserve(threads - 1);
    const auto block = [&](int t) {
      for (int i = t * n / threads; i < (t + 1) * n / threads; ++i) ScoreParticle(i, context);
    };
    for (int t = 1; t < threads; ++t) workers.emplace_back(block, t);
    block(0);
    for (std::thread& worker : workers) worker.join();
  } else {
    for (int i = 0; i < n; ++i) ScoreParticle(i, context);
  }
}

void FastSlam::ScoreParticle(int i, const UpdateContext& context) {
  // Correction: the particle's pose is drawn from its prediction combined with the map
  // (refinement), then weighted by Eq. 2 (or the likelihood field).
  const Pose2& pose = particles_.particle(i).pose;
  const Pose2& motion = context.motion;
  std::mt19937_64 rng = ParticleRng(i);
  std::normal_distribution<double> unit_normal;
  // The motion model's sample: the proposal without refinement, and the start of the
  // refinement in recovery (the widened search).
  Pose2 sample = predicted_[i];
  if (!options_.refine || low_weight_sum_) {
    if (options_.motion == MotionSource::kImuVelocity && context.dt > 0.0) {
      // The paper's VM: (v, w) over the interval from the IMU track.
      const double v = std::copysign(motion.Norm(), motion.x) / context.dt;
      sample = velocity_model_.Sample(pose, v, motion.yaw / context.dt, context.dt, rng);
    } else {
      sample = context.proposal->SampleRelative(pose, motion, rng);
    }
  }
  refined_[i] = sample;
  outcomes_[i] = ParticleOutcome{};
  if (!context.weighted_map) distance_map_.Build(grids_[i], context.box_min, context.box_max);
  if (distance_map_.obstacle_count() == 0 || points_.size() < 10) return;
  if (options_.refine) {
    const ScanToMapResult refined =
        matcher_.Refine(points_, distance_map_, sample, predicted_[i], context.prior_information);
    outcomes_[i].refined = true;
    outcomes_[i].converged = refined.converged;
    refined_[i] = refined.pose;
    // Draw from N(optimum, H⁻¹): the spread the map and the motion leave.
    const Eigen::LLT<Eigen::Matrix3d> covariance(refined.information.inverse());
    if (options_.sample_scale > 0.0 && covariance.info() == Eigen::Success) {
      const Eigen::Matrix3d L = covariance.matrixL();
      const Eigen::Vector3d noise =
          options_.sample_scale * L *
          Eigen::Vector3d(unit_normal(rng), unit_normal(rng), unit_normal(rng));
      if (noise.allFinite())
        refined_[i] = Pose2(refined_[i].x + noise.x(), refined_[i].y + noise.y(),
                            refined_[i].yaw + noise.z());
    }
  }
  const ScanFit fit = matcher_.Evaluate(points_, distance_map_, refined_[i], options_.likelihood);
  const double e_position = (refined_[i].translation() - predicted_[i].translation()).norm();
  const double e_rotation = AngleDistance(refined_[i].yaw, predicted_[i].yaw);
  const double prior = options_.energy_k_t * e_position + options_.energy_k_r * e_rotation;
  const double energy = fit.polar_error_m + prior;  // Eq. 2's E
  outcomes_[i].scored = true;
  outcomes_[i].linear_weight = std::exp(-options_.energy_c * energy);
  outcomes_[i].delta_log_weight =
      options_.measurement == MeasurementModel::kEnergy
          ? -options_.energy_c * energy
          : options_.likelihood_scale * fit.log_likelihood - options_.energy_c * prior;
}

void FastSlam::Weigh(double time_s, int scan_index) {
  const int n = particles_.size();
  double weight_sum = 0.0;  // Σ exp(-c E): the paper's "particle weight sum"
  bool scored = false;
  for (int i = 0; i < n; ++i) {
    const ParticleOutcome& outcome = outcomes_[i];
    stats_.refinements += outcome.refined;
    stats_.refined += outcome.converged;
    if (!outcome.scored) continue;
    weight_sum += outcome.linear_weight;
    particles_.AddLogWeight(i, outcome.delta_log_weight);
    scored = true;
  }
  // The paper's condition 1: when even the best particles fit badly, the next prediction
  // trusts odometry alone and the proposal widens.
  low_weight_sum_ = scored && IsLowWeightSum(weight_sum / n, options_.fusion);
  stats_.low_weight_updates += low_weight_sum_;

  for (int i = 0; i < n; ++i) particles_.AppendToTrajectory(i, refined_[i], time_s, scan_index);
  const NormalizeResult normalized = particles_.Normalize();
  stats_.collapses += normalized.collapsed;
  stats_.effective_sample_sizes.push_back(particles_.EffectiveSampleSize());
}

void FastSlam::InsertScan(const LaserScan& scan, bool weighted_map) {
  // Map update: Eq. 2's weighted grid, or each particle's own grid.
  // A scan without usable returns is not inserted: its no-returns would clear the walls
  // the filter has to find again after it.
  if (points_.size() < 10) return;
  if (weighted_map) {
    InsertWeighted(scan);
  } else {
    for (int i = 0; i < particles_.size(); ++i)
      grids_[i].InsertScan(scan, refined_[i], options_.map_gain);
  }
}

void FastSlam::Resample(bool weighted_map) {
  if (!particles_.ResampleIfNeeded(resample_rng_)) return;
  ++stats_.resamplings;
  if (!weighted_map) {
    // Children share their parent's tiles copy-on-write.
    scratch_grids_.clear();
    for (int m = 0; m < particles_.size(); ++m)
      scratch_grids_.push_back(grids_[particles_.parents()[m]].Clone());
    grids_.swap(scratch_grids_);
    scratch_grids_.clear();
  }
}

void FastSlam::EndUpdate(const FastSlamInput& input, double time_s, double dt) {
  const Pose2 best = BestPose();
  const Pose2 last_best =
      particles_.particle(particles_.BestIndex()).trajectory->parent() != nullptr
          ? particles_.particle(particles_.BestIndex()).trajectory->parent()->pose()
          : best;
  // The parent pose is in the frame of its time: a Reanchor since moved the particles by
  // reanchor_since_update_, which must not count as the robot's motion.
  if (dt > 0.0)
    last_forward_speed_mps_ = ((reanchor_since_update_ * last_best).Inverse() * best).x / dt;
  reanchor_since_update_ = Pose2();
  update_track_ = input.track;
  update_odometry_ = input.odometry;
  update_time_s_ = time_s;
  ++stats_.updates;
}

// Eq. 2: Map(x, y) = K_m Σ w_p + current intensity. Particles whose refined poses agree
// are one insertion with their summed weight: after refinement most of the weight sits on
// a few distinct poses, so this costs a few ray casts, not N.
void FastSlam::InsertWeighted(const LaserScan& scan) {
  const int n = particles_.size();
  const std::vector<double> weights = particles_.Weights();
  std::iota(order_.begin(), order_.end(), 0);
  std::stable_sort(order_.begin(), order_.end(),
                   [&weights](int a, int b) { return weights[a] > weights[b]; });
  struct Insertion {
    Pose2 pose;
    double weight;
  };
  Insertion insertions[16];
  const int max_insertions = std::min(options_.max_insertions, 16);
  int count = 0;
  for (int k = 0; k < n; ++k) {
    const int i = order_[k];
    const Pose2& pose = refined_[i];
    bool merged = false;
    for (int c = 0; c < count; ++c) {
      if ((insertions[c].pose.translation() - pose.translation()).norm() <=
              options_.insertion_merge_m &&
          AngleDistance(insertions[c].pose.yaw, pose.yaw) <= options_.insertion_merge_rad) {
        insertions[c].weight += weights[i];
        merged = true;
        break;
      }
    }
    if (!merged && count < max_insertions) insertions[count++] = {pose, weights[i]};
  }
  double kept = 0.0;
  for (int c = 0; c < count; ++c)
    if (c == 0 || insertions[c].weight >= options_.min_insertion_share)
      kept += insertions[c].weight;
  for (int c = 0; c < count; ++c) {
    if (c > 0 && insertions[c].weight < options_.min_insertion_share) continue;
    grids_[0].InsertScan(scan, insertions[c].pose, options_.map_gain * insertions[c].weight / kept);
  }
}

void FastSlam::Reanchor(const Pose2& T_new_old, mapping::OccupancyGrid map) {
  if (stats_.scans == 0) return;
  for (int i = 0; i < particles_.size(); ++i)
    particles_.SetPose(i, T_new_old * particles_.particle(i).pose);
  reanchor_since_update_ = T_new_old * reanchor_since_update_;
  if (options_.map_mode == MapMode::kWeighted) {
    grids_[0] = std::move(map);
  } else {
    for (std::size_t i = 1; i < grids_.size(); ++i) grids_[i] = map.Clone();
    grids_[0] = std::move(map);
  }
}

Pose2 FastSlam::BestPose() const { return particles_.particle(particles_.BestIndex()).pose; }

const mapping::OccupancyGrid& FastSlam::BestMap() const {
  return options_.map_mode == MapMode::kWeighted ? grids_[0] : grids_[particles_.BestIndex()];
}

// The best particle's poses at its updates; scans between updates are placed by the
// motion track relative to the update before them.
Trajectory FastSlam::BestTrajectory() const {
  Trajectory trajectory;
  if (stats_.scans == 0) return trajectory;
  const std::vector<TrajectoryEntry> history = particles_.History(particles_.BestIndex());
  trajectory.reserve(scan_times_.size());
  std::size_t next = 0;
  Pose2 anchor_pose = history.front().pose;
  int anchor_scan = 0;
  for (int k = 0; k < stats_.scans; ++k) {
    while (next < history.size() && history[next].scan_index <= k) {
      anchor_pose = history[next].pose;
      anchor_scan = history[next].scan_index;
      ++next;
    }
    const Pose2 pose = anchor_pose * (scan_tracks_[anchor_scan].Inverse() * scan_tracks_[k]);
    trajectory.push_back({scan_times_[k], pose});
  }
  return trajectory;
}

}  // namespace hslam::frontend
