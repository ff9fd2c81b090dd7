#ifndef HSLAM_BACKEND_BACK_END_H_
#define HSLAM_BACKEND_BACK_END_H_

#include <Eigen/Core>
#include <array>
#include <deque>
#include <string>
#include <vector>

#include "backend/drift_loop_search.h"
#include "backend/keyframe.h"
#include "backend/local_scan_matcher.h"
#include "backend/loop_closure.h"
#include "backend/motion_evidence.h"
#include "backend/pose_graph_2d.h"
#include "core/pose2.h"
#include "core/sensor_data.h"
#include "core/status.h"
#include "frontend/polar_scan.h"
#include "frontend/polar_scan_matcher.h"
#include "frontend/psm_options.h"

// The pose-graph back end of the hybrid pipeline (design §9): keyframes with sequential
// edges whose covariance PSM supplies, loop closures from LoopCloser, a Ceres pose graph
// optimised when the loops ask for it, and the check that throws out loop edges the
// optimised graph cannot explain.

namespace hslam::backend {

struct BackEndOptions {
  // A keyframe is taken once the best particle moved this far since the last one.
  double keyframe_distance_m = 0.5;
  double keyframe_angle_rad = 0.3;
  // Sequential edges: the front end's relative motion, with covariance
  // sequential_covariance_scale · H⁻¹ of a PSM match between the two keyframe scans plus
  // the floor sigmas squared; when PSM fails, floor + per-metre growth.
  frontend::PsmOptions psm;
  double sequential_covariance_scale = 10.0;
  double sequential_floor_sigma_m = 0.01;
  double sequential_floor_sigma_rad = 0.005;
  double sequential_sigma_per_m = 0.05;
  double sequential_sigma_rad_per_m = 0.02;
  // Sequential edges measured by matching the new keyframe's scan against the submap of
  // the keyframes before it, from the best of the front end's motion guesses.
  // The search window covers the fused guesses' uncertainty: this many standard deviations.
  bool local_match = true;
  LocalScanMatcherOptions local;
  double local_window_sigmas = 3.0;
  // Where the sources disagree, the best hypothesis's match must have this much larger a
  // share of inliers than the next one's, or no match decides.
  double local_decisive_share = 0.05;
  // The sources' noise, learned from the local matches.
  MotionEvidenceOptions evidence;
  LoopClosureOptions loop;
  // Loop closure beyond the loop search's reach (its drift bounds: loop.drift_*).
  DriftLoopSearchOptions drift;
  // Geometric consistency: a verified closure enters the graph only once another one,
  // found within consistency_window_m of path before it, agrees with it: both put the
  // newer keyframe within consistency_m (+ consistency_per_m per metre of path between
  // their keyframes) and consistency_rad of the same pose. A look-alike room fools one
  // match; two matches to different submaps rarely agree by chance.
  double consistency_window_m = 6.0;
  double consistency_m = 0.1;
  double consistency_per_m = 0.02;
  double consistency_rad = 0.03;
  // A closure no other one confirmed in its window (or still waiting at the end of the
  // run, as a loop closed in the last metres is) is added all the same when it scores at
  // least lone_min_score and the sequential edges can explain it: its difference from the
  // chain of sequential measurements between its two keyframes has a chi-square below
  // lone_max_chi2 in their compounded covariance plus its own (3 dof; 11.34: 99 %). A
  // look-alike metres off along a short chain fails that; a true closure after a long,
  // drifting loop passes.
  double lone_min_score = 0.66;
  double lone_max_chi2 = 11.34;
  PoseGraphOptions graph;
  // A new loop edge whose chi-square at the current estimate exceeds this starts an
  // optimisation at once; otherwise the graph is optimised every optimize_every_loops
  // loop edges (and at the end).
  double optimize_chi2 = 9.0;
  int optimize_every_loops = 25;
  // After an optimisation the next one (urgent or not) waits for at least this share of
  // the graph's keyframes to be added: a full optimisation costs at least in proportion to
  // the graph, so spacing them in proportion keeps the cost per keyframe from growing with
  // it (0: no spacing). It grows faster on a long run, as loop edges pile up on the laps
  // driven again (5 laps: 7x the time per solve for 3.3x the keyframes); 1.5 % rather
  // than 1 % takes a third off that run's late optimisations, the relation errors on the
  // shared logs unchanged.
  double optimize_spacing = 0.015;
  // Iteration limit of the optimisations during the run (0: graph.max_iterations, which
  // the final one in Finish always uses): the next one continues from where it stopped,
  // and a graph torn between inconsistent closures otherwise takes 30-40 iterations.
  int incremental_max_iterations = 10;
  // After an optimisation, loop edges whose chi-square still exceeds this are disabled as
  // false closures (3 degrees of freedom: 16.3 is the 99.9 % quantile). During the run
  // the next optimisation goes without them; Finish optimises again at once.
  double reject_chi2 = 16.3;

  bool IsValid(std::string* why) const;
};

struct BackEndStats {
  int keyframes = 0;
  int sequential_psm_failures = 0;   // sequential edges with the fallback covariance
  int sequential_local_matches = 0;  // sequential edges from the local match
  int sequential_local_refused = 0;  // local matches that disagreed with the sources
  int sequential_fused = 0;          // sequential edges from the sources' fusion
  int sequential_disagreements = 0;  // keyframes whose sources disagreed
  LoopClosureStats search;
  DriftLoopSearchStats drift;
  int loops_inconsistent = 0;  // verified closures neither confirmed nor explained: dropped
  int loops_lone = 0;          // verified closures added unconfirmed (chain-consistent)
  int loops_added = 0;         // verified closures added to the graph
  int loops_rejected = 0;      // of those, disabled by the chi-square check
  int loops_drift = 0;         // of those added, from the drift search
  int optimizations = 0;
  double optimization_time_s = 0.0;
  double max_optimization_time_s = 0.0;
};

class BackEnd {
 public:
  // The options must be valid; invalid options abort.
  explicit BackEnd(const BackEndOptions& options);
  BackEnd(const BackEnd&) = delete;
  BackEnd& operator=(const BackEnd&) = delete;

  const BackEndOptions& options() const { return options_; }

  // What AddKeyframe did.
  struct Update {
    int loops_added = 0;
    bool optimized = false;
  };

  // Adds a keyframe: the first at `motion` (its pose), later ones at the previous
  // keyframe's estimate times `motion` (the front end's motion since the previous
  // keyframe), with a sequential edge; then searches loop closures and optimises when they
  // ask for it. The scan must outlive the back end. Internal when Ceres fails.
  // `sources`, when given: the motion as each source measured it; with local_match, the
  // edge is then their evidence (see SequentialEdge) and `motion` only what they lack.
  Status AddKeyframe(const LaserScan& scan, int scan_index, const Pose2& motion,
                     Update* update = nullptr, const MotionEvidence::Guesses* sources = nullptr);

  // Resolves the closures still waiting, then optimises to convergence (no iteration cap)
  // when the graph has loop edges.
  Status Finish();

  // Adds a keyframe at `pose` with a given sequential edge from the previous keyframe
  // (null for the first) instead of the one AddKeyframe computes, then searches loops as
  // AddKeyframe does: hslam refine replays an earlier run's sequential edges this way.
  // InvalidInput when the edge does not join the previous keyframe to this one.
  Status AddKeyframeWithEdge(const LaserScan& scan, int scan_index, const Pose2& pose,
                             const PoseGraphEdge* sequential, Update* update = nullptr);

  const std::vector<Keyframe>& keyframes() const { return keyframes_; }
  // The current estimate of every keyframe (optimised after an optimisation).
  const std::vector<Pose2>& poses() const { return poses_; }
  const PoseGraph2D& graph() const { return graph_; }
  const BackEndStats& stats() const { return stats_; }
  // Path travelled since the last accepted loop closure (metres).
  double travelled_since_closure_m() const;

 private:
  Status AddNode(const LaserScan& scan, int scan_index, const Pose2& pose,
                 const PoseGraphEdge* sequential);
  PoseGraphEdge SequentialEdge(const LaserScan& scan, const Pose2& motion,
                               const MotionEvidence::Guesses* sources);
  // The sequential edge from the sources' evidence: the local match from the fused guesses
  // when it agrees with them, else their fusion.
  PoseGraphEdge EvidenceEdge(const LaserScan& scan, const MotionEvidence::Guesses& sources);
  Status SearchLoops(Update* update);
  // Up to max_rounds rounds of optimising and disabling the loop edges that fail
  // reject_chi2; max_iterations as PoseGraph2D::Optimize's.
  Status Optimize(int max_iterations, int max_rounds);
  // A verified closure waiting for (or already with) a consistent partner.
  struct Hypothesis {
    LoopClosure closure;
    double travelled_m = 0.0;  // path at the newer keyframe
    bool added = false;
    bool drift = false;  // from the drift search: confirmed or nothing, and not robust
  };
  // Each keyframe's path through the graph from the newest (metres): along sequential
  // edges, a loop edge counting as none.
  std::vector<double> GraphPaths() const;
  Status SearchDrift(double now, bool* urgent);
  bool Consistent(const Hypothesis& a, const Hypothesis& b) const;
  // The chi-square of the closure against the chain of sequential edges between its nodes.
  double ChainChi2(const PoseGraphEdge& loop) const;
  // An unconfirmed closure leaving the window: added when lone-consistent, else dropped.
  Status ResolveLone(Hypothesis* hypothesis, bool* urgent);
  Status AddLoop(Hypothesis* hypothesis, bool* urgent);

  const BackEndOptions options_;
  PoseGraph2D graph_;
  LoopCloser loop_closer_;
  DriftLoopSearch drift_search_;
  double last_drift_search_m_ = -1e9;
  // Per node: (neighbour, path metres, graph edge index) of its edges.
  struct Link {
    int node;
    double path_m;
    int edge;
  };
  std::vector<std::vector<Link>> links_;
  frontend::PolarScanMatcher psm_;
  LocalScanMatcher local_matcher_;
  MotionEvidence evidence_;
  frontend::PolarScan previous_scan_;
  frontend::PolarScan current_scan_;
  std::vector<Keyframe> keyframes_;
  std::vector<Pose2> poses_;
  // Each keyframe's hits with normals in its robot frame, and the next keyframe's.
  std::vector<OrientedPoints> walls_;
  OrientedPoints next_walls_;
  std::vector<int> loop_edges_;        // graph edge indices of the loop edges
  std::vector<int> sequential_edges_;  // per node: its incoming sequential edge (-1: none)
  std::vector<Hypothesis> recent_;     // closures within consistency_window_m of path
  int pending_loops_ = 0;
  bool urgent_pending_ = false;        // a pending loop edge asked for an optimisation
  int keyframes_at_optimization_ = 0;  // graph size at the last optimisation
  double last_closure_travel_m_ = 0.0;
  BackEndStats stats_;
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_BACK_END_H_
