#ifndef HSLAM_BACKEND_POINT_LINE_ICP_H_
#define HSLAM_BACKEND_POINT_LINE_ICP_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "backend/scan_walls.h"
#include "core/pose2.h"
#include "core/sensor_data.h"

// Point-to-line ICP against a cloud of wall points with normals (Censi's PL-ICP in its
// Gauss-Newton form): each scan point's residual is its distance to the tangent line of the
// nearest reference point, along that point's normal. Unlike a distance field, whose
// gradient at a wall's known end points back along the wall, a point beyond the end of a
// known wall pulls only across it: a scan that sees a corridor's walls further ahead than
// the reference did is not dragged back.

namespace hslam::backend {

// The hits of one scan with their normals, in some frame.
struct OrientedPoints {
  std::vector<Eigen::Vector2d> points;
  std::vector<Eigen::Vector2d> normals;  // unit; zero where the neighbourhood is no line
  int size() const { return static_cast<int>(points.size()); }
  void clear() {
    points.clear();
    normals.clear();
  }
};

struct PointLineIcpOptions {
  // Hits farther than this from the laser are not used (metres).
  double max_range_m = 30.0;
  // A point's normal is fitted to the hits of its scan within this distance of it (metres),
  // at least one on each side, of one wall (`walls`; no cap on the gap: a 1° laser's hits
  // on a wall 30 m off lie 1.8 m apart).
  double normal_span_m = 0.15;
  WallGapOptions walls{0.2, 3.0, 100.0};
  // A neighbourhood is a line when its scatter's minor eigenvalue is at most this share of
  // the major one.
  double max_line_ratio = 0.1;
  // The reference cloud is hashed in cells of this size (metres).
  double hash_cell_m = 0.25;
  // Correspondences: the nearest reference point within max_distance_m (shrinking to
  // min_distance_m over the iterations), whose normal is within max_normal_angle_rad of the
  // scan point's.
  double max_distance_m = 0.5;
  double min_distance_m = 0.15;
  double max_normal_angle_rad = 0.5;
  // Residuals above this get Huber weights (metres).
  double huber_m = 0.05;
  int max_iterations = 30;
  double min_step_m = 1e-4;
  double min_step_rad = 1e-5;
  // The residual's standard deviation is never taken below this (metres).
  double min_sigma_m = 0.01;

  bool IsValid(std::string* why) const;
};

struct PointLineIcpResult {
  bool converged = false;
  Pose2 pose;
  // Information of the points alone (Σ w JᵀJ / σ², σ the residuals' spread), without the
  // prior's.
  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  int correspondences = 0;
  double inlier_share = 0.0;  // of the scan's points, those with a correspondence
  double rms_m = 0.0;         // of the final residuals
  int iterations = 0;
};

// How well a scan fits the reference at one pose.
struct PointLineFit {
  int correspondences = 0;
  double inlier_share = 0.0;  // of the scan's points with a normal
  double rms_m = 0.0;         // of their point-to-line residuals
  // Σ max(0, 1 − (r / huber_m)²) over the correspondences, per point with a normal: how
  // many points fit how closely, in one number (1: all of them exactly on a wall).
  double fit_share = 0.0;
};

class PointLineIcp {
 public:
  explicit PointLineIcp(const PointLineIcpOptions& options = {});

  const PointLineIcpOptions& options() const { return options_; }

  // The hits of `scan` within max_range_m with their normals, in the frame T_frame_robot.
  void Extract(const LaserScan& scan, const Pose2& T_frame_robot, OrientedPoints* out) const;

  // Empties the reference cloud; AddReference appends the points that have a normal, in
  // the frame T_reference_points; BuildIndex then hashes them for Align and Evaluate.
  void ClearReference();
  void AddReference(const OrientedPoints& points, const Pose2& T_reference_points = Pose2());
  void BuildIndex();
  int reference_size() const { return static_cast<int>(points_.size()); }
  const Eigen::Vector2d& reference_normal(int i) const { return normals_[i]; }

  // Refines the pose of `scan` (its points in the robot frame) from `initial`, with a prior
  // (information zero: none).
  PointLineIcpResult Align(const OrientedPoints& scan, const Pose2& initial, const Pose2& prior,
                           const Eigen::Matrix3d& prior_information) const;

  // The correspondences within min_distance_m at `pose`, and their residuals.
  PointLineFit Evaluate(const OrientedPoints& scan, const Pose2& pose) const;

 private:
  // The reference point nearest to p within max_distance whose normal is close to
  // `normal`; -1 if none.
  int Nearest(const Eigen::Vector2d& p, const Eigen::Vector2d& normal, double max_distance) const;

  const PointLineIcpOptions options_;
  std::vector<Eigen::Vector2d> points_;
  std::vector<Eigen::Vector2d> normals_;
  // The index: cells of hash_cell_m over the points' bounds, row-major from (min_x_,
  // min_y_); the points of cell c are order_[start_[c] .. start_[c + 1]).
  int min_x_ = 0, min_y_ = 0, width_ = 0, height_ = 0;
  std::vector<int> start_;
  std::vector<int> order_;
  std::vector<int> cell_of_;  // scratch: each point's cell
};

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_POINT_LINE_ICP_H_
