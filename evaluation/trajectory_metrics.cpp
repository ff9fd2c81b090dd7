// Trajectory errors against a ground truth (the simulator's): the absolute trajectory error
// after a rigid alignment and the relative pose error, as defined by Sturm et al., "A
// benchmark for the evaluation of RGB-D SLAM systems" (IROS 2012), restricted to SE(2).
// The alignment is the least-squares rigid motion of Umeyama, "Least-squares estimation
// of transformation parameters between two point patterns" (PAMI 1991), without scale.
#include "evaluation/trajectory_metrics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace hslam::evaluation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegPerRad = 180.0 / M_PI;

bool EarlierThan(const StampedPose& a, const StampedPose& b) { return a.time_s < b.time_s; }

ErrorSummary Summarize(std::vector<double> errors) {
  ErrorSummary summary;
  summary.count = static_cast<int>(errors.size());
  if (errors.empty()) {
    summary.rmse = summary.mean = summary.median = summary.max = kNaN;
    return summary;
  }
  const double n = static_cast<double>(errors.size());
  double sum = 0.0;
  double sum_sq = 0.0;
  for (const double e : errors) {
    sum += e;
    sum_sq += e * e;
    summary.max = std::max(summary.max, e);
  }
  summary.mean = sum / n;
  summary.rmse = std::sqrt(sum_sq / n);
  const size_t half = errors.size() / 2;
  std::nth_element(errors.begin(), errors.begin() + half, errors.end());
  summary.median = errors[half];
  if (errors.size() % 2 == 0) {
    // The lower middle value is the largest of the elements before `half`.
    const double lower = *std::max_element(errors.begin(), errors.begin() + half);
    summary.median = 0.5 * (lower + summary.median);
  }
  return summary;
}

// Estimated poses paired with the nearest ground-truth pose, in the estimate's time order.
struct MatchedPoses {
  std::vector<Pose2> estimate;
  std::vector<Pose2> groundtruth;
  int estimated_poses = 0;
  int unmatched = 0;
};

MatchedPoses MatchByTime(const Trajectory& estimate, const Trajectory& groundtruth,
                         double max_time_difference_s) {
  const TimeSortedTrajectory sorted_estimate(estimate);
  const TimeSortedTrajectory sorted_groundtruth(groundtruth);
  MatchedPoses matched;
  matched.estimated_poses = static_cast<int>(estimate.size());
  matched.estimate.reserve(estimate.size());
  matched.groundtruth.reserve(estimate.size());
  for (const StampedPose& stamped : sorted_estimate.poses()) {
    const StampedPose* truth = sorted_groundtruth.Nearest(stamped.time_s, max_time_difference_s);
    if (truth == nullptr) {
      ++matched.unmatched;
      continue;
    }
    matched.estimate.push_back(stamped.pose);
    matched.groundtruth.push_back(truth->pose);
  }
  return matched;
}

// T_groundtruth_estimate minimising Σ |T·p_i − g_i|² over the matched positions.
Pose2 AlignRigidly(const std::vector<Pose2>& estimate, const std::vector<Pose2>& groundtruth) {
  const Eigen::Index n = static_cast<Eigen::Index>(estimate.size());
  // Dynamic-size on purpose: with Matrix2Xd, GCC 12 reports a false -Wstringop-overread
  // inside Eigen's umeyama (fixed 2-vectors copied into the 3x3 result).
  Eigen::MatrixXd source(2, n);
  Eigen::MatrixXd target(2, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    source.col(i) = estimate[i].translation();
    target.col(i) = groundtruth[i].translation();
  }
  const Eigen::Matrix3d T = Eigen::umeyama(source, target, /*with_scaling=*/false);
  return Pose2(T(0, 2), T(1, 2), std::atan2(T(1, 0), T(0, 0)));
}

}  // namespace

TimeSortedTrajectory::TimeSortedTrajectory(const Trajectory& trajectory) : sorted_(&trajectory) {
  if (!std::is_sorted(trajectory.begin(), trajectory.end(), EarlierThan)) {
    sorted_copy_ = trajectory;
    std::stable_sort(sorted_copy_.begin(), sorted_copy_.end(), EarlierThan);
    sorted_ = &sorted_copy_;
  }
}

const StampedPose* TimeSortedTrajectory::Nearest(double time_s, double max_difference_s) const {
  const Trajectory& poses = *sorted_;
  // First pose at or after time_s; the nearest is it or the one before it.
  const auto after =
      std::lower_bound(poses.begin(), poses.end(), time_s,
                       [](const StampedPose& pose, double t) { return pose.time_s < t; });
  const StampedPose* best = nullptr;
  double best_difference_s = std::numeric_limits<double>::infinity();
  if (after != poses.begin()) {
    best = &*(after - 1);
    best_difference_s = time_s - best->time_s;
  }
  if (after != poses.end() && after->time_s - time_s < best_difference_s) {
    best = &*after;
    best_difference_s = after->time_s - time_s;
  }
  return best_difference_s <= max_difference_s ? best : nullptr;
}

bool TrajectoryMetricOptions::IsValid(std::string* why) const {
  if (!(max_time_difference_s >= 0.0) || !std::isfinite(max_time_difference_s)) {
    *why = "max_time_difference_s must be finite and >= 0";
    return false;
  }
  if (!(rpe_delta_m >= 0.0) || !std::isfinite(rpe_delta_m)) {
    *why = "rpe_delta_m must be finite and >= 0";
    return false;
  }
  return true;
}

AteResult ComputeAte(const Trajectory& estimate, const Trajectory& groundtruth,
                     const TrajectoryMetricOptions& options) {
  const MatchedPoses matched = MatchByTime(estimate, groundtruth, options.max_time_difference_s);
  AteResult result;
  result.estimated_poses = matched.estimated_poses;
  result.unmatched = matched.unmatched;
  const size_t n = matched.estimate.size();
  if (n < 2) {
    // One point fixes no rotation: report nothing rather than a meaningless alignment.
    result.position_error_m = Summarize({});
    result.heading_error_deg = Summarize({});
    return result;
  }
  result.T_groundtruth_estimate = AlignRigidly(matched.estimate, matched.groundtruth);
  std::vector<double> position_errors_m;
  std::vector<double> heading_errors_deg;
  position_errors_m.reserve(n);
  heading_errors_deg.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    const Pose2 aligned = result.T_groundtruth_estimate * matched.estimate[i];
    const Pose2& truth = matched.groundtruth[i];
    position_errors_m.push_back(std::hypot(aligned.x - truth.x, aligned.y - truth.y));
    heading_errors_deg.push_back(std::abs(WrapAngle(aligned.yaw - truth.yaw)) * kDegPerRad);
  }
  result.position_error_m = Summarize(std::move(position_errors_m));
  result.heading_error_deg = Summarize(std::move(heading_errors_deg));
  return result;
}

RpeResult ComputeRpe(const Trajectory& estimate, const Trajectory& groundtruth,
                     const TrajectoryMetricOptions& options) {
  const MatchedPoses matched = MatchByTime(estimate, groundtruth, options.max_time_difference_s);
  RpeResult result;
  result.estimated_poses = matched.estimated_poses;
  result.unmatched = matched.unmatched;
  const size_t n = matched.estimate.size();
  // Distance travelled along the ground truth up to each matched pose.
  std::vector<double> travelled_m(n, 0.0);
  for (size_t k = 1; k < n; ++k) {
    travelled_m[k] =
        travelled_m[k - 1] + std::hypot(matched.groundtruth[k].x - matched.groundtruth[k - 1].x,
                                        matched.groundtruth[k].y - matched.groundtruth[k - 1].y);
  }
  std::vector<double> translation_errors_m;
  std::vector<double> rotation_errors_deg;
  size_t j = 0;
  for (size_t i = 0; i + 1 < n; ++i) {
    // travelled_m is non-decreasing, so j only moves forward: O(n) over all pairs.
    j = std::max(j, i + 1);
    if (options.rpe_delta_m > 0.0) {
      while (j < n && travelled_m[j] - travelled_m[i] < options.rpe_delta_m) ++j;
      if (j == n) break;
    }
    const Pose2 truth_motion = Between(matched.groundtruth[i], matched.groundtruth[j]);
    const Pose2 estimated_motion = Between(matched.estimate[i], matched.estimate[j]);
    const Pose2 error = Between(truth_motion, estimated_motion);
    translation_errors_m.push_back(error.Norm());
    rotation_errors_deg.push_back(std::abs(error.yaw) * kDegPerRad);
  }
  result.translation_error_m = Summarize(std::move(translation_errors_m));
  result.rotation_error_deg = Summarize(std::move(rotation_errors_deg));
  return result;
}

}  // namespace hslam::evaluation
