#ifndef HSLAM_BACKEND_LOCAL_SCAN_MATCHER_H_
#define HSLAM_BACKEND_LOCAL_SCAN_MATCHER_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "backend/correlative_scan_matcher.h"
#include "backend/keyframe.h"
#include "backend/point_line_icp.h"
#include "backend/scan_walls.h"
#include "core/pose2.h"
#include "mapping/occupancy_grid.h"

// The sequential edge's measurement from the evidence: a new keyframe's scan matched
// against the submap of the keyframes just before it (their hits at the graph's current
// poses), from the best of several guesses of its motion (the laser-odometry track, the
// filter, the wheel odometry). A correlative search around the best guess, as wide as the
// guesses' disagreement, then Gauss-Newton on the submap's distance map with the guess
// as a prior: where the submap leaves a direction open (a corridor's axis) the guess
// decides. Scan to submap rather than scan to scan: the walls of the last metres pin the
// heading where one scan a metre back sees only part of them.

namespace hslam::backend {

struct LocalScanMatcherOptions {
  // The submap holds the keyframes within this much path before the new one, at most
  // max_submap_keyframes of them (the nearest in path).
  double submap_travel_m = 15.0;
  int max_submap_keyframes = 30;
  // Hits farther than this from the laser are left out of the submap and the match.
  double max_range_m = 30.0;
  double resolution_m = 0.05;
  // Which neighbouring hits the submap joins by a wall (the correlative search's grid).
  WallGapOptions walls;
  // The correlative search; its window is narrowed per call to the guesses' uncertainty.
  CorrelativeScanMatcherOptions search{1.0, 0.2, 30.0, 300, 20, 5, 0.0};
  // The smallest window searched (metres, radians), whatever the guesses say.
  double min_window_m = 0.15;
  double min_window_rad = 0.03;
  // Point-to-line ICP against the submap's wall points.
  PointLineIcpOptions refinement;
  // The refined scan must fit the submap's walls at least this well (PointLineFit::
  // fit_share: the share of its points on a wall, each counting less the farther off it).
  double min_fit_share = 0.1;
  // Covariance of the measurement: covariance_scale · H⁻¹ of the refinement plus the
  // floor sigmas squared (the Hessian of hundreds of correlated points is over-confident).
  double covariance_scale = 10.0;
  double floor_sigma_m = 0.01;
  double floor_sigma_rad = 0.002;

  bool IsValid(std::string* why) const;
};

struct LocalScanMatch {
  bool ok = false;
  // The new keyframe's pose in the previous keyframe's frame; the covariance of what the
  // submap alone says of it (huge along a direction it leaves open), and the information
  // of the match with the prior.
  Pose2 T_previous_current;
  Eigen::Matrix3d map_covariance = Eigen::Matrix3d::Identity();
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  // How many points fit how closely at the result and at the seed (PointLineFit::fit_share).
  double fit_share = 0.0;
  double seed_fit_share = 0.0;
};

class LocalScanMatcher {
 public:
  explicit LocalScanMatcher(const LocalScanMatcherOptions& options = {});
  LocalScanMatcher(const LocalScanMatcher&) = delete;
  LocalScanMatcher& operator=(const LocalScanMatcher&) = delete;

  const LocalScanMatcherOptions& options() const { return options_; }

  // Builds the submap of `keyframes` (all before the new one) at `poses` and the search
  // grid over where `scan` can land from any of `seeds` (motions from the last keyframe,
  // T_previous_current) within `window_m`. False when the scan or the submap is empty.
  // `walls`: each keyframe's hits with normals in its robot frame (Extract), and the new
  // scan's, `scan_walls`.
  bool Prepare(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
               const std::vector<OrientedPoints>& walls, const LaserScan& scan,
               const OrientedPoints& scan_walls, const std::vector<Pose2>& seeds, double window_m);

  // The hits of `scan` with their normals in its robot frame, as Prepare wants them.
  void ExtractWalls(const LaserScan& scan, OrientedPoints* out) const {
    icp_.Extract(scan, Pose2(), out);
  }

  // Matches the prepared scan: a correlative search from `seed` over ± window_m and
  // ± window_rad (clamped to the options' minimum and maximum), then Gauss-Newton with
  // `seed` as a prior of the given information.
  LocalScanMatch Match(const Pose2& seed, double window_m, double window_rad,
                       const Eigen::Matrix3d& prior_information);

 private:
  void BuildSubmap(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                   const std::vector<OrientedPoints>& walls);
  bool prepared_ = false;
  double ScoreAt(const Pose2& pose) const;

  const LocalScanMatcherOptions options_;
  CorrelativeScanMatcher matcher_;
  CorrelationGrid correlation_;
  PointLineIcp icp_;
  mapping::OccupancyGrid submap_;
  std::vector<Eigen::Vector2d> points_;
  const OrientedPoints* scan_points_ = nullptr;
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_LOCAL_SCAN_MATCHER_H_
