#ifndef HSLAM_EVALUATION_TRAJECTORY_METRICS_H_
#define HSLAM_EVALUATION_TRAJECTORY_METRICS_H_

#include <string>

#include "core/pose2.h"
#include "core/trajectory_io.h"

namespace hslam::evaluation {

// Nearest-timestamp lookup into a trajectory, shared by the relation metric and ATE/RPE.
// Uses the trajectory in place when it is already time-sorted, else a sorted copy; the
// trajectory passed in must outlive this object.
class TimeSortedTrajectory {
 public:
  explicit TimeSortedTrajectory(const Trajectory& trajectory);
  TimeSortedTrajectory(const TimeSortedTrajectory&) = delete;
  TimeSortedTrajectory& operator=(const TimeSortedTrajectory&) = delete;

  // The pose whose timestamp is nearest to `time_s` (the earlier one on a tie), or nullptr
  // when none lies within `max_difference_s`. O(log n).
  const StampedPose* Nearest(double time_s, double max_difference_s) const;
  const Trajectory& poses() const { return *sorted_; }

 private:
  Trajectory sorted_copy_;  // empty when the input was already sorted
  const Trajectory* sorted_;
};

// Order statistics of a set of non-negative errors; all NaN when `count` is 0.
struct ErrorSummary {
  int count = 0;
  double rmse = 0.0;
  double mean = 0.0;
  double median = 0.0;  // mean of the two middle values for an even count
  double max = 0.0;
};

struct TrajectoryMetricOptions {
  // An estimated pose is paired with the ground-truth pose of nearest timestamp within this
  // tolerance. The simulator writes ground truth at the scan times, so exact stamps match;
  // 0.05 s is half a period of a 10 Hz laser, so no estimate can take a neighbour's pose.
  double max_time_difference_s = 0.05;
  // RPE pairs each matched pose i with the first later matched pose j whose ground truth
  // lies at least this far along the ground-truth path (metres travelled from i). 0 pairs
  // consecutive matched poses instead.
  double rpe_delta_m = 1.0;

  bool IsValid(std::string* why) const;
};

// Absolute trajectory error after a rigid SE(2) alignment (rotation + translation, no
// scale; Umeyama 1991 on the matched xy positions) of the estimate onto the ground truth.
struct AteResult {
  int estimated_poses = 0;         // poses in the estimate
  int unmatched = 0;               // estimated poses with no ground truth within the tolerance
  Pose2 T_groundtruth_estimate;    // the alignment applied to the estimate
  ErrorSummary position_error_m;   // |aligned.xy − groundtruth.xy|
  ErrorSummary heading_error_deg;  // |wrap(aligned.yaw − groundtruth.yaw)|
};

// Relative pose error over pairs (i, j) chosen by rpe_delta_m: with E = (G_i⁻¹·G_j)⁻¹ ·
// (P_i⁻¹·P_j), translational |E.xy| and rotational |E.yaw|. Unaffected by any global
// alignment, so none is applied.
struct RpeResult {
  int estimated_poses = 0;
  int unmatched = 0;                 // as in AteResult
  ErrorSummary translation_error_m;  // count = pairs evaluated
  ErrorSummary rotation_error_deg;
};

// Both need at least two matched poses: with fewer, the summaries have count 0 and NaN
// values (and ATE's alignment is the identity). Never fail otherwise; options must be
// valid.
AteResult ComputeAte(const Trajectory& estimate, const Trajectory& groundtruth,
                     const TrajectoryMetricOptions& options = {});
RpeResult ComputeRpe(const Trajectory& estimate, const Trajectory& groundtruth,
                     const TrajectoryMetricOptions& options = {});

}  // namespace hslam::evaluation

#endif  // HSLAM_EVALUATION_TRAJECTORY_METRICS_H_
