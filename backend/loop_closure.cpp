#include "backend/loop_closure.h"

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>

namespace hslam::backend {
namespace {

mapping::OccupancyGridOptions SubmapGridOptions(const LoopClosureOptions& options) {
  mapping::OccupancyGridOptions grid;
  grid.resolution_m = options.submap_resolution_m;
  grid.max_range_m = options.submap_max_range_m;
  // Full misses up to the wall: with the weak-miss margin the hybrid's Intel error went
  // from 0.016 to 0.13 m (a closure lost). Submaps span a few metres of path, not passes.
  grid.miss_margin_m = 0.0;
  return grid;
}

}  // namespace

bool LoopClosureOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  std::string inner;
  if (!(min_travel_m > 0.0)) return fail("min_travel_m must be > 0");
  if (!(search_radius_m > 0.0 && search_radius_per_m >= 0.0 &&
        max_search_radius_m >= search_radius_m))
    return fail("search radius: search_radius_m > 0, per_m >= 0, max >= search_radius_m");
  if (!(wide_search_every >= 0)) return fail("wide_search_every must be >= 0");
  if (!(sparse_search_within_m >= 0.0 && sparse_search_every >= 1))
    return fail("sparse_search_within_m must be >= 0 and sparse_search_every >= 1");
  if (!(max_candidates >= 0 && candidate_spacing_m >= 0.0))
    return fail("max_candidates and candidate_spacing_m must be >= 0");
  if (!(submap_travel_m > 0.0 && max_submap_keyframes >= 1))
    return fail("submap_travel_m must be > 0 and max_submap_keyframes >= 1");
  if (!(submap_resolution_m >= 0.01 && submap_resolution_m <= 1.0))
    return fail("submap_resolution_m must be in [0.01, 1]");
  if (!(submap_max_range_m > 0.0)) return fail("submap_max_range_m must be > 0");
  if (!(cached_submaps >= 1)) return fail("cached_submaps must be >= 1");
  if (!(submap_stride >= 1 && submap_stride <= 1000)) return fail("submap_stride 1..1000");
  if (!narrow_search.IsValid(&inner)) return fail("narrow_search: " + inner);
  if (!wide_search.IsValid(&inner)) return fail("wide_search: " + inner);
  if (!correlation_grid.IsValid(&inner)) return fail("correlation_grid: " + inner);
  if (!refinement.IsValid(&inner)) return fail("refinement: " + inner);
  if (!distance_map.IsValid(&inner)) return fail("distance_map: " + inner);
  if (!(max_refinement_shift_m > 0.0)) return fail("max_refinement_shift_m must be > 0");
  if (!(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0))
    return fail("min_inlier_fraction must be in [0, 1]");
  if (!(refinement_covariance_scale > 0.0 && floor_sigma_m > 0.0 && floor_sigma_rad > 0.0))
    return fail("loop edge covariance: scale and floor sigmas must be > 0");
  if (!(drift_m >= 0.0 && drift_per_m >= 0.0 && drift_rad >= 0.0 && drift_rad_per_m >= 0.0))
    return fail("drift_m, drift_per_m, drift_rad and drift_rad_per_m must be >= 0");
  if (!(drift_prior_score >= 0.0 && drift_prior_score <= 1.0))
    return fail("drift_prior_score must be in [0, 1]");
  if (!(min_overlap >= 0.0 && min_overlap <= 1.0)) return fail("min_overlap must be in [0, 1]");
  if (!(ridge_score >= 0.0 && ridge_score <= 1.0 && ridge_min_m > 0.0 && ridge_step_m > 0.0 &&
        ridge_step_m <= ridge_min_m))
    return fail("ridge_score must be in [0, 1], 0 < ridge_step_m <= ridge_min_m");
  if (!(two_way_min_shift_m >= 0.0 && two_way_tolerance_m >= 0.0 && two_way_tolerance_rad >= 0.0))
    return fail("two_way_min_shift_m and the two-way tolerances must be >= 0");
  return true;
}

LoopCloser::LoopCloser(const LoopClosureOptions& options)
    : options_(options),
      narrow_matcher_(options.narrow_search),
      wide_matcher_(options.wide_search),
      refiner_(options.refinement),
      distance_map_(options.distance_map),
      own_{0, false, mapping::OccupancyGrid(SubmapGridOptions(options)),
           std::make_unique<CorrelationGrid>(options.correlation_grid)} {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "LoopCloser: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

double LoopCloser::SearchRadius(double travelled_since_closure_m) const {
  return std::min(options_.max_search_radius_m,
                  options_.search_radius_m +
                      options_.search_radius_per_m * std::max(0.0, travelled_since_closure_m));
}

std::vector<int> LoopCloser::Candidates(const std::vector<Keyframe>& keyframes,
                                        const std::vector<Pose2>& poses, int current,
                                        double radius) const {
  const Keyframe& now = keyframes[current];
  const Eigen::Vector2d position = poses[current].translation();
  std::vector<std::pair<double, int>> near;
  for (int j = 0; j < current; ++j) {
    if (now.travelled_m - keyframes[j].travelled_m < options_.min_travel_m) break;
    const double distance = (poses[j].translation() - position).norm();
    if (distance <= radius) near.emplace_back(distance, j);
  }
  std::sort(near.begin(), near.end());
  std::vector<int> chosen;
  for (const auto& entry : near) {
    // A named copy: a structured binding cannot be captured by the lambda (C++17).
    const int j = entry.second;
    if (static_cast<int>(chosen.size()) >= options_.max_candidates) break;
    const bool distinct = std::all_of(chosen.begin(), chosen.end(), [&](int c) {
      return std::abs(keyframes[c].travelled_m - keyframes[j].travelled_m) >=
             options_.candidate_spacing_m;
    });
    if (distinct) chosen.push_back(j);
  }
  return chosen;
}

void LoopCloser::InvalidateSubmaps() {
  for (Submap& submap : submaps_) spare_correlations_.push_back(std::move(submap.correlation));
  submaps_.clear();
}

const LoopCloser::Submap& LoopCloser::SubmapAt(const std::vector<Keyframe>& keyframes,
                                               const std::vector<Pose2>& poses, int center,
                                               bool wide) {
  for (auto it = submaps_.begin(); it != submaps_.end(); ++it) {
    if (it->center == center && (it->wide || !wide)) {
      submaps_.splice(submaps_.begin(), submaps_, it);
      return submaps_.front();
    }
  }
  // The least recently used submap makes room; its correlation grid is rebuilt in place.
  if (static_cast<int>(submaps_.size()) >= options_.cached_submaps) {
    spare_correlations_.push_back(std::move(submaps_.back().correlation));
    submaps_.pop_back();
  }
  std::unique_ptr<CorrelationGrid> correlation;
  if (spare_correlations_.empty()) {
    correlation = std::make_unique<CorrelationGrid>(options_.correlation_grid);
  } else {
    correlation = std::move(spare_correlations_.back());
    spare_correlations_.pop_back();
  }
  submaps_.push_front(Submap{center, wide, mapping::OccupancyGrid(SubmapGridOptions(options_)),
                             std::move(correlation)});
  FillSubmap(keyframes, poses, &submaps_.front());
  ++stats_.submaps_built;
  return submaps_.front();
}

void LoopCloser::FillSubmap(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                            Submap* submap) {
  const int center = submap->center;
  // The neighbours nearest in path first, within submap_travel_m, in the centre's frame.
  const double centre_travel = keyframes[center].travelled_m;
  std::vector<std::pair<double, int>> members;
  const int count = static_cast<int>(keyframes.size());
  for (int i = center; i >= 0; --i) {
    const double gap = centre_travel - keyframes[i].travelled_m;
    if (gap > options_.submap_travel_m) break;
    members.emplace_back(gap, i);
  }
  for (int i = center + 1; i < count; ++i) {
    const double gap = keyframes[i].travelled_m - centre_travel;
    if (gap > options_.submap_travel_m) break;
    members.emplace_back(gap, i);
  }
  std::sort(members.begin(), members.end());
  if (static_cast<int>(members.size()) > options_.max_submap_keyframes)
    members.resize(options_.max_submap_keyframes);
  const Pose2 T_center_world = poses[center].Inverse();
  for (const auto& member : members) {
    const int i = member.second;
    submap->grid.InsertScan(*keyframes[i].scan, T_center_world * poses[i]);
  }
  submap->correlation->Build(submap->grid,
                             submap->wide ? options_.wide_search : options_.narrow_search);
}

double LoopCloser::ScoreAt(const Submap& submap, const Pose2& pose) const {
  if (points_.empty()) return 0.0;
  int sum = 0;
  for (const Eigen::Vector2d& p : points_)
    sum += submap.correlation->Value(0, submap.grid.WorldToCell(pose * p));
  return static_cast<double>(sum) / (CorrelationGrid::kMaxValue * points_.size());
}

internal::Ridge LoopCloser::RidgeAround(const Submap& submap, const Pose2& best,
                                        double reach_m) const {
  if (options_.ridge_score <= 0.0) return internal::Ridge{};
  // How far from the best pose, along each of the directions over a half turn
  // (either way), the poses keep scoring within ridge_score of it without a break.
  const double threshold = ScoreAt(submap, best) - options_.ridge_score;
  internal::RidgeReach reach{};
  for (int k = 0; k < internal::kRidgeDirections; ++k) {
    const double angle = M_PI * k / internal::kRidgeDirections;
    const Eigen::Vector2d u(std::cos(angle), std::sin(angle));
    for (const double sign : {1.0, -1.0}) {
      for (int step = 1; step * options_.ridge_step_m <= reach_m + 1e-9; ++step) {
        const double s = sign * step * options_.ridge_step_m;
        if (ScoreAt(submap, Pose2(best.x + s * u.x(), best.y + s * u.y(), best.yaw)) < threshold)
          break;
        reach[k] = std::max(reach[k], std::abs(s));
      }
    }
  }
  return internal::ClassifyRidge(reach, options_.ridge_min_m);
}

bool LoopCloser::Verify(const Submap& submap, const Keyframe& keyframe,
                        const Pose2& T_center_keyframe, bool wide, double path_m,
                        LoopClosure* closure, LoopClosureStats* stats) {
  CorrelativeScanMatcher& matcher = wide ? wide_matcher_ : narrow_matcher_;
  matcher.SelectPoints(*keyframe.scan, &points_);
  std::optional<CorrelativeScanMatcher::Window> window;
  if (path_m >= 0.0) {
    // The submap must cover most of what the scan sees from the estimate (not so where a
    // loop closes at the run's very start: the first keyframes saw only what lay ahead of
    // them); otherwise the search can only gain by moving the scan into the submap's
    // coverage, to a look-alike wherever a corridor runs on.
    int known = 0;
    for (const Eigen::Vector2d& p : points_)
      known += submap.grid.IsKnown(submap.grid.WorldToCell(T_center_keyframe * p)) ? 1 : 0;
    if (known < options_.min_overlap * static_cast<double>(points_.size())) {
      ++stats->little_overlap;
      return false;
    }
    const double linear_m = options_.drift_m + options_.drift_per_m * path_m;
    const double angular_rad = options_.drift_rad + options_.drift_rad_per_m * path_m;
    window = CorrelativeScanMatcher::Window{
        linear_m, angular_rad, linear_m > 0.0 ? options_.drift_prior_score / linear_m : 0.0,
        angular_rad > 0.0 ? options_.drift_prior_score / angular_rad : 0.0};
  }
  const CorrelativeMatchResult coarse =
      matcher.Match(*submap.correlation, points_, T_center_keyframe, window);
  if (!coarse.matched()) return false;
  const double linear_m = coarse.linear_window_m;
  const internal::Ridge ridge = RidgeAround(submap, coarse.pose, linear_m);
  if (ridge.shape == internal::Ridge::Shape::kAmbiguous) {
    ++stats->ambiguous;
    return false;
  }
  const bool corridor = ridge.shape == internal::Ridge::Shape::kCorridor;
  const Eigen::Vector2d along(std::cos(ridge.direction_rad), std::sin(ridge.direction_rad));
  bool on_edge = coarse.on_window_edge;
  if (corridor) {
    // Where along the corridor the match lies says nothing: only across it and the turn
    // can lie on the window's edge.
    const Eigen::Vector2d across(-along.y(), along.x());
    on_edge = std::abs(across.dot(coarse.pose.translation() - T_center_keyframe.translation())) >
                  linear_m - submap.correlation->resolution_m() ||
              std::abs(WrapAngle(coarse.pose.yaw - T_center_keyframe.yaw)) >
                  coarse.angular_window_rad - coarse.angular_step_rad;
  }
  if (window && on_edge) {
    // Most likely a better pose lies beyond the edge: the drift exceeded the window, and the
    // pose found is a near miss, not a closure.
    ++stats->at_window_edge;
    return false;
  }
  ++stats->matched;
  refiner_.SelectPoints(*keyframe.scan, &refine_points_);
  const frontend::ScanToMapResult fine =
      RefineCorrelativeMatch(refiner_, submap.grid, refine_points_, coarse.pose, &distance_map_);
  // Not converged within the iteration limit is common at corners and not a refusal:
  // the shift and inlier checks below, and the graph's chi-square check, judge the pose.
  stats->not_converged += fine.converged ? 0 : 1;
  if ((fine.pose.translation() - coarse.pose.translation()).norm() >
      options_.max_refinement_shift_m) {
    ++stats->moved;
    return false;
  }
  const frontend::ScanFit fit =
      refiner_.Evaluate(refine_points_, distance_map_, fine.pose, frontend::LikelihoodModel{});
  if (fit.inlier_share < options_.min_inlier_fraction) {
    ++stats->few_inliers;
    return false;
  }
  const Eigen::Matrix3d information = fine.information;
  const Eigen::FullPivLU<Eigen::Matrix3d> lu(information);
  if (!lu.isInvertible()) return false;
  Eigen::Matrix3d covariance = options_.refinement_covariance_scale * lu.inverse();
  covariance = 0.5 * (covariance + covariance.transpose()).eval();
  covariance.diagonal() += Eigen::Vector3d(options_.floor_sigma_m * options_.floor_sigma_m,
                                           options_.floor_sigma_m * options_.floor_sigma_m,
                                           options_.floor_sigma_rad * options_.floor_sigma_rad);
  Pose2 T = fine.pose;
  if (corridor) {
    // Along the corridor: the estimate's place, as uncertain as the window is wide.
    const Eigen::Vector2d t =
        fine.pose.translation() +
        along * along.dot(T_center_keyframe.translation() - fine.pose.translation());
    T = Pose2(t.x(), t.y(), fine.pose.yaw);
    covariance.topLeftCorner<2, 2>() += linear_m * linear_m * along * along.transpose();
  }
  closure->corridor = corridor;
  closure->along = along;
  closure->edge.T_from_to = T;
  closure->edge.information = covariance.inverse();
  closure->edge.information =
      0.5 * (closure->edge.information + closure->edge.information.transpose()).eval();
  closure->edge.kind = PoseGraphEdge::kLoop;
  closure->score = coarse.score;
  closure->inlier_fraction = fit.inlier_share;
  return closure->edge.information.allFinite();
}

std::vector<LoopClosure> LoopCloser::Find(const std::vector<Keyframe>& keyframes,
                                          const std::vector<Pose2>& poses, int current,
                                          double travelled_since_closure_m, bool force_wide) {
  std::vector<LoopClosure> found;
  const double radius =
      force_wide ? options_.max_search_radius_m : SearchRadius(travelled_since_closure_m);
  const bool wide = force_wide || radius > options_.narrow_search.linear_window_m;
  // The wide search, after drift, verifies against the candidate's own submap: centred
  // up to two keyframes off, its closures come out up to 0.8 degrees wrong in the tests.
  const int stride = wide ? 1 : options_.submap_stride;
  bool own_built = false;
  for (const int candidate : Candidates(keyframes, poses, current, radius)) {
    ++stats_.candidates;
    // The stride's keyframe nearest the candidate, unless that is too recent.
    int j = (candidate + stride / 2) / stride * stride;
    if (j >= current ||
        keyframes[current].travelled_m - keyframes[j].travelled_m < options_.min_travel_m)
      j = candidate / stride * stride;
    const Submap& submap = SubmapAt(keyframes, poses, j, wide);
    const Pose2 estimate = poses[j].Inverse() * poses[current];
    const double path_m = keyframes[current].travelled_m - keyframes[j].travelled_m;
    LoopClosure closure;
    if (!Verify(submap, keyframes[current], estimate, wide, path_m, &closure, &stats_)) continue;
    Eigen::Vector2d offset = closure.edge.T_from_to.translation() - estimate.translation();
    if (closure.corridor) offset -= closure.along * closure.along.dot(offset);
    const double shift = offset.norm();
    if (options_.two_way_tolerance_m > 0.0 && shift > options_.two_way_min_shift_m &&
        !AgreesBack(keyframes, poses, current, j, closure, &own_built)) {
      ++stats_.refused_two_way;
      continue;
    }
    closure.edge.from = keyframes[j].id;
    closure.edge.to = keyframes[current].id;
    ++stats_.found;
    stats_.corridor += closure.corridor ? 1 : 0;
    found.push_back(closure);
  }
  return found;
}

bool LoopCloser::AgreesBack(const std::vector<Keyframe>& keyframes, const std::vector<Pose2>& poses,
                            int current, int j, const LoopClosure& closure, bool* own_built) {
  if (!*own_built) {
    own_.center = current;
    own_.grid = mapping::OccupancyGrid(SubmapGridOptions(options_));
    FillSubmap(keyframes, poses, &own_);
    *own_built = true;
  }
  ++stats_.two_way_checks;
  LoopClosureStats ignored;  // the match back's own refusals are not candidates' refusals
  LoopClosure back;
  if (!Verify(own_, keyframes[j], closure.edge.T_from_to.Inverse(), false, -1.0, &back, &ignored))
    return true;
  const Pose2 difference = back.edge.T_from_to * closure.edge.T_from_to;
  // Along a corridor the two matches agree by construction or say nothing: across only.
  Eigen::Vector2d apart = difference.translation();
  if (closure.corridor) {
    const Eigen::Vector2d along = Eigen::Rotation2Dd(-closure.edge.T_from_to.yaw) * closure.along;
    apart -= along * along.dot(apart);
  }
  return apart.norm() <= options_.two_way_tolerance_m &&
         std::abs(difference.yaw) <= options_.two_way_tolerance_rad;
}

}  // namespace hslam::backend
