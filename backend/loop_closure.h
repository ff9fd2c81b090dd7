#ifndef HSLAM_BACKEND_LOOP_CLOSURE_H_
#define HSLAM_BACKEND_LOOP_CLOSURE_H_

#include <Eigen/Core>
#include <cstdint>
#include <list>
#include <memory>
#include <string>
#include <vector>

#include "backend/correlative_scan_matcher.h"
#include "backend/internal/match_ridge.h"
#include "backend/keyframe.h"
#include "backend/types.h"
#include "core/pose2.h"
#include "frontend/scan_to_map_matcher.h"
#include "mapping/local_distance_map.h"
#include "mapping/occupancy_grid.h"

// Loop-closure search of the back end (design §9): the keyframes near a new keyframe's
// estimate that the robot left a while ago are candidates; each is verified by matching the
// new keyframe's scan against a submap of the candidate and its neighbours, first over a
// wide window by branch and bound, then by Gauss-Newton on the submap's distance map.

namespace hslam::backend {

struct LoopClosureOptions {
  // A keyframe is a candidate only when the robot travelled at least this far since it
  // (metres of path): nearer ones are the sequential edges' business.
  double min_travel_m = 6.0;
  // Candidates lie within this distance of the new keyframe's estimate; the radius grows
  // with the path travelled since the last accepted closure (drift accumulates), up to
  // max_search_radius_m. The wide search's window covers the largest radius: a candidate
  // that near says the estimate may be that far off (a 180 m corridor loop's end is 5 m off).
  double search_radius_m = 1.5;
  double search_radius_per_m = 0.05;
  double max_search_radius_m = 8.0;
  // Every this many keyframes the wide search also runs over every candidate within
  // max_search_radius_m, whatever the drift since the last closure: that estimate says
  // nothing about the drift relative to a region last seen long ago (0: never).
  int wide_search_every = 4;
  // While the last accepted closure is less than this much path back (metres), only every
  // sparse_search_every-th keyframe is searched: re-driving a mapped stretch, a closure
  // every keyframe adds little but cost (Cartographer samples its constraints likewise).
  double sparse_search_within_m = 3.0;
  int sparse_search_every = 2;
  // At most this many candidates are verified per keyframe, nearest first, from submaps at
  // least this far apart along the path (metres).
  int max_candidates = 2;
  double candidate_spacing_m = 4.0;
  // A candidate's submap holds the keyframes within this path distance of it (metres) and
  // at most max_submap_keyframes of them (nearest in path first).
  double submap_travel_m = 3.0;
  int max_submap_keyframes = 13;
  // The narrow search's submaps are centred on keyframes whose id is a multiple of this
  // (the one nearest the candidate that is still min_travel_m back): the candidates of
  // consecutive keyframes are consecutive old keyframes, and they then share a cached
  // submap (1: one submap per candidate). The wide search uses the candidate's own.
  int submap_stride = 4;
  // Cell size and insertion range of the submaps; submaps are cached (LRU) this many.
  // Each submap holds megabytes of correlation grid (8 of them took the ACES run from
  // 142 to 186 MiB once their grids were kept for reuse) and the cache saves few builds:
  // 3 % of the long run's, 40 % of Intel's, where 8 would save 6 % more.
  double submap_resolution_m = 0.05;
  double submap_max_range_m = 15.0;
  int cached_submaps = 4;
  // Searches: the narrow one while the search radius is at most its linear window, the
  // wide one (metres of drift, ±30°) beyond.
  CorrelativeScanMatcherOptions narrow_search{2.0, 10.0 * M_PI / 180.0, 10.0, 400, 20, 5, 0.62};
  CorrelativeScanMatcherOptions wide_search{8.0, M_PI / 6.0, 10.0, 400, 20, 7, 0.66};
  CorrelationGridOptions correlation_grid;
  // The estimate of a keyframe relative to one `path` metres back along the trajectory is
  // taken to be at most drift_m + drift_per_m · path and drift_rad + drift_rad_per_m · path
  // off: both searches look no farther (within their own windows). The wide window looks
  // metres away for a drift that a long loop builds up; over a short one the only match that
  // far is a look-alike (the office's periodic corridors gave 18 of 40 closures 0.8-10 m
  // off from estimates 0.1 m right).
  double drift_m = 0.5;
  double drift_per_m = 0.05;
  double drift_rad = 0.1;
  double drift_rad_per_m = 0.01;
  // The searches' prior: a match at the edge of that window scores this much less (mean
  // cell score, linear in the distance and the turn), so of near-equal look-alikes the one
  // nearest the estimate wins. In the office the look-alikes beat the true pose by 0.002-0.09.
  double drift_prior_score = 0.1;
  // At least this share of the scan's points, placed at the estimate, must fall on cells
  // the candidate's submap knows, or the candidate is skipped (counted as little_overlap).
  // On the corridor loop every closure the lap's end offered below it was a look-alike
  // metres along the corridor; 0.5 cost ACES a closure (0.037 -> 0.059 m).
  double min_overlap = 0.3;
  // Fine step: Gauss-Newton on the submap's distance map from the lattice match. A
  // refinement that moves farther than this from the lattice pose is refused.
  // No range margin: the submap spans the candidate's neighbours, not just the scans
  // before this one, so walls at the scan's max range do not outrun it.
  frontend::ScanToMapMatcherOptions refinement{300,  10.0, 15,  1e-4, 1e-4, 0.05, 0.05,
                                               0.05, 0.3,  0.3, 0.15, 0.05, 0.0};
  mapping::LocalDistanceMapOptions distance_map;
  double max_refinement_shift_m = 0.15;
  // At least this share of the refined scan's points must lie within the refinement's
  // inlier distance of the submap's walls.
  double min_inlier_fraction = 0.6;
  // Covariance of a loop edge: refinement_covariance_scale · H⁻¹ of the refinement plus
  // the floor sigmas squared (the Hessian of a few hundred beams is over-confident).
  double refinement_covariance_scale = 10.0;
  double floor_sigma_m = 0.03;
  double floor_sigma_rad = 0.01;
  // Ridge test of a match: when the poses keep scoring within ridge_score of the best one
  // for ridge_min_m or more from it (walking ridge_step_m at a time, without a break), along
  // one direction only (a corridor: its walls fit wherever along it), the closure keeps the
  // estimate's place along that direction and says only where across it and how turned the
  // keyframe is; along directions far apart, the match is refused as ambiguous. The corridor
  // loop's start: the lap's end fits the first keyframes' submap within 0.05 of the best
  // score over 1.8 m along the corridor, and the submap's coverage, which ends at the first
  // keyframe, picked the far end of that stretch: 1-2 m off, refused by the match back, the
  // loop left open (0.21-0.39 m ATE over seeds 1-5; with corridor closures 0.04-0.09 m).
  // 0: off.
  double ridge_score = 0.03;
  double ridge_min_m = 0.3;
  double ridge_step_m = 0.1;
  // Matched back: a closure that moves the new keyframe farther than two_way_min_shift_m
  // from its estimate is refused when the candidate's own scan, matched by the narrow
  // search against the new keyframe's submap (the keyframes just before it) from where the
  // closure puts it, lands more than two_way_tolerance_m / _rad away. A submap is one-sided
  // (unknown cells score lowest), so a corridor's look-alike pulls each match towards the
  // other's coverage, the two directions opposite ways; a true match agrees both ways. On
  // the 5-lap corridor-loop run the loop edges left in the graph more than 0.3 m off the
  // ground truth fell from 29 of 591 to 9 of 622. A failed match back refuses nothing:
  // the submap just before a keyframe may not see what the candidate saw. 0 tolerance: off.
  double two_way_min_shift_m = 0.2;
  double two_way_tolerance_m = 0.3;
  double two_way_tolerance_rad = 0.05;

  bool IsValid(std::string* why) const;
};

// Counters of a LoopCloser, for report.json.
struct LoopClosureStats {
  std::int64_t candidates = 0;       // candidates verified
  std::int64_t little_overlap = 0;   // skipped: the submap hardly covers the scan's view
  std::int64_t at_window_edge = 0;   // refused: the best pose lay on the window's edge
  std::int64_t ambiguous = 0;        // refused: poses apart score about as well as the best
  std::int64_t matched = 0;          // passed the branch-and-bound score
  std::int64_t not_converged = 0;    // refinements stopped by the iteration limit (kept)
  std::int64_t moved = 0;            // refused: the refinement moved too far
  std::int64_t few_inliers = 0;      // refused: too few inliers after refinement
  std::int64_t two_way_checks = 0;   // matched back against the new keyframe's submap
  std::int64_t refused_two_way = 0;  // refused: the match back landed elsewhere
  std::int64_t found = 0;            // passed every check: returned as loop edges
  std::int64_t corridor = 0;         // of those, along a corridor: across it and turn only
  std::int64_t submaps_built = 0;    // candidates' submaps (not the match back's)
};

// A verified loop closure: the edge (from the candidate to the new keyframe) and its score.
struct LoopClosure {
  PoseGraphEdge edge;
  double score = 0.0;
  double inlier_fraction = 0.0;
  // A corridor closure (see ridge_score): the corridor's direction in the frame of the
  // edge's `from` keyframe; the edge leaves the place along it to the graph.
  bool corridor = false;
  Eigen::Vector2d along = Eigen::Vector2d::UnitX();
};

class LoopCloser {
 public:
  // The options must be valid; invalid options abort.
  explicit LoopCloser(const LoopClosureOptions& options = {});
  LoopCloser(const LoopCloser&) = delete;
  LoopCloser& operator=(const LoopCloser&) = delete;

  const LoopClosureOptions& options() const { return options_; }
  const LoopClosureStats& stats() const { return stats_; }

  // The search radius after `travelled_since_closure_m` metres without a closure.
  double SearchRadius(double travelled_since_closure_m) const;

  // Loop closures of keyframe `current` (the last of `keyframes`) with older keyframes,
  // given every keyframe's current estimate (poses[i] of keyframes[i]) and the path
  // travelled since the last accepted closure. Verified, not yet checked against the graph.
  // With `wide`, the wide search runs over every candidate within max_search_radius_m.
  std::vector<LoopClosure> Find(const std::vector<Keyframe>& keyframes,
                                const std::vector<Pose2>& poses, int current,
                                double travelled_since_closure_m, bool wide = false);

  // Submaps are built in their centre keyframe's frame from relative poses; after an
  // optimisation has moved the keyframes relative to each other they must be rebuilt.
  void InvalidateSubmaps();

 private:
  struct Submap {
    int center = 0;
    bool wide = false;
    mapping::OccupancyGrid grid;
    std::unique_ptr<CorrelationGrid> correlation;
  };

  std::vector<int> Candidates(const std::vector<Keyframe>& keyframes,
                              const std::vector<Pose2>& poses, int current, double radius) const;
  const Submap& SubmapAt(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                         int center, bool wide);
  // Inserts the keyframes around submap->center into its (empty) grid and rebuilds its
  // correlation grid in place for its search.
  void FillSubmap(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                  Submap* submap);
  // Mean correlation score of points_ at `pose` in the submap's frame.
  double ScoreAt(const Submap& submap, const Pose2& pose) const;
  // The plateau around the best pose `best` within reach_m (ridge_score; a peak when off).
  internal::Ridge RidgeAround(const Submap& submap, const Pose2& best, double reach_m) const;
  // Matches `keyframe`'s scan against `submap` from T_center_keyframe; counts into `stats`.
  // `path_m` (the path between the two keyframes; < 0 for the match back: no such
  // conditions) bounds the search window by the drift options and asks for min_overlap.
  bool Verify(const Submap& submap, const Keyframe& keyframe, const Pose2& T_center_keyframe,
              bool wide, double path_m, LoopClosure* closure, LoopClosureStats* stats);
  // True unless candidate j's scan, matched back against the submap of keyframe `current`
  // (built once per Find: `own_built`), lands away from where `closure` puts it.
  bool AgreesBack(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                  int current, int j, const LoopClosure& closure, bool* own_built);

  const LoopClosureOptions options_;
  CorrelativeScanMatcher narrow_matcher_;
  CorrelativeScanMatcher wide_matcher_;
  frontend::ScanToMapMatcher refiner_;
  mapping::LocalDistanceMap distance_map_;
  std::list<Submap> submaps_;  // most recently used first
  // Correlation grids of evicted or invalidated submaps, rebuilt in place for the next
  // ones (submaps_ and these hold at most cached_submaps together): fresh, a wide
  // search's levels (megabytes) cost more in page faults and zeroing than the build
  // itself, and an optimisation invalidates every submap.
  std::vector<std::unique_ptr<CorrelationGrid>> spare_correlations_;
  // The new keyframe's submap for the match back: outside the cache, since a submap centred
  // on the newest keyframe lacks the keyframes after it that a later search would expect.
  Submap own_;
  std::vector<Eigen::Vector2d> points_;
  frontend::ScanPoints refine_points_;
  LoopClosureStats stats_;
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_LOOP_CLOSURE_H_
