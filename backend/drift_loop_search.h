#ifndef HSLAM_BACKEND_DRIFT_LOOP_SEARCH_H_
#define HSLAM_BACKEND_DRIFT_LOOP_SEARCH_H_

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "backend/correlative_scan_matcher.h"
#include "backend/keyframe.h"
#include "backend/loop_closure.h"
#include "backend/point_line_icp.h"
#include "backend/scan_walls.h"
#include "mapping/occupancy_grid.h"

// Loop closure at any drift: when the robot may be metres and tens of degrees off the part
// of the map it comes back to (the drift the graph's path to that part allows), the last
// metres of its trajectory, as one rigid chunk of keyframe scans, are searched against the
// old keyframes around it by branch and bound over the whole window the drift allows, any
// heading if need be, on a coarse grid; the best pose must stand out (no other pose
// elsewhere scores about as well: a corridor or a look-alike room does not close a loop),
// and point-to-line ICP of the chunk against the old walls refines it. A chunk of metres
// of scans is far more distinctive than one scan, and one search covers every candidate.

namespace hslam::backend {

struct DriftLoopSearchOptions {
  bool enabled = true;
  // Searches only where the drift bound to some old keyframe exceeds this (metres): nearer
  // ones are the narrow loop search's.
  double min_reach_m = 2.0;
  // At most one search per this much path (metres).
  double every_m = 3.0;
  // The chunk: the keyframes within this much path before the new one (itself included),
  // at most max_chunk_keyframes; hits up to max_range_m, at most max_points searched.
  double chunk_travel_m = 20.0;
  int max_chunk_keyframes = 40;
  double max_range_m = 20.0;
  int max_points = 400;
  // Old keyframes: at least this much graph path beyond the chunk.
  double min_gap_m = 20.0;
  // The coarse grid of the search, and its window's caps.
  double resolution_m = 0.2;
  double max_window_m = 40.0;
  int branch_and_bound_depth = 7;
  // Beyond this heading window the search tries only the turns at which the chunk's wall
  // directions line up with the old walls' (peaks of the correlation of their histograms
  // at least min_rotation_peak of the strongest, at most max_rotations), each ± this.
  double rotation_window_rad = 0.05;
  double min_rotation_peak = 0.3;
  int max_rotations = 8;
  // The best pose must score at least min_score (mean cell probability), and every pose
  // farther than distinct_m or distinct_rad from it at least distinct_score less.
  double min_score = 0.25;
  double distinct_score = 0.03;
  double distinct_m = 1.5;
  double distinct_rad = 0.15;
  // Refinement of the chunk against the old walls, and its checks.
  PointLineIcpOptions refinement;
  double min_inlier_fraction = 0.3;
  int min_correspondences = 100;
  double max_refinement_shift_m = 0.6;
  // The refined position is a corridor's when its variance along one direction exceeds
  // the other's by more than 1 / corridor_ratio.
  double corridor_ratio = 0.05;
  // Covariance of the edge: covariance_scale · H⁻¹ of the refinement plus the floors².
  double covariance_scale = 10.0;
  double floor_sigma_m = 0.05;
  double floor_sigma_rad = 0.01;
  WallGapOptions walls;

  bool IsValid(std::string* why) const;
};

struct DriftLoopSearchStats {
  std::int64_t searches = 0;
  std::int64_t below_score = 0;
  std::int64_t ambiguous = 0;
  std::int64_t refused_refinement = 0;
  std::int64_t corridor = 0;
  std::int64_t found = 0;
  double time_s = 0.0;
};

class DriftLoopSearch {
 public:
  explicit DriftLoopSearch(const DriftLoopSearchOptions& options = {});
  DriftLoopSearch(const DriftLoopSearch&) = delete;
  DriftLoopSearch& operator=(const DriftLoopSearch&) = delete;

  const DriftLoopSearchOptions& options() const { return options_; }
  const DriftLoopSearchStats& stats() const { return stats_; }

  // A closure of keyframe `current` (the last) with the old keyframes, given each
  // keyframe's graph path from it (`graph_path_m`, metres) and the drift allowed per metre
  // of that path (drift_m + drift_per_m · path, drift_rad + drift_rad_per_m · path).
  // `walls`: each keyframe's hits with normals in its robot frame.
  std::optional<LoopClosure> Search(const std::vector<Keyframe>& keyframes,
                                    const std::vector<Pose2>& poses,
                                    const std::vector<OrientedPoints>& walls, int current,
                                    const std::vector<double>& graph_path_m, double drift_m,
                                    double drift_per_m, double drift_rad, double drift_rad_per_m);

 private:
  const DriftLoopSearchOptions options_;
  CorrelativeScanMatcherOptions search_options_;
  CorrelativeScanMatcher matcher_;
  CorrelationGrid correlation_;
  PointLineIcp icp_;
  std::vector<Eigen::Vector2d> points_;
  OrientedPoints chunk_;
  DriftLoopSearchStats stats_;
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_DRIFT_LOOP_SEARCH_H_
