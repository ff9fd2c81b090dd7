#include "backend/back_end.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hslam::backend {
namespace {

// sigma² on the diagonal.
Eigen::Matrix3d DiagonalCovariance(double sigma_m, double sigma_rad) {
  return Eigen::Vector3d(sigma_m * sigma_m, sigma_m * sigma_m, sigma_rad * sigma_rad).asDiagonal();
}

Eigen::Matrix3d Symmetric(const Eigen::Matrix3d& m) { return 0.5 * (m + m.transpose()); }

// Rounds of optimising and throwing out loop edges in Finish; each round only disables
// edges, so a few suffice.
constexpr int kFinalRounds = 3;

}  // namespace

bool BackEndOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  std::string inner;
  if (!(keyframe_distance_m > 0.0 && keyframe_angle_rad > 0.0))
    return fail("keyframe thresholds must be > 0");
  if (!psm.IsValid(&inner)) return fail("psm: " + inner);
  if (!(sequential_covariance_scale > 0.0 && sequential_floor_sigma_m > 0.0 &&
        sequential_floor_sigma_rad > 0.0 && sequential_sigma_per_m >= 0.0 &&
        sequential_sigma_rad_per_m >= 0.0))
    return fail("sequential covariance: scale and floors must be > 0, growth >= 0");
  if (!loop.IsValid(&inner)) return fail("loop: " + inner);
  if (!graph.IsValid(&inner)) return fail("graph: " + inner);
  if (!(consistency_window_m >= 0.0 && consistency_m > 0.0 && consistency_per_m >= 0.0 &&
        consistency_rad > 0.0))
    return fail("consistency: window >= 0, tolerances > 0 (per_m >= 0)");
  if (!(lone_min_score >= 0.0 && lone_max_chi2 >= 0.0))
    return fail("lone_min_score and lone_max_chi2 must be >= 0");
  if (!(optimize_chi2 > 0.0 && optimize_every_loops >= 1 && reject_chi2 > 0.0))
    return fail("optimize_chi2 and reject_chi2 must be > 0, optimize_every_loops >= 1");
  if (!(optimize_spacing >= 0.0 && optimize_spacing <= 1.0))
    return fail("optimize_spacing must be in [0, 1]");
  if (incremental_max_iterations < 0) return fail("incremental_max_iterations must be >= 0");
  return true;
}

BackEnd::BackEnd(const BackEndOptions& options)
    : options_(options), graph_(options.graph), loop_closer_(options.loop), psm_(options.psm) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "BackEnd: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

double BackEnd::travelled_since_closure_m() const {
  return keyframes_.empty() ? 0.0 : keyframes_.back().travelled_m - last_closure_travel_m_;
}

PoseGraphEdge BackEnd::SequentialEdge(const LaserScan& scan, const Pose2& motion) {
  PoseGraphEdge edge;
  edge.from = keyframes_.back().id;
  edge.to = edge.from + 1;
  edge.T_from_to = motion;
  edge.kind = PoseGraphEdge::kSequential;
  psm_.Prepare(scan, &current_scan_);
  const frontend::PsmResult match = psm_.Match(previous_scan_, current_scan_, motion);
  Eigen::Matrix3d covariance;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(match.information);
  if (match.ok() && lu.isInvertible()) {
    covariance =
        options_.sequential_covariance_scale * Symmetric(lu.inverse()) +
        DiagonalCovariance(options_.sequential_floor_sigma_m, options_.sequential_floor_sigma_rad);
  } else {
    ++stats_.sequential_psm_failures;
    const double d = motion.Norm();
    covariance = DiagonalCovariance(
        options_.sequential_floor_sigma_m + options_.sequential_sigma_per_m * d,
        options_.sequential_floor_sigma_rad + options_.sequential_sigma_rad_per_m * d);
  }
  edge.information = Symmetric(covariance.inverse());
  return edge;
}

Status BackEnd::AddNode(const LaserScan& scan, int scan_index, const Pose2& pose,
                        const PoseGraphEdge* sequential) {
  Keyframe keyframe;
  keyframe.id = static_cast<int>(keyframes_.size());
  keyframe.scan_index = scan_index;
  keyframe.time_s = scan.time_s;
  keyframe.scan = &scan;
  if (!keyframes_.empty())
    keyframe.travelled_m = keyframes_.back().travelled_m + (poses_.back().Inverse() * pose).Norm();
  PoseGraphNode node;
  node.id = keyframe.id;
  node.pose = pose;
  if (Status s = graph_.AddNode(node); !s.ok()) return s;
  int edge_index = -1;
  if (sequential != nullptr)
    if (Status s = graph_.AddEdge(*sequential, &edge_index); !s.ok()) return s;
  sequential_edges_.push_back(edge_index);
  keyframes_.push_back(keyframe);
  poses_.push_back(pose);
  ++stats_.keyframes;
  return Status::Ok();
}

Status BackEnd::AddKeyframe(const LaserScan& scan, int scan_index, const Pose2& motion,
                            Update* update) {
  Update local;
  Update& result = update != nullptr ? *update : local;
  result = Update{};
  if (keyframes_.empty()) {
    psm_.Prepare(scan, &previous_scan_);
    return AddNode(scan, scan_index, motion, nullptr);
  }
  const PoseGraphEdge edge = SequentialEdge(scan, motion);
  if (Status s = AddNode(scan, scan_index, poses_.back() * motion, &edge); !s.ok()) return s;
  std::swap(previous_scan_, current_scan_);
  return SearchLoops(&result);
}

Status BackEnd::AddKeyframeWithEdge(const LaserScan& scan, int scan_index, const Pose2& pose,
                                    const PoseGraphEdge* sequential, Update* update) {
  Update local;
  Update& result = update != nullptr ? *update : local;
  result = Update{};
  const int id = static_cast<int>(keyframes_.size());
  if (sequential != nullptr && (sequential->from != id - 1 || sequential->to != id))
    return Status::InvalidInput("sequential edge " + std::to_string(sequential->from) + " -> " +
                                std::to_string(sequential->to) + " does not join keyframes " +
                                std::to_string(id - 1) + " and " + std::to_string(id));
  if (sequential == nullptr && id > 0)
    return Status::InvalidInput("keyframe " + std::to_string(id) + " has no sequential edge");
  if (Status s = AddNode(scan, scan_index, pose, sequential); !s.ok()) return s;
  return SearchLoops(&result);
}

bool BackEnd::Consistent(const Hypothesis& a, const Hypothesis& b) const {
  // Where each closure puts b's newer keyframe: b directly; a through its own newer
  // keyframe and the (locally accurate) estimate between the two newer keyframes.
  const PoseGraphEdge& ea = a.closure.edge;
  const PoseGraphEdge& eb = b.closure.edge;
  const Pose2 via_a = poses_[ea.from] * ea.T_from_to * poses_[ea.to].Inverse() * poses_[eb.to];
  const Pose2 via_b = poses_[eb.from] * eb.T_from_to;
  const Pose2 difference = via_a.Inverse() * via_b;
  const double path = std::abs(b.travelled_m - a.travelled_m) +
                      std::abs(keyframes_[eb.from].travelled_m - keyframes_[ea.from].travelled_m);
  return difference.Norm() <= options_.consistency_m + options_.consistency_per_m * path &&
         std::abs(difference.yaw) <= options_.consistency_rad;
}

Status BackEnd::AddLoop(Hypothesis* hypothesis, bool* urgent) {
  if (hypothesis->added) return Status::Ok();
  int index = 0;
  if (Status s = graph_.AddEdge(hypothesis->closure.edge, &index); !s.ok()) return s;
  hypothesis->added = true;
  loop_edges_.push_back(index);
  ++stats_.loops_added;
  ++pending_loops_;
  *urgent = *urgent || graph_.EdgeResidualChi2(index) > options_.optimize_chi2;
  last_closure_travel_m_ = keyframes_.back().travelled_m;
  return Status::Ok();
}

Status BackEnd::SearchLoops(Update* update) {
  const int current = static_cast<int>(keyframes_.size()) - 1;
  const double now = keyframes_.back().travelled_m;
  const bool sparse =
      stats_.loops_added > 0 && travelled_since_closure_m() < options_.loop.sparse_search_within_m;
  std::vector<LoopClosure> closures;
  if (!sparse || current % options_.loop.sparse_search_every == 0)
    closures = loop_closer_.Find(
        keyframes_, poses_, current, travelled_since_closure_m(),
        options_.loop.wide_search_every > 0 && current % options_.loop.wide_search_every == 0);
  stats_.search = loop_closer_.stats();
  // Forget closures too old to vouch for new ones; those never confirmed were inconsistent.
  bool urgent = false;
  const int loops_before = stats_.loops_added;
  std::size_t kept = 0;
  for (Hypothesis& old : recent_) {
    if (now - old.travelled_m <= options_.consistency_window_m) {
      recent_[kept++] = old;
    } else if (Status s = ResolveLone(&old, &urgent); !s.ok()) {
      return s;
    }
  }
  recent_.resize(kept);
  for (const LoopClosure& closure : closures) {
    Hypothesis hypothesis{closure, now, false};
    for (Hypothesis& old : recent_) {
      if (!Consistent(old, hypothesis)) continue;
      if (Status s = AddLoop(&old, &urgent); !s.ok()) return s;
      if (Status s = AddLoop(&hypothesis, &urgent); !s.ok()) return s;
    }
    recent_.push_back(hypothesis);
  }
  update->loops_added = stats_.loops_added - loops_before;
  urgent_pending_ = urgent_pending_ || urgent;
  const int keyframes = static_cast<int>(keyframes_.size());
  const bool spaced = keyframes - keyframes_at_optimization_ >=
                      options_.optimize_spacing * static_cast<double>(keyframes);
  if (spaced && (urgent_pending_ || pending_loops_ >= options_.optimize_every_loops)) {
    // One round: the loop edges it throws out are out of the next optimisation, at most
    // optimize_spacing of the graph later. A second round, as costly as the first, nearly
    // always ran on a long run (most optimisations throw out an edge) for little gain:
    // the Cauchy loss has already down-weighted the edges it throws out.
    if (Status s = Optimize(options_.incremental_max_iterations, 1); !s.ok()) return s;
    update->optimized = true;
  }
  return Status::Ok();
}

Status BackEnd::Optimize(int max_iterations, int max_rounds) {
  pending_loops_ = 0;
  urgent_pending_ = false;
  keyframes_at_optimization_ = static_cast<int>(keyframes_.size());
  // Optimise, throw out the loop edges the result cannot explain, and optimise again
  // without them (at most max_rounds rounds: each round only disables edges).
  for (int round = 0; round < max_rounds; ++round) {
    PoseGraphSummary summary;
    if (Status s = graph_.Optimize(&summary, max_iterations); !s.ok()) return s;
    ++stats_.optimizations;
    stats_.optimization_time_s += summary.time_s;
    stats_.max_optimization_time_s = std::max(stats_.max_optimization_time_s, summary.time_s);
    int disabled = 0;
    for (const int index : loop_edges_) {
      if (!graph_.edge_enabled(index)) continue;
      if (graph_.EdgeResidualChi2(index) > options_.reject_chi2) {
        graph_.SetEdgeEnabled(index, false);
        ++disabled;
      }
    }
    stats_.loops_rejected += disabled;
    if (disabled == 0) break;
  }
  for (std::size_t i = 0; i < keyframes_.size(); ++i) poses_[i] = graph_.NodePose(keyframes_[i].id);
  loop_closer_.InvalidateSubmaps();
  return Status::Ok();
}

double BackEnd::ChainChi2(const PoseGraphEdge& loop) const {
  // Compose the sequential measurements from `from` to `to` with first-order covariance
  // propagation, in `from`'s frame: P ← P·T, Σ ← J_P Σ J_Pᵀ + J_T C J_Tᵀ.
  Pose2 chain;
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (int node = loop.from + 1; node <= loop.to; ++node) {
    const PoseGraphEdge& edge = graph_.edge(sequential_edges_[node]);
    const Pose2& t = edge.T_from_to;
    const double c = std::cos(chain.yaw), s = std::sin(chain.yaw);
    Eigen::Matrix3d j_chain = Eigen::Matrix3d::Identity();
    j_chain(0, 2) = -s * t.x - c * t.y;
    j_chain(1, 2) = c * t.x - s * t.y;
    Eigen::Matrix3d j_step = Eigen::Matrix3d::Identity();
    j_step.topLeftCorner<2, 2>() << c, -s, s, c;
    covariance = j_chain * covariance * j_chain.transpose() +
                 j_step * edge.information.inverse() * j_step.transpose();
    chain = chain * t;
  }
  const Eigen::Vector3d difference(loop.T_from_to.x - chain.x, loop.T_from_to.y - chain.y,
                                   WrapAngle(loop.T_from_to.yaw - chain.yaw));
  const Eigen::Matrix3d total = Symmetric(covariance + loop.information.inverse());
  return difference.dot(total.inverse() * difference);
}

Status BackEnd::ResolveLone(Hypothesis* hypothesis, bool* urgent) {
  if (hypothesis->added) return Status::Ok();
  if (hypothesis->closure.score >= options_.lone_min_score &&
      ChainChi2(hypothesis->closure.edge) <= options_.lone_max_chi2) {
    ++stats_.loops_lone;
    return AddLoop(hypothesis, urgent);
  }
  ++stats_.loops_inconsistent;
  return Status::Ok();
}

Status BackEnd::Finish() {
  // The closures still waiting for a partner get their lone check.
  bool urgent = false;
  for (Hypothesis& hypothesis : recent_)
    if (Status s = ResolveLone(&hypothesis, &urgent); !s.ok()) return s;
  recent_.clear();
  // Once more to convergence, with no iteration cap, when the graph has loops at all:
  // the optimisations during the run may have stopped at their cap.
  if (stats_.loops_added == 0) return Status::Ok();
  return Optimize(0, kFinalRounds);
}

}  // namespace hslam::backend
