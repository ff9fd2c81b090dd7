#ifndef HSLAM_BACKEND_CORRELATIVE_SCAN_MATCHER_H_
#define HSLAM_BACKEND_CORRELATIVE_SCAN_MATCHER_H_

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "frontend/scan_to_map_matcher.h"
#include "mapping/local_distance_map.h"
#include "mapping/occupancy_grid.h"

// Loop-closure verification: a keyframe's scan is matched against a local submap over a
// search window of metres and tens of degrees, exactly, by multi-resolution correlative
// matching with branch and bound (Olson, "Real-time correlative scan matching", ICRA 2009;
// Hess et al., "Real-time loop closure in 2D LIDAR SLAM", ICRA 2016, §V). The result lies
// on the search lattice (grid cells × angular steps); the caller refines it, e.g. with
// RefineCorrelativeMatch below.

namespace hslam::backend {

struct CorrelativeScanMatcherOptions {
  // Half width of the square of translations searched around the centre (metres).
  double linear_window_m = 4.0;
  // Half width of the rotations searched around the centre's heading (radians): ±30°.
  double angular_window_rad = M_PI / 6.0;
  // Hits farther than this from the laser are not used (metres); the farthest point used
  // sets the angular step, r · dθ ≤ resolution (Hess et al. Eq. 7).
  double max_range_m = 10.0;
  // At most this many points are scored (evenly spread over the usable hits).
  int max_points = 400;
  // With fewer usable points the match is refused (kTooFewPoints).
  int min_points = 20;
  // Levels of the search tree: a root node covers 2^(depth-1) × 2^(depth-1) translations.
  int branch_and_bound_depth = 7;
  // Matches whose score (mean cell probability) is below this are rejected; the search
  // prunes every branch that cannot reach it, so rejections are fast. On simulated office
  // submaps true matches score >= 0.70 (99 %), scans from other rooms 0.5 (median) but
  // 10 % above 0.65: look-alike rooms pass, so loop closures need a consistency check too.
  double min_score = 0.65;

  // True when every field is usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

struct CorrelationGridOptions {
  // Near misses score: a cell holds the max over its neighbours of p · exp(-d² / 2σ²), d
  // the distance between the cells (metres); 0 disables. Peaks stay on the walls.
  double smoothing_sigma_m = 0.05;
  // A box wider or taller than this (cells) is clipped around its centre (and further if
  // all levels would exceed 128 MB).
  int max_side_cells = 1024;

  // True when every field is usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

// A dense window of an occupancy grid as 8-bit scores (round(255 · p) of each cell,
// smoothed as the options say), plus its max-pooled coarse levels — Hess et al.'s
// precomputation grids — for the branch-and-bound search. Unknown cells and everything
// outside the window score as the grid's most certainly free cell (p of min_log_odds), the
// lowest value a cell can take. Memory: depth · (side + 4 · window + 2^depth)² bytes
// (7 × 0.7 MB for a 20 m submap, ±4 m, depth 7, 5 cm cells).
class CorrelationGrid {
 public:
  static constexpr int kMaxValue = 255;

  // The options must be valid; invalid options abort.
  explicit CorrelationGrid(const CorrelationGridOptions& options = {});
  CorrelationGrid(const CorrelationGrid&) = delete;
  CorrelationGrid& operator=(const CorrelationGrid&) = delete;

  // Rebuilds the window over the cells of `box` (clipped to max_side_cells), reusing the
  // buffers, for matchers with the options `search` (or a smaller window and depth): its
  // depth sets the levels, its linear window the padding that spares the search any bounds
  // check. Returns the number of known cells; with none, matching reports kEmptyGrid.
  // Invalid search options, or a window too wide to pad at this resolution, abort.
  int Build(const mapping::OccupancyGrid& grid, const mapping::CellBox& box,
            const CorrelativeScanMatcherOptions& search = {});
  // The same over the grid's known bounds; an empty grid gives an empty window.
  int Build(const mapping::OccupancyGrid& grid, const CorrelativeScanMatcherOptions& search = {});

  const CorrelationGridOptions& options() const { return options_; }
  double resolution_m() const { return resolution_m_; }
  const mapping::CellBox& box() const { return box_; }
  int known_cells() const { return known_cells_; }
  int levels() const { return level_count_; }
  // The score (0..kMaxValue) of grid cell `cell` at level `level` (0 is the fine grid):
  // the max of the fine scores over [cell, cell + 2^level) in x and y. A bad level aborts.
  int Value(int level, const mapping::CellIndex& cell) const;

 private:
  friend class CorrelativeScanMatcher;

  // The phases of Build: the window (clipped box, padding, the outside score); the fine
  // scores of the grid's cells (returns the known cells); the near-miss smoothing; the
  // levels' padding; level 0 and the max pyramid above it.
  void SetWindow(const mapping::OccupancyGrid& grid, const mapping::CellBox& box,
                 const CorrelativeScanMatcherOptions& search);
  int FillFine(const mapping::OccupancyGrid& grid);
  void SmoothFine();
  void PadLevels(int levels);
  void FillLevels();

  const CorrelationGridOptions options_;
  double resolution_m_ = 0.05;
  mapping::CellBox box_;
  int width_ = 0;
  int height_ = 0;
  int known_cells_ = 0;
  std::uint8_t outside_value_ = 0;
  // Every level stores window cells [-pad_, width_ + pad_) × [-pad_, height_ + pad_)
  // (relative to box_.min) row-major, so one index serves all levels: pad_ = 2^(levels-1)
  // + 2 · search_cells_ covers every lookup of a search of up to search_cells_ cells.
  int search_cells_ = 0;
  int pad_ = 0;
  int stride_ = 0;
  int rows_ = 0;
  std::vector<std::vector<std::uint8_t>> levels_;  // the first level_count_ in use
  int level_count_ = 0;
  std::vector<float> scratch_;  // smoothing passes
  // Score of each cell value (bits 0-14), for the outside value value_table_outside_.
  std::vector<std::uint8_t> value_table_;
  int value_table_outside_ = -1;
};

enum class CorrelativeMatchStatus {
  kMatched,        // a pose scoring >= min_score was found
  kBelowMinScore,  // no pose of the window reaches min_score
  kTooFewPoints,   // fewer than min_points usable points
  kEmptyGrid,      // the correlation grid has no known cell
};

struct CorrelativeMatchResult {
  CorrelativeMatchStatus status = CorrelativeMatchStatus::kTooFewPoints;
  // The best pose of the search lattice when matched; the search centre otherwise.
  Pose2 pose;
  // Mean score of the points' cells at `pose`, in [0, 1]; 0 unless matched.
  double score = 0.0;
  // Points scored.
  int points = 0;
  // The lattice: translations step by the grid's resolution, rotations by this.
  double angular_step_rad = 0.0;
  // The window searched: the options' clamped to the call's (metres in x and y, radians).
  double linear_window_m = 0.0;
  double angular_window_rad = 0.0;
  // Search-tree nodes (and leaves) scored, for statistics.
  std::int64_t nodes_scored = 0;
  // The pose lies within one lattice step of the edge of the window searched (when
  // matched): a better pose may lie beyond it.
  bool on_window_edge = false;

  bool matched() const { return status == CorrelativeMatchStatus::kMatched; }
};

// Finds the pose in a window around a centre that maximises the mean score of a scan's
// points in a CorrelationGrid. Exact over the lattice: the same best score as scoring
// every candidate (MatchExhaustive), at a small fraction of the cost. Keeps scratch
// buffers between calls, so one matcher must not be used from two threads at once.
class CorrelativeScanMatcher {
 public:
  // The options must be valid; invalid options abort.
  explicit CorrelativeScanMatcher(const CorrelativeScanMatcherOptions& options = {});
  CorrelativeScanMatcher(const CorrelativeScanMatcher&) = delete;
  CorrelativeScanMatcher& operator=(const CorrelativeScanMatcher&) = delete;

  const CorrelativeScanMatcherOptions& options() const { return options_; }

  // The hits of `scan` within max_range_m, in the robot frame (through the mounting), at
  // most max_points of them evenly spread, into *points_robot (its storage reused).
  void SelectPoints(const LaserScan& scan, std::vector<Eigen::Vector2d>* points_robot) const;

  // Searches T_world_robot over center ± linear_window_m in x and y and center.yaw ±
  // angular_window_rad by branch and bound (Hess et al. Algorithm 3, depth first, children
  // best first). The points are used as given (SelectPoints picks them from a scan). The
  // grid must have been built for a window and depth at least this matcher's (else abort).
  // Failures are statuses: too few points, an empty grid, or no pose reaching min_score.
  // `window`, when given, narrows this call's search to at most its half widths (clamped
  // to the options' windows), and the score maximised is the mean score less
  // score_per_m · (distance from the centre) and score_per_rad · |turn from it|: a prior
  // for a caller that knows how far the centre can be off. Of near-equal look-alikes the
  // nearest then wins. The result's score is the chosen pose's own (unpenalised) one.
  // With `excluded`, poses within excluded_m (in x and in y) and excluded_rad of it are
  // left out: the best pose elsewhere, to tell a unique match from a look-alike's.
  struct Window {
    Window() = default;
    Window(double linear, double angular, double per_m = 0.0, double per_rad = 0.0)
        : linear_m(linear), angular_rad(angular), score_per_m(per_m), score_per_rad(per_rad) {}
    double linear_m = 0.0;
    double angular_rad = 0.0;
    double score_per_m = 0.0;
    double score_per_rad = 0.0;
    std::optional<Pose2> excluded;
    double excluded_m = 0.0;
    double excluded_rad = 0.0;
  };
  CorrelativeMatchResult Match(const CorrelationGrid& grid,
                               const std::vector<Eigen::Vector2d>& points_robot,
                               const Pose2& center, const std::optional<Window>& window = {});
  CorrelativeMatchResult Match(const CorrelationGrid& grid, const LaserScan& scan,
                               const Pose2& center);
  // The same search scoring every candidate of the lattice: a reference for tests and
  // tuning, orders of magnitude slower.
  CorrelativeMatchResult MatchExhaustive(const CorrelationGrid& grid,
                                         const std::vector<Eigen::Vector2d>& points_robot,
                                         const Pose2& center,
                                         const std::optional<Window>& window = {});

 private:
  struct Candidate {
    int angle = 0;  // index into the rotated scans
    int x = 0;      // translation offsets, cells
    int y = 0;
    int score = 0;  // sum of the points' values at the candidate's level
    int row = 0;    // its block sums: row `row` of block_sums_ at its level
  };

  // Rotates and discretises the points once per angle; false with `result` filled when the
  // match cannot start.
  bool Prepare(const CorrelationGrid& grid, const std::vector<Eigen::Vector2d>& points_robot,
               const Pose2& center, const std::optional<Window>& window,
               CorrelativeMatchResult* result);
  // Sum of the values of the points of `angle` shifted by (x, y) cells in `cells` (one of
  // the grid's levels), kBlock points at a time, each block's sum into block_sums[b].
  // bound_suffix[b] bounds the sum of the blocks from b on (0 past the last): once the sum
  // so far plus that cannot exceed `bound`, returns that bound (<= `bound`) at once.
  int Score(const std::uint8_t* cells, int angle, int x, int y, int bound, const int* bound_suffix,
            int* block_sums) const;
  void Search(const CorrelationGrid& grid, int level, std::vector<Candidate>* candidates,
              Candidate* best);
  void Finish(const Pose2& center, const Candidate& best, CorrelativeMatchResult* result) const;
  // The search's starting "best": no pose yet (angle -1), with the pruning threshold.
  Candidate NoneFound() const;
  // The prior's penalty (score sum units, rounded down) of the lattice pose nearest the
  // centre among angle `angle` and offsets [x, x + size) × [y, y + size): a lower bound of
  // every such pose's penalty, exact for size 1.
  // Whether the lattice pose (angle, x, y) lies in the window's excluded zone.
  bool Excluded(int angle, int x, int y) const {
    return has_exclusion_ && std::abs(x - excluded_x_) <= excluded_cells_ &&
           std::abs(y - excluded_y_) <= excluded_cells_ &&
           std::abs(angle - excluded_angle_) <= excluded_angles_;
  }
  int Penalty(int angle, int x, int y, int size) const {
    if (penalty_per_cell_ == 0.0 && penalty_per_angle_ == 0.0) return 0;
    const auto nearest = [size](int v) {
      return v > 0 ? v : (v + size - 1 < 0 ? -(v + size - 1) : 0);
    };
    const double dx = nearest(x), dy = nearest(y);
    return static_cast<int>(penalty_per_cell_ * std::sqrt(dx * dx + dy * dy) +
                            penalty_per_angle_ * std::abs(angle - num_angles_ / 2));
  }

  const CorrelativeScanMatcherOptions options_;
  std::vector<Eigen::Vector2d> points_scratch_;
  // For angle a: the grid index of each point that can reach the window, in
  // indices_[a * num_points_ ...] (index_counts_[a] of them), and the summed value of the
  // points that never can (outside_sums_[a]).
  std::vector<int> indices_;
  std::vector<int> index_counts_;
  std::vector<int> outside_sums_;
  int num_points_ = 0;
  int num_angles_ = 0;
  int linear_cells_ = 0;
  int stride_ = 0;  // the grid's row length
  double angular_step_rad_ = 0.0;
  double grid_resolution_ = 0.05;
  int min_sum_ = 0;               // smallest accepted sum of values
  double linear_window_m_ = 0.0;  // the window of this call, within the options' ...
  double angular_window_rad_ = 0.0;
  double penalty_per_cell_ = 0.0;   // the window's prior in sum units per cell of shift ...
  double penalty_per_angle_ = 0.0;  // ... and per angular step
  bool has_exclusion_ = false;
  int excluded_x_ = 0, excluded_y_ = 0, excluded_angle_ = 0;
  int excluded_cells_ = 0, excluded_angles_ = 0;
  std::int64_t nodes_scored_ = 0;
  std::vector<std::vector<Candidate>> children_;  // per level, reused
  // Per level, num_blocks_ block sums per candidate (Candidate::row); the bound suffix of
  // the candidate being expanded (num_blocks_ + 1).
  int num_blocks_ = 0;
  std::vector<std::vector<int>> block_sums_;
  std::vector<int> suffix_;
};

// The fine step after a correlative match (design §9: a correlative match, then Gauss-Newton):
// builds *distance_map over the points' extent at `coarse` (plus a margin for the residual
// error) from `submap` and runs refiner.Refine from `coarse` without a prior. The caller
// decides whether a result that moved far from `coarse` or did not converge is trusted.
frontend::ScanToMapResult RefineCorrelativeMatch(const frontend::ScanToMapMatcher& refiner,
                                                 const mapping::OccupancyGrid& submap,
                                                 const frontend::ScanPoints& points,
                                                 const Pose2& coarse,
                                                 mapping::LocalDistanceMap* distance_map);

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_CORRELATIVE_SCAN_MATCHER_H_
