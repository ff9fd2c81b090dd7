#ifndef HSLAM_BACKEND_SCAN_ALIGNMENT_H_
#define HSLAM_BACKEND_SCAN_ALIGNMENT_H_

#include <string>
#include <vector>

#include "core/log_source.h"
#include "core/sensor_data.h"
#include "core/trajectory_io.h"

// A final local alignment pass of the hybrid pipeline. Once every scan is placed relative
// to its corrected keyframes, each scan is refined against the line fits ("surfels") of
// the end points of the scans just before and after it, at their placed poses
// (point-to-line Gauss-Newton, as in the point-to-line ICP of Censi, ICRA 2008), with the
// placed pose as a prior. A scan is so matched against a few dozen neighbours at once
// instead of one reference scan: the local noise of the laser track shrinks, while what
// the loop closures fixed stays (the window is local, the prior keeps open directions).

namespace hslam::backend {

struct ScanAlignmentOptions {
  // Whether RunHybridSlam runs the pass.
  bool enabled = true;
  // Rounds of (refine every scan against its neighbours, then move them all).
  int passes = 1;
  // Each scan is matched against this many scans before it and after it.
  int window_scans = 10;
  // Hits farther than this from the laser are not used (metres).
  double max_range_m = 9.0;
  // Cells of the end-point sums (metres); a line is fitted to a cell's 3×3 block.
  double cell_m = 0.1;
  // A block holds a line with at least this many points and an eigenvalue ratio
  // λ_min / λ_max of at most max_line_ratio.
  int min_line_points = 5;
  double max_line_ratio = 0.1;
  // Gauss-Newton iterations and the step below which it stops (metres, radians).
  int max_iterations = 10;
  double min_step_m = 5e-4;
  double min_step_rad = 5e-4;
  // Point-to-line residuals above this get Huber weights; above max_residual_m the point
  // is left out (metres).
  double huber_m = 0.1;
  double max_residual_m = 0.2;
  // Standard deviation of one point-to-line residual (metres) and of the placed pose as
  // a prior (metres, radians): they weigh the neighbours against the laser track.
  double point_sigma_m = 0.05;
  double prior_sigma_m = 0.02;
  double prior_sigma_rad = 0.01;
  // A correction is applied when the match converged, moved the scan less than these
  // (metres, radians), and at least min_inlier_share of its points found a line.
  double max_correction_m = 0.5;
  double max_correction_rad = 0.1;
  double min_inlier_share = 0.3;

  // True when every field is usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

struct ScanAlignmentStats {
  int aligned = 0;   // corrections applied (over all passes)
  int rejected = 0;  // matches refused
  double seconds = 0.0;
};

// Refines `trajectory` in place: the i-th scan of `log` was taken at (*trajectory)[i] (only
// the first min(counts) are used; the log is replayed once per pass, and only the window's
// scans are kept). The options must be valid (checked by the caller, as
// HybridSlamOptions::IsValid does). Memory is bounded by the window, not by the map:
// the sums live in a square of cells addressed modulo its side. An empty trajectory, or
// disabled options, leave it as is. Errors are the log reader's.
Status AlignScansToNeighbours(const LogSource& log, const ScanAlignmentOptions& options,
                              Trajectory* trajectory, ScanAlignmentStats* stats = nullptr);
inline void AlignScansToNeighbours(const std::vector<const LaserScan*>& scans,
                                   const ScanAlignmentOptions& options, Trajectory* trajectory,
                                   ScanAlignmentStats* stats = nullptr) {
  AlignScansToNeighbours(ScanListSource(scans), options, trajectory, stats);
}

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_SCAN_ALIGNMENT_H_
