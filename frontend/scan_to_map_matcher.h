#ifndef HSLAM_FRONTEND_SCAN_TO_MAP_MATCHER_H_
#define HSLAM_FRONTEND_SCAN_TO_MAP_MATCHER_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "mapping/local_distance_map.h"

// Scan-to-map matching on a distance map: Gauss-Newton on the distances of the scan's end
// points to the nearest obstacle, with Huber weights, as the per-particle refinement of
// the particle filter (the "improved proposal" of Grisetti et al., IEEE T-RO 2007, with a
// distance-field residual as in iris_lama). Also scores a pose for the weights: the polar
// range error e_psm of Eq. 2 of the PSM-FastSLAM paper and the likelihood field of the
// IMU+laser paper, from the same distance map.

namespace hslam::frontend {

struct ScanToMapMatcherOptions {
  // At most this many end points of a scan are used (evenly spread over the hits).
  int max_points = 120;
  // Hits farther than this from the laser are not used (metres; see range_margin_m).
  double max_range_m = 9.0;
  // Gauss-Newton iterations and the step below which it stops.
  int max_iterations = 8;
  double min_step_m = 5e-4;
  double min_step_rad = 5e-4;
  // Residuals (point-to-map distances) above this get Huber weights (metres).
  double huber_m = 0.1;
  // A step larger than this is scaled down (metres, radians): the distance map is only a
  // good model near the solution.
  double max_step_m = 0.1;
  double max_step_rad = 0.1;
  // A point's polar range error is its distance to the map divided by the cosine between
  // the beam and the surface normal, floored at this cosine; points whose error exceeds
  // error_cap_m are not associated.
  double min_incidence_cos = 0.3;
  double error_cap_m = 0.3;
  // Points nearer to the map than this count as inliers (metres).
  double inlier_distance_m = 0.15;
  // Standard deviation of one point's distance to the map (metres), tempered for beams
  // not being independent: it weighs the map against a prior.
  double map_sigma_m = 0.05;
  // Hits within this of the scan's own max range are not used either: a wall seen that far
  // lies partly beyond what the map has seen (the earlier scans' reach), and its points
  // there pull the pose back toward the wall's known end. Along a corridor that shortens
  // every update: with the simulated 8 m LMS200 the front end mapped corridor-loop's
  // south corridor 5 % short without this margin.
  double range_margin_m = 1.0;

  bool IsValid(std::string* why) const;
};

// The end points of one scan in the robot frame, chosen once per scan and shared by
// every particle.
struct ScanPoints {
  std::vector<Eigen::Vector2d> points_robot;
  Eigen::Vector2d laser_origin_robot = Eigen::Vector2d::Zero();
  int size() const { return static_cast<int>(points_robot.size()); }
};

// How well a scan fits the map at one pose.
struct ScanFit {
  // e_psm: mean polar range error over the associated points (those within
  // error_cap_m of a surface along their beam), metres; error_cap_m when none is.
  double polar_error_m = 0.0;
  int associated = 0;
  // Mean point-to-map distance (metres).
  double mean_distance_m = 0.0;
  // Share of points within inlier_distance_m of an obstacle.
  double inlier_share = 0.0;
  // Sum over points of log(z_hit N(d; sigma) + z_rand / z_max) (likelihood field).
  double log_likelihood = 0.0;
  int points = 0;
};

struct LikelihoodModel {
  double sigma_m = 0.05;
  double z_hit = 0.9;
  double z_rand = 0.1;
  double z_max_m = 10.0;
};

struct ScanToMapResult {
  Pose2 pose;
  // Information of the solution: Σ w J^T J / map_sigma² plus the prior's.
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  int iterations = 0;
  bool converged = false;
};

class ScanToMapMatcher {
 public:
  // The options must be valid; invalid options abort.
  explicit ScanToMapMatcher(const ScanToMapMatcherOptions& options = {});

  const ScanToMapMatcherOptions& options() const { return options_; }

  // Picks the end points of `scan` (hits within max_range_m, at most max_points, evenly
  // spread) into *out, reusing its storage.
  void SelectPoints(const LaserScan& scan, ScanPoints* out) const;

  // Refines T_world_robot so that the points fall on the map's obstacles, starting at
  // `initial`. With a prior (information > 0) the cost is
  //   Σ_i ρ(d_i)² / map_sigma² + (x - prior)^T prior_information (x - prior),
  // so the prior (the motion prediction) decides the directions the map leaves open (a
  // corridor, a wall plateau). With fewer than 10 points or an empty map the map term is
  // empty: the result is the prior, or the initial pose without one, not converged.
  ScanToMapResult Refine(const ScanPoints& points, const mapping::LocalDistanceMap& map,
                         const Pose2& initial, const Pose2& prior = Pose2(),
                         const Eigen::Matrix3d& prior_information = Eigen::Matrix3d::Zero()) const;

  // Scores the points at a pose. Allocates nothing.
  ScanFit Evaluate(const ScanPoints& points, const mapping::LocalDistanceMap& map,
                   const Pose2& T_world_robot, const LikelihoodModel& likelihood) const;

 private:
  const ScanToMapMatcherOptions options_;
};

}  // namespace hslam::frontend

#endif  // HSLAM_FRONTEND_SCAN_TO_MAP_MATCHER_H_
