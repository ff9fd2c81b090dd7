#ifndef HSLAM_CORE_WORLD_H_
#define HSLAM_CORE_WORLD_H_

#include <Eigen/Core>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/status.h"

namespace hslam {

// The simulator's ground-truth environment: a raster of square cells, each a wall or
// free, laid out like a map_server image (row 0 is the top, i.e. the largest y; the
// lower-left corner of the last row sits at `origin`). Points outside the raster are
// free: nothing is there to see or hit.
class World {
 public:
  static constexpr std::uint8_t kFreeCell = 0;
  static constexpr std::uint8_t kWallCell = 255;

  // An empty world (no cells): every ray misses.
  World() = default;
  // `cells` is CV_8UC1 with kWallCell for walls (any other value is free); the raster is
  // shared, not copied. Callers check the arguments (FromImage and the built-in worlds
  // do); an invalid resolution or type leaves the world empty.
  World(cv::Mat cells, double resolution_m, const Eigen::Vector2d& origin_xy_m);

  // Loads a PGM or PNG image (cv::imread, greyscale): pixels darker than 128 are walls.
  // The origin is (0, 0). Map YAML files are not read here (core does not depend on
  // mapping): pass the image and its resolution. Fails with the reason on a missing or
  // undecodable file, another extension, or a non-positive resolution.
  static Status FromImage(const std::string& path, double resolution_m, World* world);

  bool empty() const { return cells_.empty(); }
  int width_cells() const { return cells_.cols; }
  int height_cells() const { return cells_.rows; }
  double resolution_m() const { return resolution_m_; }
  const Eigen::Vector2d& origin() const { return origin_; }
  double width_m() const { return cells_.cols * resolution_m_; }
  double height_m() const { return cells_.rows * resolution_m_; }
  // The raster itself (kWallCell / kFreeCell), row 0 at the top.
  const cv::Mat& cells() const { return cells_; }

  // True when (x, y) lies inside the raster's extent.
  bool Contains(double x_m, double y_m) const;
  // True when (x, y) falls in a wall cell; false outside the raster.
  bool IsOccupied(double x_m, double y_m) const;
  // Distance from (x, y) to the nearest point of a wall cell (0 inside a wall), capped at
  // `search_radius_m` when no wall is closer.
  double ClearanceM(double x_m, double y_m, double search_radius_m) const;

  // Exact grid traversal (Amanatides & Woo, "A fast voxel traversal algorithm for ray
  // tracing", Eurographics 1987) from `origin_xy` along `angle_rad`: the distance to the
  // boundary of the first wall cell the ray enters (0 when it starts inside a wall), or
  // +inf when no wall lies within `max_range_m`. Allocation-free.
  double CastRay(const Eigen::Vector2d& origin_xy, double angle_rad, double max_range_m) const;

  // The raster as a map_server image (254 free, 0 occupied), for mapping::WriteMapFiles
  // together with resolution_m() and origin().
  cv::Mat ToMapServerImage() const;

 private:
  // Cell (ix, iy) counts columns from the left and rows from the bottom.
  bool IsWallCell(int ix, int iy) const {
    return cells_.ptr<std::uint8_t>(cells_.rows - 1 - iy)[ix] == kWallCell;
  }

  cv::Mat cells_;
  double resolution_m_ = 0.05;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
};

// A route through a world: where the robot starts and the waypoints it drives to, in
// order. Driving several laps repeats the waypoints, so a route whose last waypoint is
// its start position is a closed tour.
struct Route {
  Pose2 start_pose;
  std::vector<Eigen::Vector2d> waypoints_m;

  // Length of the polyline from the start through every waypoint, in metres.
  double LengthM() const;
};

}  // namespace hslam

#endif  // HSLAM_CORE_WORLD_H_
