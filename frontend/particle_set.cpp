#include "frontend/particle_set.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <utility>

#include "core/random.h"

namespace hslam::frontend {
namespace {

constexpr double kNegativeInfinity = -std::numeric_limits<double>::infinity();
constexpr int kMaxCount = 1000000;

// log(sum_i exp(l_i)) over the finite log weights; -inf if none is finite. Subtracting the
// maximum first keeps exp() from underflowing when every l_i is hugely negative.
double LogSumExp(const std::vector<Particle>& particles) {
  double max_log_weight = kNegativeInfinity;
  for (const Particle& p : particles)
    if (std::isfinite(p.log_weight) && p.log_weight > max_log_weight) max_log_weight = p.log_weight;
  if (!std::isfinite(max_log_weight)) return kNegativeInfinity;
  double sum = 0.0;
  for (const Particle& p : particles)
    if (std::isfinite(p.log_weight)) sum += std::exp(p.log_weight - max_log_weight);
  return max_log_weight + std::log(sum);
}

}  // namespace

TrajectoryNode::TrajectoryNode(const Pose2& pose, double time_s, int scan_index,
                               std::shared_ptr<const TrajectoryNode> parent)
    : pose_(pose),
      time_s_(time_s),
      scan_index_(scan_index),
      depth_(parent == nullptr ? 1 : parent->depth_ + 1),
      parent_(std::move(parent)) {}

// The default destructor would release parent_, whose destructor releases its parent_, …:
// one stack frame per node, which overflows on a long trajectory. Instead, walk up while
// this chain is the sole owner of the next node, detaching each parent before its child
// dies, so every node is freed with an empty parent_. Shared ancestors stop the walk.
TrajectoryNode::~TrajectoryNode() {
  std::shared_ptr<const TrajectoryNode> next = std::move(parent_);
  while (next != nullptr && next.use_count() == 1) {
    std::shared_ptr<const TrajectoryNode> after = std::move(next->parent_);
    next = std::move(after);
  }
}

bool ParticleSetOptions::IsValid(std::string* why) const {
  if (count < 1 || count > kMaxCount) {
    if (why != nullptr) *why = "particle set: count must be in [1, 1000000]";
    return false;
  }
  if (!(resample_threshold >= 0.0 && resample_threshold <= 1.0)) {
    if (why != nullptr) *why = "particle set: resample_threshold must be in [0, 1]";
    return false;
  }
  return true;
}

ParticleSet::ParticleSet(const ParticleSetOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "ParticleSet: invalid options: %s\n", why.c_str());
    std::abort();
  }
  const double uniform_log_weight = -std::log(static_cast<double>(options_.count));
  particles_.assign(options_.count, Particle{Pose2(), uniform_log_weight, nullptr});
  scratch_particles_.assign(options_.count, Particle{});
  scratch_weights_.reserve(options_.count);
  parents_.resize(options_.count);
  for (int i = 0; i < options_.count; ++i) parents_[i] = i;
}

void ParticleSet::CheckIndex(int i) const {
  if (i < 0 || i >= size()) {
    std::fprintf(stderr, "ParticleSet: particle index %d out of [0, %d)\n", i, size());
    std::abort();
  }
}

const Particle& ParticleSet::particle(int i) const {
  CheckIndex(i);
  return particles_[i];
}

void ParticleSet::Initialize(const Pose2& pose, double time_s, int scan_index) {
  const std::shared_ptr<const TrajectoryNode> root =
      std::make_shared<TrajectoryNode>(pose, time_s, scan_index, nullptr);
  const double uniform_log_weight = -std::log(static_cast<double>(size()));
  for (Particle& p : particles_) p = Particle{pose, uniform_log_weight, root};
  for (Particle& p : scratch_particles_) p.trajectory.reset();
}

void ParticleSet::SetPose(int i, const Pose2& pose) {
  CheckIndex(i);
  particles_[i].pose = pose;
}

void ParticleSet::AppendToTrajectory(int i, const Pose2& pose, double time_s, int scan_index) {
  CheckIndex(i);
  Particle& p = particles_[i];
  p.pose = pose;
  p.trajectory = std::make_shared<TrajectoryNode>(pose, time_s, scan_index, p.trajectory);
}

std::vector<TrajectoryEntry> ParticleSet::History(int i) const {
  CheckIndex(i);
  const TrajectoryNode* node = particles_[i].trajectory.get();
  if (node == nullptr) return {};
  std::vector<TrajectoryEntry> history(node->depth());
  for (int k = node->depth() - 1; node != nullptr; node = node->parent(), --k)
    history[k] = TrajectoryEntry{node->pose(), node->time_s(), node->scan_index()};
  return history;
}

void ParticleSet::AddLogWeight(int i, double delta_log_weight) {
  CheckIndex(i);
  particles_[i].log_weight += delta_log_weight;
}

NormalizeResult ParticleSet::Normalize() {
  NormalizeResult result;
  result.log_weight_sum = LogSumExp(particles_);
  if (!std::isfinite(result.log_weight_sum)) {
    result.collapsed = true;
    ++collapse_count_;
    const double uniform_log_weight = -std::log(static_cast<double>(size()));
    for (Particle& p : particles_) p.log_weight = uniform_log_weight;
    return result;
  }
  for (Particle& p : particles_)
    p.log_weight =
        std::isfinite(p.log_weight) ? p.log_weight - result.log_weight_sum : kNegativeInfinity;
  return result;
}

void ParticleSet::ComputeWeights(std::vector<double>* weights) const {
  const double log_sum = LogSumExp(particles_);
  weights->resize(particles_.size());
  if (!std::isfinite(log_sum)) {
    weights->assign(particles_.size(), 1.0 / size());
    return;
  }
  for (size_t k = 0; k < particles_.size(); ++k) {
    const double l = particles_[k].log_weight;
    (*weights)[k] = std::isfinite(l) ? std::exp(l - log_sum) : 0.0;
  }
}

std::vector<double> ParticleSet::Weights() const {
  std::vector<double> weights;
  ComputeWeights(&weights);
  return weights;
}

double ParticleSet::EffectiveSampleSize() const {
  const double log_sum = LogSumExp(particles_);
  if (!std::isfinite(log_sum)) return size();
  double sum_squares = 0.0;
  for (const Particle& p : particles_)
    if (std::isfinite(p.log_weight)) sum_squares += std::exp(2.0 * (p.log_weight - log_sum));
  return 1.0 / sum_squares;
}

int ParticleSet::BestIndex() const {
  int best = 0;
  double best_log_weight = kNegativeInfinity;
  for (int k = 0; k < size(); ++k) {
    const double l = particles_[k].log_weight;
    if (std::isfinite(l) && l > best_log_weight) {
      best = k;
      best_log_weight = l;
    }
  }
  return best;
}

bool ParticleSet::ResampleIfNeeded(std::mt19937_64& rng) {
  if (!(EffectiveSampleSize() < options_.resample_threshold * size())) return false;
  Resample(rng);
  return true;
}

// low_variance_sampler (Table 4.4): r ~ U[0, 1/N); pointer m sits at u = r + m/N and picks
// the particle whose cumulative-weight interval [c_{i-1}, c_i) holds it. Each interval of
// width w_i holds floor(N w_i) or ceil(N w_i) pointers.
void ParticleSet::Resample(std::mt19937_64& rng) {
  ComputeWeights(&scratch_weights_);
  const int n = size();
  // Rounding can leave the last cumulative sum just below 1; never step past the last
  // particle that has weight, so a zero-weight particle is never drawn.
  int last_with_weight = n - 1;
  while (last_with_weight > 0 && !(scratch_weights_[last_with_weight] > 0.0)) --last_with_weight;

  const double step = 1.0 / n;
  const double r = UniformUnit(rng) * step;
  double cumulative = scratch_weights_[0];
  int i = 0;
  for (int m = 0; m < n; ++m) {
    const double u = r + m * step;
    while (u >= cumulative && i < last_with_weight) cumulative += scratch_weights_[++i];
    scratch_particles_[m] = particles_[i];
    parents_[m] = i;
  }
  particles_.swap(scratch_particles_);
  // Drop the old generation's references so dead branches are freed now.
  for (Particle& p : scratch_particles_) p.trajectory.reset();
  const double uniform_log_weight = -std::log(static_cast<double>(n));
  for (Particle& p : particles_) p.log_weight = uniform_log_weight;
  ++resample_count_;
}

}  // namespace hslam::frontend
