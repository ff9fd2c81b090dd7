#include "backend/drift_loop_search.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <unordered_set>

#include "core/resource_usage.h"

namespace hslam::backend {

bool DriftLoopSearchOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  std::string inner;
  if (!(min_reach_m >= 0.0 && every_m >= 0.0)) return fail("min_reach_m and every_m must be >= 0");
  if (!(chunk_travel_m > 0.0 && max_chunk_keyframes >= 1 && max_range_m > 0.0 && max_points >= 20))
    return fail("chunk_travel_m, max_range_m > 0, max_chunk_keyframes >= 1, max_points >= 20");
  if (!(min_gap_m >= 0.0)) return fail("min_gap_m must be >= 0");
  if (!(resolution_m > 0.0 && max_window_m > 0.0 && branch_and_bound_depth >= 1 &&
        branch_and_bound_depth <= 12))
    return fail("resolution_m, max_window_m > 0, branch_and_bound_depth in [1, 12]");
  if (!(min_score > 0.0 && min_score <= 1.0 && distinct_score >= 0.0 && distinct_m > 0.0 &&
        distinct_rad > 0.0))
    return fail("min_score in (0, 1], distinct_score >= 0, distinct_m and distinct_rad > 0");
  if (!refinement.IsValid(&inner)) return fail("refinement: " + inner);
  if (!(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0 && max_refinement_shift_m > 0.0 &&
        min_correspondences >= 0))
    return fail(
        "min_inlier_fraction in [0, 1], max_refinement_shift_m > 0, min_correspondences >= 0");
  if (!(rotation_window_rad > 0.0 && min_rotation_peak >= 0.0 && min_rotation_peak <= 1.0 &&
        max_rotations >= 1))
    return fail("rotation_window_rad > 0, min_rotation_peak in [0, 1], max_rotations >= 1");
  if (!(corridor_ratio > 0.0 && corridor_ratio < 1.0)) return fail("corridor_ratio in (0, 1)");
  if (!(covariance_scale > 0.0 && floor_sigma_m > 0.0 && floor_sigma_rad > 0.0))
    return fail("covariance_scale and floors must be > 0");
  return true;
}

namespace {

CorrelativeScanMatcherOptions SearchOptions(const DriftLoopSearchOptions& o) {
  CorrelativeScanMatcherOptions search;
  search.linear_window_m = o.max_window_m;
  search.angular_window_rad = M_PI;
  search.max_range_m = 100.0;  // the chunk's points are given, not selected
  search.max_points = std::max(20, o.max_points);
  search.min_points = 20;
  search.branch_and_bound_depth = o.branch_and_bound_depth;
  search.min_score = o.min_score;
  return search;
}

mapping::OccupancyGridOptions GridOptions(const DriftLoopSearchOptions& o) {
  mapping::OccupancyGridOptions grid;
  grid.resolution_m = o.resolution_m;
  grid.max_range_m = o.max_range_m;
  return grid;
}

// Turns of the chunk (its normals in the frame of a pose of heading `yaw`) against the old
// walls (`old`'s reference, world frame) within ±reach_rad: the peaks of the circular
// cross-correlation of the two histograms of wall directions (1° bins over half a turn,
// a normal's sign saying nothing), each both ways round; strongest first.
std::vector<double> RotationCandidates(const OrientedPoints& chunk, double yaw,
                                       const PointLineIcp& old, double reach_rad,
                                       const DriftLoopSearchOptions& options) {
  constexpr int kBins = 180;
  const auto histogram = [](auto&& normals, int count, double rotate) {
    std::array<double, kBins> h{};
    for (int i = 0; i < count; ++i) {
      const Eigen::Vector2d n = normals(i);
      if (n.isZero()) continue;
      double a = std::atan2(n.y(), n.x()) + rotate;
      a -= M_PI * std::floor(a / M_PI);
      h[std::min(kBins - 1, static_cast<int>(a / M_PI * kBins))] += 1.0;
    }
    std::array<double, kBins> smooth{};  // [1 2 1] / 4, circular
    for (int b = 0; b < kBins; ++b)
      smooth[b] = 0.25 * h[(b + kBins - 1) % kBins] + 0.5 * h[b] + 0.25 * h[(b + 1) % kBins];
    return smooth;
  };
  const std::array<double, kBins> mine =
      histogram([&](int i) { return chunk.normals[i]; }, chunk.size(), yaw);
  const std::array<double, kBins> theirs =
      histogram([&](int i) { return old.reference_normal(i); }, old.reference_size(), 0.0);
  std::array<double, kBins> correlation{};
  double top = 0.0;
  for (int d = 0; d < kBins; ++d) {
    double sum = 0.0;
    for (int b = 0; b < kBins; ++b) sum += mine[b] * theirs[(b + d) % kBins];
    correlation[d] = sum;
    top = std::max(top, sum);
  }
  std::vector<std::pair<double, double>> peaks;  // (strength, turn)
  for (int d = 0; d < kBins; ++d) {
    const double c = correlation[d];
    bool peak = c >= options.min_rotation_peak * top;
    for (int k = 1; k <= 2 && peak; ++k)
      peak = c >= correlation[(d + k) % kBins] && c > correlation[(d + kBins - k) % kBins];
    if (!peak) continue;
    for (const double turn : {d * M_PI / kBins, d * M_PI / kBins - M_PI}) {
      const double t = WrapAngle(turn);
      if (std::abs(t) <= reach_rad + options.rotation_window_rad) peaks.emplace_back(c, t);
    }
  }
  std::sort(peaks.begin(), peaks.end(),
            [](const auto& a, const auto& b) { return a.first > b.first; });
  std::vector<double> turns;
  for (const auto& peak : peaks) {
    if (static_cast<int>(turns.size()) >= options.max_rotations) break;
    turns.push_back(peak.second);
  }
  return turns;
}

}  // namespace

DriftLoopSearch::DriftLoopSearch(const DriftLoopSearchOptions& options)
    : options_(options),
      search_options_(SearchOptions(options)),
      matcher_(search_options_),
      icp_(options.refinement) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "DriftLoopSearch: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

std::optional<LoopClosure> DriftLoopSearch::Search(
    const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
    const std::vector<OrientedPoints>& walls, int current, const std::vector<double>& graph_path_m,
    double drift_m, double drift_per_m, double drift_rad, double drift_rad_per_m) {
  const Stopwatch stopwatch;
  const Pose2& pose = poses[current];
  const double now = keyframes[current].travelled_m;
  // The old keyframes within reach: their drift bound plus the laser's range.
  std::vector<int> old;
  double reach_m = 0.0, reach_rad = 0.0;
  for (int j = 0; j < current; ++j) {
    if (now - keyframes[j].travelled_m < options_.chunk_travel_m + options_.min_gap_m) continue;
    if (graph_path_m[j] < options_.chunk_travel_m + options_.min_gap_m) continue;
    const double bound = drift_m + drift_per_m * graph_path_m[j];
    if ((poses[j].translation() - pose.translation()).norm() >
        std::min(bound, options_.max_window_m) + options_.max_range_m)
      continue;
    old.push_back(j);
    reach_m = std::max(reach_m, bound);
    reach_rad = std::max(reach_rad, drift_rad + drift_rad_per_m * graph_path_m[j]);
  }
  if (old.empty() || reach_m < options_.min_reach_m) return std::nullopt;
  ++stats_.searches;
  reach_m = std::min(reach_m, options_.max_window_m);
  reach_rad = std::min(reach_rad, M_PI);

  // The chunk, in the current keyframe's frame: its walls for the refinement, its hits
  // (one per coarse cell) for the search.
  const Pose2 T_current_world = pose.Inverse();
  chunk_.clear();
  points_.clear();
  std::unordered_set<std::uint64_t> cells;
  std::vector<Eigen::Vector2d> hits;
  for (int k = current, used = 0; k >= 0 && used < options_.max_chunk_keyframes; --k, ++used) {
    if (now - keyframes[k].travelled_m > options_.chunk_travel_m) break;
    const Pose2 T_current_robot = T_current_world * poses[k];
    const double c = std::cos(T_current_robot.yaw), s = std::sin(T_current_robot.yaw);
    const OrientedPoints& own = walls[k];
    for (int i = 0; i < own.size(); ++i) {
      if (own.points[i].norm() > options_.max_range_m) continue;
      const Eigen::Vector2d p = T_current_robot * own.points[i];
      const Eigen::Vector2d& n = own.normals[i];
      chunk_.points.push_back(p);
      chunk_.normals.emplace_back(c * n.x() - s * n.y(), s * n.x() + c * n.y());
      const auto cx = static_cast<std::int64_t>(std::floor(p.x() / options_.resolution_m));
      const auto cy = static_cast<std::int64_t>(std::floor(p.y() / options_.resolution_m));
      const std::uint64_t key = (static_cast<std::uint64_t>(static_cast<std::uint32_t>(cx)) << 32) |
                                static_cast<std::uint32_t>(cy);
      if (cells.insert(key).second) hits.push_back(p);
    }
  }
  const std::size_t stride = (hits.size() + options_.max_points - 1) / options_.max_points;
  for (std::size_t i = 0; i < hits.size(); i += std::max<std::size_t>(1, stride))
    points_.push_back(hits[i]);
  if (static_cast<int>(points_.size()) < search_options_.min_points) return std::nullopt;

  // The old walls, in the world frame.
  mapping::OccupancyGrid grid(GridOptions(options_));
  icp_.ClearReference();
  for (const int j : old) {
    InsertScanWalls(*keyframes[j].scan, poses[j], options_.max_range_m, options_.walls, &grid);
    icp_.AddReference(walls[j], poses[j]);
  }
  icp_.BuildIndex();
  const double extent = reach_m + options_.max_range_m + options_.chunk_travel_m;
  const mapping::CellBox box{grid.WorldToCell(pose.translation().array() - extent),
                             grid.WorldToCell(pose.translation().array() + extent)};
  CorrelativeScanMatcherOptions build = search_options_;
  build.linear_window_m = reach_m;
  if (correlation_.Build(grid, box, build) == 0) return std::nullopt;

  // The headings to search: all of the drift's window when it is narrow; beyond, the
  // peaks of the walls' direction histograms' correlation (a building's walls run in few
  // directions, so the chunk's turn against the old walls shows there), each with a few
  // degrees either side.
  std::vector<double> turns;
  double turn_window = reach_rad;
  if (reach_rad > options_.rotation_window_rad) {
    turns = RotationCandidates(chunk_, pose.yaw, icp_, reach_rad, options_);
    turn_window = options_.rotation_window_rad;
  } else {
    turns.push_back(0.0);
  }
  // The best pose of each heading's window (the nearest of near-equals: a mild prior) ...
  const auto prior_score = [&](const CorrelativeMatchResult& r) {
    return r.score -
           options_.distinct_score * (r.pose.translation() - pose.translation()).norm() / reach_m;
  };
  std::vector<CorrelativeMatchResult> results;
  int best_index = -1;
  for (const double turn : turns) {
    const CorrelativeScanMatcher::Window window(reach_m, turn_window,
                                                options_.distinct_score / reach_m, 0.0);
    results.push_back(
        matcher_.Match(correlation_, points_, Pose2(pose.x, pose.y, pose.yaw + turn), window));
    const CorrelativeMatchResult& r = results.back();
    if (r.matched() && (best_index < 0 || prior_score(r) > prior_score(results[best_index])))
      best_index = static_cast<int>(results.size()) - 1;
  }
  std::optional<LoopClosure> closure;
  if (best_index < 0) {
    ++stats_.below_score;
    stats_.time_s += stopwatch.ElapsedSeconds();
    return closure;
  }
  const CorrelativeMatchResult best = results[best_index];
  // ... standing out from every pose elsewhere: the other headings' best, and the best
  // heading's own best away from it.
  const auto elsewhere = [&](const Pose2& p) {
    return (p.translation() - best.pose.translation()).cwiseAbs().maxCoeff() >
               options_.distinct_m ||
           std::abs(WrapAngle(p.yaw - best.pose.yaw)) > options_.distinct_rad;
  };
  CorrelativeMatchResult other;
  for (std::size_t i = 0; i < results.size(); ++i)
    if (static_cast<int>(i) != best_index && results[i].matched() && elsewhere(results[i].pose) &&
        (!other.matched() || results[i].score > other.score))
      other = results[i];
  {
    CorrelativeScanMatcher::Window window(reach_m, turn_window, options_.distinct_score / reach_m,
                                          0.0);
    window.excluded = best.pose;
    window.excluded_m = options_.distinct_m;
    window.excluded_rad = options_.distinct_rad;
    const CorrelativeMatchResult same_turn = matcher_.Match(
        correlation_, points_, Pose2(pose.x, pose.y, pose.yaw + turns[best_index]), window);
    if (same_turn.matched() && (!other.matched() || same_turn.score > other.score))
      other = same_turn;
  }
  const PointLineIcpResult fine = icp_.Align(chunk_, best.pose, Pose2(), Eigen::Matrix3d::Zero());
  if (fine.correspondences < options_.min_correspondences ||
      fine.inlier_share < options_.min_inlier_fraction ||
      (fine.pose.translation() - best.pose.translation()).norm() >
          options_.max_refinement_shift_m) {
    ++stats_.refused_refinement;
    stats_.time_s += stopwatch.ElapsedSeconds();
    return closure;
  }
  Eigen::Matrix3d information = fine.information;
  information.diagonal().array() += 1e-9 * (information.trace() + 1.0);
  Eigen::Matrix3d covariance =
      options_.covariance_scale * information.ldlt().solve(Eigen::Matrix3d::Identity());
  covariance = 0.5 * (covariance + covariance.transpose()).eval();
  // A corridor: the chunk's position along one direction is (nearly) free. Then the
  // closure says where across it and how turned the chunk is, and keeps the estimate's
  // place along it, as uncertain as the window; a runner-up along that direction, turned
  // alike, is the corridor itself, not a look-alike.
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> spread(covariance.topLeftCorner<2, 2>());
  const Eigen::Vector2d along = spread.eigenvectors().col(1);
  const bool corridor = spread.eigenvalues()(0) < options_.corridor_ratio * spread.eigenvalues()(1);
  if (other.matched() && other.score > best.score - options_.distinct_score) {
    const Eigen::Vector2d offset = other.pose.translation() - best.pose.translation();
    const bool along_corridor =
        corridor &&
        std::abs(along.dot(offset)) >= std::cos(options_.distinct_rad) * offset.norm() &&
        std::abs(WrapAngle(other.pose.yaw - best.pose.yaw)) <= options_.distinct_rad;
    if (!along_corridor) {
      ++stats_.ambiguous;
      stats_.time_s += stopwatch.ElapsedSeconds();
      return closure;
    }
  }
  Pose2 placed = fine.pose;
  if (corridor) {
    const Eigen::Vector2d t =
        fine.pose.translation() + along * along.dot(pose.translation() - fine.pose.translation());
    placed = Pose2(t.x(), t.y(), fine.pose.yaw);
    covariance.topLeftCorner<2, 2>() += reach_m * reach_m * along * along.transpose();
    ++stats_.corridor;
  }
  covariance.diagonal() += Eigen::Vector3d(options_.floor_sigma_m * options_.floor_sigma_m,
                                           options_.floor_sigma_m * options_.floor_sigma_m,
                                           options_.floor_sigma_rad * options_.floor_sigma_rad);
  // The edge from the old keyframe nearest to where the chunk's end landed.
  int nearest = old.front();
  for (const int j : old)
    if ((poses[j].translation() - placed.translation()).squaredNorm() <
        (poses[nearest].translation() - placed.translation()).squaredNorm())
      nearest = j;
  // The covariance is of the world pose; the edge is in the old keyframe's frame.
  const Eigen::Matrix2d R = Eigen::Rotation2Dd(-poses[nearest].yaw).toRotationMatrix();
  Eigen::Matrix3d rotate = Eigen::Matrix3d::Identity();
  rotate.topLeftCorner<2, 2>() = R;
  covariance = rotate * covariance * rotate.transpose();
  closure.emplace();
  closure->edge.from = keyframes[nearest].id;
  closure->edge.to = keyframes[current].id;
  closure->edge.kind = PoseGraphEdge::kLoop;
  closure->edge.T_from_to = poses[nearest].Inverse() * placed;
  closure->edge.information = covariance.inverse();
  closure->edge.information =
      0.5 * (closure->edge.information + closure->edge.information.transpose()).eval();
  closure->score = best.score;
  closure->inlier_fraction = fine.inlier_share;
  closure->corridor = corridor;
  closure->along = Eigen::Rotation2Dd(-poses[nearest].yaw) * along;
  ++stats_.found;
  stats_.time_s += stopwatch.ElapsedSeconds();
  return closure;
}

}  // namespace hslam::backend
