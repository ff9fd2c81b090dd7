#include "frontend/scan_to_map_matcher.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hslam::frontend {

bool ScanToMapMatcherOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(max_points >= 10 && max_points <= 100000)) return fail("max_points must be in [10, 1e5]");
  if (!(max_range_m > 0.0)) return fail("max_range_m must be positive");
  if (!(range_margin_m >= 0.0) || !std::isfinite(range_margin_m))
    return fail("range_margin_m must be finite and >= 0");
  if (!(max_iterations >= 0 && max_iterations <= 100))
    return fail("max_iterations must be in [0, 100]");
  if (!(min_step_m > 0.0 && min_step_rad > 0.0)) return fail("min_step_* must be positive");
  if (!(huber_m > 0.0)) return fail("huber_m must be positive");
  if (!(max_step_m > 0.0 && max_step_rad > 0.0)) return fail("max_step_* must be positive");
  if (!(min_incidence_cos > 0.0 && min_incidence_cos <= 1.0))
    return fail("min_incidence_cos must be in (0, 1]");
  if (!(error_cap_m > 0.0)) return fail("error_cap_m must be positive");
  if (!(inlier_distance_m > 0.0)) return fail("inlier_distance_m must be positive");
  if (!(map_sigma_m > 0.0)) return fail("map_sigma_m must be positive");
  return true;
}

ScanToMapMatcher::ScanToMapMatcher(const ScanToMapMatcherOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "ScanToMapMatcher: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

void ScanToMapMatcher::SelectPoints(const LaserScan& scan, ScanPoints* out) const {
  out->points_robot.clear();
  out->laser_origin_robot = scan.T_robot_laser.translation();
  const double max_range =
      std::min(options_.max_range_m, scan.range_max_m - options_.range_margin_m);
  int hits = 0;
  for (int i = 0; i < scan.size(); ++i) hits += scan.IsHit(i) && scan.ranges_m[i] <= max_range;
  if (hits == 0) return;
  // Every stride-th usable hit: an even spread keeps every wall of the scan in the fit.
  const int stride = (hits + options_.max_points - 1) / options_.max_points;
  int usable = 0;
  for (int i = 0; i < scan.size(); ++i) {
    if (!(scan.IsHit(i) && scan.ranges_m[i] <= max_range)) continue;
    if (usable++ % stride != 0) continue;
    const double r = scan.ranges_m[i];
    const double b = scan.Bearing(i);
    out->points_robot.push_back(scan.T_robot_laser *
                                Eigen::Vector2d(r * std::cos(b), r * std::sin(b)));
  }
}

// Residual of point i: r_i = d(R(θ) p_i + t), d the distance map. Jacobian with respect to
// (x, y, θ): J_i = ∇d^T [I | dR/dθ p_i], dR/dθ p = (-sinθ px - cosθ py, cosθ px - sinθ py).
// Each step solves (Σ w J^T J / σ² + Λ) δ = -(Σ w J^T r / σ² + Λ (x - prior)) with Huber
// weights w and the prior's information Λ (angles compared on the shorter arc).
ScanToMapResult ScanToMapMatcher::Refine(const ScanPoints& points,
                                         const mapping::LocalDistanceMap& map, const Pose2& initial,
                                         const Pose2& prior,
                                         const Eigen::Matrix3d& prior_information) const {
  ScanToMapResult result;
  const bool has_prior = prior_information.trace() > 0.0;
  result.pose = has_prior ? prior : initial;
  result.information = prior_information;
  if (points.size() < 10 || map.obstacle_count() == 0) return result;
  const double inv_variance = 1.0 / (options_.map_sigma_m * options_.map_sigma_m);
  Pose2 pose = initial;
  Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
  for (int iteration = 0; iteration < options_.max_iterations; ++iteration) {
    H.setZero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    double weight_sum = 0.0;
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    Eigen::Vector2d gradient;
    for (const Eigen::Vector2d& p : points.points_robot) {
      const Eigen::Vector2d q(c * p.x() - s * p.y() + pose.x, s * p.x() + c * p.y() + pose.y);
      const double r = map.DistanceAndGradient(q, &gradient);
      if (r >= map.options().max_distance_m) continue;  // off the map's reach: no gradient
      const Eigen::Vector3d J(
          gradient.x(), gradient.y(),
          gradient.x() * (-s * p.x() - c * p.y()) + gradient.y() * (c * p.x() - s * p.y()));
      const double w = r <= options_.huber_m ? 1.0 : options_.huber_m / r;
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
      weight_sum += w;
    }
    if (weight_sum < 10.0) return result;
    H *= inv_variance;
    g *= inv_variance;
    if (has_prior) {
      const Eigen::Vector3d offset(pose.x - prior.x, pose.y - prior.y,
                                   WrapAngle(pose.yaw - prior.yaw));
      H += prior_information;
      g.noalias() += prior_information * offset;
    }
    // A tiny Levenberg damping keeps a flat direction (a corridor) from exploding.
    Eigen::Matrix3d damped = H;
    damped.diagonal().array() += 1e-6 * H.trace() + 1e-9;
    Eigen::Vector3d delta = -damped.ldlt().solve(g);
    if (!delta.allFinite()) return result;
    const double step_scale =
        std::min({1.0, options_.max_step_m / std::max(delta.head<2>().norm(), 1e-12),
                  options_.max_step_rad / std::max(std::abs(delta.z()), 1e-12)});
    delta *= step_scale;
    pose = Pose2(pose.x + delta.x(), pose.y + delta.y(), pose.yaw + delta.z());
    result.iterations = iteration + 1;
    if (delta.head<2>().norm() < options_.min_step_m &&
        std::abs(delta.z()) < options_.min_step_rad) {
      result.converged = true;
      break;
    }
  }
  result.pose = pose;
  result.information = H;
  return result;
}

ScanFit ScanToMapMatcher::Evaluate(const ScanPoints& points, const mapping::LocalDistanceMap& map,
                                   const Pose2& T_world_robot,
                                   const LikelihoodModel& likelihood) const {
  ScanFit fit;
  fit.points = points.size();
  if (fit.points == 0) return fit;
  const double c = std::cos(T_world_robot.yaw), s = std::sin(T_world_robot.yaw);
  const double inv_two_sigma_sq = 0.5 / (likelihood.sigma_m * likelihood.sigma_m);
  const double gauss_norm = likelihood.z_hit / (std::sqrt(2.0 * M_PI) * likelihood.sigma_m);
  const double random_term = likelihood.z_rand / likelihood.z_max_m;
  const double max_distance = map.options().max_distance_m;
  double polar_sum = 0.0, distance_sum = 0.0, log_likelihood = 0.0;
  int associated = 0, inliers = 0;
  Eigen::Vector2d gradient;
  for (const Eigen::Vector2d& p : points.points_robot) {
    const Eigen::Vector2d q(c * p.x() - s * p.y() + T_world_robot.x,
                            s * p.x() + c * p.y() + T_world_robot.y);
    const double d = map.DistanceAndGradient(q, &gradient);
    distance_sum += d;
    inliers += d <= options_.inlier_distance_m;
    log_likelihood += std::log(gauss_norm * std::exp(-d * d * inv_two_sigma_sq) + random_term);
    if (d >= max_distance) continue;
    // e_psm of Eq. 2 is a range error along the beam: a point d from a wall whose normal
    // makes angle α with the beam is d / cos α away from it along the beam.
    const Eigen::Vector2d beam = p - points.laser_origin_robot;
    const Eigen::Vector2d beam_world(c * beam.x() - s * beam.y(), s * beam.x() + c * beam.y());
    const double norms = gradient.norm() * beam_world.norm();
    const double cos_incidence =
        norms > 1e-9 ? std::abs(gradient.dot(beam_world)) / norms : options_.min_incidence_cos;
    const double polar = d / std::max(cos_incidence, options_.min_incidence_cos);
    if (polar > options_.error_cap_m) continue;  // not associated: no surface to compare with
    polar_sum += polar;
    ++associated;
  }
  // Like PSM's e_psm, the mean runs over associated points only; with none, the cap.
  fit.polar_error_m = associated > 0 ? polar_sum / associated : options_.error_cap_m;
  fit.associated = associated;
  fit.mean_distance_m = distance_sum / fit.points;
  fit.inlier_share = static_cast<double>(inliers) / fit.points;
  fit.log_likelihood = log_likelihood;
  return fit;
}

}  // namespace hslam::frontend
