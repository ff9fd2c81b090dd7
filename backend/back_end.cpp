#include "backend/back_end.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <queue>

#include "frontend/motion_fusion.h"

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
  if (!local.IsValid(&inner)) return fail("local: " + inner);
  if (!loop.IsValid(&inner)) return fail("loop: " + inner);
  if (!drift.IsValid(&inner)) return fail("drift: " + inner);
  if (!evidence.IsValid(&inner)) return fail("evidence: " + inner);
  if (!(local_window_sigmas > 0.0 && local_decisive_share >= 0.0 && local_decisive_share <= 1.0))
    return fail("local_window_sigmas must be > 0, local_decisive_share in [0, 1]");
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
    : options_(options),
      graph_(options.graph),
      loop_closer_(options.loop),
      drift_search_(options.drift),
      psm_(options.psm),
      local_matcher_(options.local),
      evidence_(options.evidence) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "BackEnd: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

double BackEnd::travelled_since_closure_m() const {
  return keyframes_.empty() ? 0.0 : keyframes_.back().travelled_m - last_closure_travel_m_;
}

PoseGraphEdge BackEnd::EvidenceEdge(const LaserScan& scan, const MotionEvidence::Guesses& sources) {
  PoseGraphEdge edge;
  edge.from = keyframes_.back().id;
  edge.to = edge.from + 1;
  edge.kind = PoseGraphEdge::kSequential;
  psm_.Prepare(scan, &current_scan_);
  local_matcher_.ExtractWalls(scan, &next_walls_);
  const std::optional<MotionEstimate> fused = evidence_.Fuse(sources);
  const bool agree = evidence_.Agree(sources);
  // The hypotheses the scan judges: the sources' fusion when they agree, else each source.
  std::vector<MotionEstimate> hypotheses;
  if (agree) {
    hypotheses.push_back(*fused);
  } else {
    ++stats_.sequential_disagreements;
    for (int s = 0; s < kMotionSources; ++s)
      if (sources[s])
        hypotheses.push_back(MotionEstimate{
            *sources[s], evidence_.Covariance(static_cast<MotionSource>(s), *sources[s])});
  }
  const double k = options_.local_window_sigmas;
  const auto window_m = [k](const MotionEstimate& h) {
    return k * std::sqrt(std::max(h.covariance(0, 0), h.covariance(1, 1)));
  };
  std::vector<Pose2> seeds;
  double widest = 0.0;
  for (const MotionEstimate& h : hypotheses) {
    seeds.push_back(h.motion);
    widest = std::max(widest, window_m(h));
  }
  // Each hypothesis's match, kept when it agrees with the hypothesis; the best fit wins.
  std::vector<LocalScanMatch> matches;
  if (local_matcher_.Prepare(keyframes_, poses_, walls_, scan, next_walls_, seeds, widest)) {
    for (const MotionEstimate& hypothesis : hypotheses) {
      const LocalScanMatch match = local_matcher_.Match(hypothesis.motion, window_m(hypothesis),
                                                        k * std::sqrt(hypothesis.covariance(2, 2)),
                                                        hypothesis.covariance.inverse());
      if (!match.ok) continue;
      // A match away from its hypothesis must fit clearly better than the hypothesis: the
      // sources' noise is learned where they are right, and their failures are not Gaussian.
      if (frontend::MotionChi2(match.T_previous_current, hypothesis.motion,
                               hypothesis.covariance + match.map_covariance) >
              options_.evidence.noise.outlier_chi2 &&
          match.fit_share < match.seed_fit_share + options_.local_decisive_share) {
        ++stats_.sequential_local_refused;
        continue;
      }
      matches.push_back(match);
    }
  }
  std::optional<LocalScanMatch> best;
  for (const LocalScanMatch& match : matches)
    if (!best || match.fit_share > best->fit_share) best = match;
  // The runner-up: the best fit of the matches that landed elsewhere.
  double runner_up_share = 0.0;
  if (best)
    for (const LocalScanMatch& match : matches)
      if (frontend::MotionChi2(match.T_previous_current, best->T_previous_current,
                               match.map_covariance + best->map_covariance) >
          options_.evidence.noise.outlier_chi2)
        runner_up_share = std::max(runner_up_share, match.fit_share);
  // Sources that agree: the best match, from their fusion.
  if (best && agree) {
    ++stats_.sequential_local_matches;
    evidence_.Observe(sources, MotionEstimate{best->T_previous_current, best->map_covariance});
    edge.T_from_to = best->T_previous_current;
    edge.information = best->information;
    return edge;
  }
  // Sources that disagree: the one that disagreed least often with the verified motions so
  // far, and of equals the wheel odometry, the one source that measures without the laser
  // (the track and the filter both follow laser matches).
  MotionEstimate chosen = agree ? *fused : hypotheses.front();
  if (!agree) {
    constexpr std::array<MotionSource, kMotionSources> kPreference{
        MotionSource::kOdometry, MotionSource::kTrack, MotionSource::kFilter};
    double best_rate = 2.0;
    for (const MotionSource source : kPreference) {
      const int s = static_cast<int>(source);
      if (!sources[s]) continue;
      const double rate = evidence_.OutlierRate(source);
      if (rate < best_rate - options_.evidence.outlier_rate_margin) {
        best_rate = rate;
        chosen = MotionEstimate{*sources[s], evidence_.Covariance(source, *sources[s])};
      }
    }
    if (best) {
      // The match where the walls say something, that source where they do not (a
      // corridor's axis) — when the two agree there.
      if (frontend::MotionChi2(best->T_previous_current, chosen.motion,
                               chosen.covariance + best->map_covariance) <=
          options_.evidence.noise.outlier_chi2) {
        ++stats_.sequential_local_matches;
        const Eigen::Matrix3d match_information = best->map_covariance.inverse();
        const Eigen::Matrix3d source_information = chosen.covariance.inverse();
        const Eigen::Matrix3d information = match_information + source_information;
        edge.T_from_to = frontend::FuseMotions(best->T_previous_current, match_information,
                                               chosen.motion, source_information);
        edge.information = 0.5 * (information + information.transpose());
        return edge;
      }
      // Else the scan overrules the source only when it tells clearly.
      if (best->fit_share >= runner_up_share + options_.local_decisive_share) {
        ++stats_.sequential_local_matches;
        edge.T_from_to = best->T_previous_current;
        edge.information = best->information;
        return edge;
      }
    }
  }
  // No verdict: that source (or the agreeing sources' fusion), as uncertain as the
  // disagreement, so that a loop closure can still move it.
  ++stats_.sequential_fused;
  Eigen::Matrix3d covariance = chosen.covariance;
  for (const MotionEstimate& h : hypotheses) {
    const Eigen::Vector3d d(h.motion.x - chosen.motion.x, h.motion.y - chosen.motion.y,
                            WrapAngle(h.motion.yaw - chosen.motion.yaw));
    covariance += d * d.transpose() / static_cast<double>(hypotheses.size());
  }
  edge.T_from_to = chosen.motion;
  edge.information = covariance.inverse();
  edge.information = 0.5 * (edge.information + edge.information.transpose()).eval();
  return edge;
}

PoseGraphEdge BackEnd::SequentialEdge(const LaserScan& scan, const Pose2& motion,
                                      const MotionEvidence::Guesses* sources) {
  PoseGraphEdge edge;
  edge.from = keyframes_.back().id;
  edge.to = edge.from + 1;
  edge.T_from_to = motion;
  edge.kind = PoseGraphEdge::kSequential;
  if (options_.local_match && sources != nullptr) return EvidenceEdge(scan, *sources);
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
  keyframe.scan = std::make_shared<const LaserScan>(scan);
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
  if (next_walls_.size() == 0 && scan.size() > 0) local_matcher_.ExtractWalls(scan, &next_walls_);
  walls_.push_back(std::move(next_walls_));
  next_walls_.clear();
  links_.emplace_back();
  if (sequential != nullptr) {
    const double path = keyframe.travelled_m - keyframes_.back().travelled_m;
    links_[keyframe.id].push_back({keyframe.id - 1, path, edge_index});
    links_[keyframe.id - 1].push_back({keyframe.id, path, edge_index});
  }
  keyframes_.push_back(keyframe);
  poses_.push_back(pose);
  ++stats_.keyframes;
  return Status::Ok();
}

Status BackEnd::AddKeyframe(const LaserScan& scan, int scan_index, const Pose2& motion,
                            Update* update, const MotionEvidence::Guesses* sources) {
  Update local;
  Update& result = update != nullptr ? *update : local;
  result = Update{};
  if (keyframes_.empty()) {
    psm_.Prepare(scan, &previous_scan_);
    return AddNode(scan, scan_index, motion, nullptr);
  }
  const PoseGraphEdge edge = SequentialEdge(scan, motion, sources);
  if (Status s = AddNode(scan, scan_index, poses_.back() * edge.T_from_to, &edge); !s.ok())
    return s;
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
  PoseGraphEdge edge = hypothesis->closure.edge;
  edge.robust = !hypothesis->drift;
  if (Status s = graph_.AddEdge(edge, &index); !s.ok()) return s;
  links_[edge.from].push_back({edge.to, 0.0, index});
  links_[edge.to].push_back({edge.from, 0.0, index});
  stats_.loops_drift += hypothesis->drift ? 1 : 0;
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
  if (Status s = SearchDrift(now, &urgent); !s.ok()) return s;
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

std::vector<double> BackEnd::GraphPaths() const {
  const int count = static_cast<int>(keyframes_.size());
  std::vector<double> path(count, std::numeric_limits<double>::infinity());
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> queue;
  path[count - 1] = 0.0;
  queue.push({0.0, count - 1});
  while (!queue.empty()) {
    const auto [d, node] = queue.top();
    queue.pop();
    if (d > path[node]) continue;
    for (const Link& link : links_[node]) {
      if (link.edge >= 0 && !graph_.edge_enabled(link.edge)) continue;
      const double next = d + link.path_m;
      if (next < path[link.node]) {
        path[link.node] = next;
        queue.push({next, link.node});
      }
    }
  }
  return path;
}

Status BackEnd::SearchDrift(double now, bool* urgent) {
  if (!options_.drift.enabled || now - last_drift_search_m_ < options_.drift.every_m)
    return Status::Ok();
  last_drift_search_m_ = now;
  const int current = static_cast<int>(keyframes_.size()) - 1;
  const std::optional<LoopClosure> closure = drift_search_.Search(
      keyframes_, poses_, walls_, current, GraphPaths(), options_.loop.drift_m,
      options_.loop.drift_per_m, options_.loop.drift_rad, options_.loop.drift_rad_per_m);
  stats_.drift = drift_search_.stats();
  if (!closure) return Status::Ok();
  Hypothesis hypothesis{*closure, now, false, true};
  for (Hypothesis& old : recent_) {
    if (!Consistent(old, hypothesis)) continue;
    if (Status s = AddLoop(&old, urgent); !s.ok()) return s;
    if (Status s = AddLoop(&hypothesis, urgent); !s.ok()) return s;
  }
  recent_.push_back(hypothesis);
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
  if (!hypothesis->drift && hypothesis->closure.score >= options_.lone_min_score &&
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
