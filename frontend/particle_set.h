#ifndef HSLAM_FRONTEND_PARTICLE_SET_H_
#define HSLAM_FRONTEND_PARTICLE_SET_H_

#include <memory>
#include <random>
#include <string>
#include <vector>

#include "core/pose2.h"

// Particle bookkeeping of the FastSLAM front end: poses, log-space importance weights,
// a shared ancestry tree of trajectories, and the low-variance resampler of Thrun,
// Burgard & Fox, "Probabilistic Robotics", MIT Press 2005 (Table 4.4, §4.3.4). Weights
// follow Eq. 2 of the PSM-FastSLAM paper, w_p = exp(-c * E), and are kept as log w_p so
// large errors E underflow to nothing but -inf.

namespace hslam::frontend {

// One pose of a particle's trajectory. Nodes form a tree: resampled particles share their
// ancestor's nodes, so a history costs one node per scan per surviving branch, not per
// particle. Nodes are immutable once built; dropping the last owner of a long chain frees
// it with a loop, never with recursion.
class TrajectoryNode {
 public:
  TrajectoryNode(const Pose2& pose, double time_s, int scan_index,
                 std::shared_ptr<const TrajectoryNode> parent);
  ~TrajectoryNode();
  TrajectoryNode(const TrajectoryNode&) = delete;
  TrajectoryNode& operator=(const TrajectoryNode&) = delete;

  const Pose2& pose() const { return pose_; }
  double time_s() const { return time_s_; }
  // Index of the laser scan the pose belongs to; -1 for a root not tied to a scan.
  int scan_index() const { return scan_index_; }
  // Number of nodes from the root to this one, inclusive.
  int depth() const { return depth_; }
  // The previous pose; null at the root.
  const TrajectoryNode* parent() const { return parent_.get(); }

 private:
  Pose2 pose_;
  double time_s_;
  int scan_index_;
  int depth_;
  // Mutable only so ~TrajectoryNode can unlink the chain it solely owns (see the .cpp).
  mutable std::shared_ptr<const TrajectoryNode> parent_;
};

// One pose of ParticleSet::History.
struct TrajectoryEntry {
  Pose2 pose;
  double time_s = 0.0;
  int scan_index = -1;
};

struct Particle {
  Pose2 pose;
  // Natural log of the (unnormalised) importance weight; -inf is weight zero.
  double log_weight = 0.0;
  // Latest node of this particle's trajectory; null before ParticleSet::Initialize.
  std::shared_ptr<const TrajectoryNode> trajectory;
};

struct ParticleSetOptions {
  // Number of particles N (design §6: 50).
  int count = 50;
  // Resample when N_eff < resample_threshold * N (0.5: the usual N/2; 0 never, 1 almost
  // always).
  double resample_threshold = 0.5;

  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

// What ParticleSet::Normalize found.
struct NormalizeResult {
  // True when no particle had a finite log weight (all -inf, NaN or +inf): the weights
  // were reset to uniform. The caller should then widen its proposal (design §6).
  bool collapsed = false;
  // log of the sum of the linear weights before normalising (-inf on collapse): the
  // paper's "low weight sum" condition can be checked against it.
  double log_weight_sum = 0.0;
};

// The particles of the filter. Not thread-safe; the filter may update distinct particles
// from several threads through SetPose/AddLogWeight/AppendToTrajectory, but Normalize and
// resampling need exclusive access. Every index must be in [0, size()); a bad index aborts.
class ParticleSet {
 public:
  // The options must be valid (ParticleSetOptions::IsValid); invalid options abort.
  // The particles start at the origin with uniform weights and no trajectory.
  explicit ParticleSet(const ParticleSetOptions& options = {});
  ParticleSet(const ParticleSet&) = delete;
  ParticleSet& operator=(const ParticleSet&) = delete;

  const ParticleSetOptions& options() const { return options_; }
  int size() const { return static_cast<int>(particles_.size()); }
  const Particle& particle(int i) const;
  const std::vector<Particle>& particles() const { return particles_; }
  // Number of resamplings since construction.
  int resample_count() const { return resample_count_; }
  // After a resampling, parents()[m] is the index (before resampling) particle m was
  // copied from, so per-particle state kept outside the set (maps) can follow; the
  // identity before the first resampling.
  const std::vector<int>& parents() const { return parents_; }
  // Number of Normalize calls that found the weights collapsed.
  int collapse_count() const { return collapse_count_; }

  // Puts every particle at `pose` with uniform weights and a fresh one-node trajectory
  // (shared by all); the old trajectories are released.
  void Initialize(const Pose2& pose, double time_s, int scan_index = -1);

  // Moves particle i without recording the pose in its trajectory.
  void SetPose(int i, const Pose2& pose);
  // Sets particle i's pose and appends it to its trajectory.
  void AppendToTrajectory(int i, const Pose2& pose, double time_s, int scan_index);
  // The trajectory of particle i, root first (empty before Initialize). Iterative.
  std::vector<TrajectoryEntry> History(int i) const;

  // log_weight(i) += delta_log_weight (Eq. 2 in log space: delta = -c * E).
  void AddLogWeight(int i, double delta_log_weight);
  // Shifts the log weights so the linear weights sum to one (log-sum-exp). Non-finite
  // log weights count as weight zero; if none is finite the set has collapsed: the
  // weights become uniform and collapse_count() grows.
  NormalizeResult Normalize();
  // The normalised linear weights (uniform if collapsed); does not change the set.
  std::vector<double> Weights() const;
  // N_eff = 1 / sum(w_i^2) of the normalised weights: N when uniform, 1 for a single
  // particle holding all the weight.
  double EffectiveSampleSize() const;
  // The particle with the largest weight (lowest index on ties; 0 if collapsed).
  int BestIndex() const;

  // Low-variance resampling (Table 4.4) when N_eff < resample_threshold * N; returns
  // whether it resampled. Afterwards every log weight is -log N.
  bool ResampleIfNeeded(std::mt19937_64& rng);
  // Low-variance resampling, unconditionally: one uniform draw from rng, N evenly spaced
  // pointers into the cumulative weights. Particle i is copied floor(N w_i) or
  // ceil(N w_i) times. Copies share trajectory nodes; nothing is allocated.
  void Resample(std::mt19937_64& rng);

 private:
  void CheckIndex(int i) const;
  // Writes the normalised linear weights into *weights (resized to size()).
  void ComputeWeights(std::vector<double>* weights) const;

  const ParticleSetOptions options_;
  std::vector<Particle> particles_;
  // The other half of the double buffer: resampling writes here, then swaps.
  std::vector<Particle> scratch_particles_;
  std::vector<double> scratch_weights_;
  std::vector<int> parents_;
  int resample_count_ = 0;
  int collapse_count_ = 0;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_PARTICLE_SET_H_
