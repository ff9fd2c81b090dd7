#include "backend/local_scan_matcher.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "backend/scan_walls.h"

namespace hslam::backend {
namespace {

mapping::OccupancyGridOptions SubmapOptions(const LocalScanMatcherOptions& options) {
  mapping::OccupancyGridOptions grid;
  grid.resolution_m = options.resolution_m;
  grid.max_range_m = options.max_range_m;
  return grid;
}

}  // namespace

bool LocalScanMatcherOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  std::string inner;
  if (!(submap_travel_m > 0.0 && max_submap_keyframes >= 1))
    return fail("submap_travel_m must be > 0 and max_submap_keyframes >= 1");
  if (!(max_range_m > 0.0 && resolution_m > 0.0))
    return fail("max_range_m and resolution_m must be > 0");
  if (!search.IsValid(&inner)) return fail("search: " + inner);
  if (!(min_window_m > 0.0 && min_window_rad > 0.0))
    return fail("min_window_m and min_window_rad must be > 0");
  if (!refinement.IsValid(&inner)) return fail("refinement: " + inner);
  if (!(min_fit_share >= 0.0 && min_fit_share <= 1.0))
    return fail("min_fit_share must be in [0, 1]");
  if (!(covariance_scale > 0.0 && floor_sigma_m > 0.0 && floor_sigma_rad > 0.0))
    return fail("covariance_scale and the floor sigmas must be > 0");
  return true;
}

LocalScanMatcher::LocalScanMatcher(const LocalScanMatcherOptions& options)
    : options_(options),
      matcher_(options.search),
      icp_(options.refinement),
      submap_(SubmapOptions(options)) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "LocalScanMatcher: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

void LocalScanMatcher::BuildSubmap(const std::vector<Keyframe>& keyframes,
                                   const std::vector<Pose2>& poses,
                                   const std::vector<OrientedPoints>& walls) {
  submap_ = mapping::OccupancyGrid(SubmapOptions(options_));
  icp_.ClearReference();
  const int last = static_cast<int>(keyframes.size()) - 1;
  const Pose2 T_previous_world = poses[last].Inverse();
  int used = 0;
  for (int k = last; k >= 0 && used < options_.max_submap_keyframes; --k, ++used) {
    if (keyframes[last].travelled_m - keyframes[k].travelled_m > options_.submap_travel_m) break;
    const LaserScan& scan = *keyframes[k].scan;
    icp_.AddReference(walls[k], T_previous_world * poses[k]);
    InsertScanWalls(scan, T_previous_world * poses[k], options_.max_range_m, options_.walls,
                    &submap_);
  }
  icp_.BuildIndex();
}

double LocalScanMatcher::ScoreAt(const Pose2& pose) const {
  if (points_.empty()) return 0.0;
  int sum = 0;
  for (const Eigen::Vector2d& p : points_)
    sum += correlation_.Value(0, submap_.WorldToCell(pose * p));
  return static_cast<double>(sum) / (CorrelationGrid::kMaxValue * points_.size());
}

bool LocalScanMatcher::Prepare(const std::vector<Keyframe>& keyframes,
                               const std::vector<Pose2>& poses,
                               const std::vector<OrientedPoints>& walls, const LaserScan& scan,
                               const OrientedPoints& scan_walls, const std::vector<Pose2>& seeds,
                               double window_m) {
  prepared_ = false;
  if (keyframes.empty() || seeds.empty()) return false;
  BuildSubmap(keyframes, poses, walls);
  scan_points_ = &scan_walls;
  matcher_.SelectPoints(scan, &points_);
  if (static_cast<int>(points_.size()) < options_.search.min_points) return false;
  // The box the search can reach: the points at every seed, padded by the window.
  Eigen::Vector2d box_lo = seeds[0].translation(), box_hi = box_lo;
  for (const Pose2& seed : seeds) {
    for (const Eigen::Vector2d& p : points_) {
      const Eigen::Vector2d q = seed * p;
      box_lo = box_lo.cwiseMin(q);
      box_hi = box_hi.cwiseMax(q);
    }
  }
  // A metre beyond the translation window (kBoxMarginM) for what the turns move; points
  // farther out read the grid's outside value.
  constexpr double kBoxMarginM = 1.0;
  const double pad =
      std::clamp(window_m, options_.min_window_m, options_.search.linear_window_m) + kBoxMarginM;
  const mapping::CellBox box{submap_.WorldToCell(box_lo.array() - pad),
                             submap_.WorldToCell(box_hi.array() + pad)};
  if (correlation_.Build(submap_, box, options_.search) == 0) return false;
  prepared_ = true;
  return true;
}

LocalScanMatch LocalScanMatcher::Match(const Pose2& seed, double window_m, double window_rad,
                                       const Eigen::Matrix3d& prior_information) {
  LocalScanMatch result;
  if (!prepared_) return result;
  const double linear_m =
      std::clamp(window_m, options_.min_window_m, options_.search.linear_window_m);
  const double angular_rad =
      std::clamp(window_rad, options_.min_window_rad, options_.search.angular_window_rad);
  const CorrelativeScanMatcher::Window window{linear_m, angular_rad, 0.05 / linear_m,
                                              0.05 / angular_rad};
  const CorrelativeMatchResult coarse = matcher_.Match(correlation_, points_, seed, window);
  if (!coarse.matched()) return result;

  // With the seed as prior: where the submap leaves a direction open, the seed decides.
  const PointLineIcpResult fine = icp_.Align(*scan_points_, coarse.pose, seed, prior_information);
  result.fit_share = icp_.Evaluate(*scan_points_, fine.pose).fit_share;
  result.seed_fit_share = icp_.Evaluate(*scan_points_, seed).fit_share;
  result.T_previous_current = fine.pose;
  if (fine.correspondences == 0 || result.fit_share < options_.min_fit_share) return result;

  // What the map alone says, made honest (the Hessian of hundreds of correlated points is
  // over-confident); a direction it leaves open gets a huge variance.
  const Eigen::Matrix3d& map_information = fine.information;
  Eigen::Matrix3d damped = map_information;
  damped.diagonal().array() += 1e-9 * (map_information.trace() + 1.0);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(damped);
  if (ldlt.info() != Eigen::Success) return result;
  Eigen::Matrix3d covariance = options_.covariance_scale * ldlt.solve(Eigen::Matrix3d::Identity());
  covariance = 0.5 * (covariance + covariance.transpose()).eval();
  covariance.diagonal() += Eigen::Vector3d(options_.floor_sigma_m * options_.floor_sigma_m,
                                           options_.floor_sigma_m * options_.floor_sigma_m,
                                           options_.floor_sigma_rad * options_.floor_sigma_rad);
  Eigen::Matrix3d information = covariance.inverse() + prior_information;
  information = 0.5 * (information + information.transpose()).eval();
  if (!information.allFinite() || !covariance.allFinite()) return result;
  result.ok = true;
  result.map_covariance = covariance;
  result.information = information;
  return result;
}

}  // namespace hslam::backend
