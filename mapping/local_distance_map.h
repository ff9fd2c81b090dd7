#ifndef HSLAM_MAPPING_LOCAL_DISTANCE_MAP_H_
#define HSLAM_MAPPING_LOCAL_DISTANCE_MAP_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>

#include "mapping/occupancy_grid.h"

namespace hslam::mapping {

struct LocalDistanceMapOptions {
  // Half side of the square window around the centre, metres: the laser's useful range
  // plus the largest expected pose error.
  double half_size_m = 10.0;
  // Cells known with p >= this are obstacles.
  double occupied_probability = 0.65;
  // Distances are clipped here (metres): far from walls only the direction matters.
  double max_distance_m = 1.0;

  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

// The distance to the nearest obstacle over a square window of an occupancy grid, sampled
// at cell centres and read with bilinear interpolation, so that a scan-to-map matcher gets
// a continuous residual and its gradient. Rebuilt (not updated) for each window: one
// cv::distanceTransform over the window, the buffers reused between builds.
class LocalDistanceMap {
 public:
  // The options must be valid; invalid options abort.
  explicit LocalDistanceMap(const LocalDistanceMapOptions& options = {});
  LocalDistanceMap(const LocalDistanceMap&) = delete;
  LocalDistanceMap& operator=(const LocalDistanceMap&) = delete;

  // Rebuilds the window centred on `center_world` from the grid's obstacle cells. Cells
  // outside the grid's known area are free. Returns the number of obstacle cells found;
  // with none, every distance is max_distance_m.
  int Build(const OccupancyGrid& grid, const Eigen::Vector2d& center_world);
  // The same over the box [min_world, max_world] (clipped to the half_size square around
  // its centre): a window fitted to a scan's end points costs a fraction of the square.
  int Build(const OccupancyGrid& grid, const Eigen::Vector2d& min_world,
            const Eigen::Vector2d& max_world);

  // Distance (metres, clipped to max_distance_m) at a world point, bilinearly
  // interpolated between cell centres; off the window, max_distance_m.
  double Distance(const Eigen::Vector2d& p_world) const;
  // The same with the gradient d(distance)/d(p_world) in *gradient (zero off the window).
  double DistanceAndGradient(const Eigen::Vector2d& p_world, Eigen::Vector2d* gradient) const;

  const LocalDistanceMapOptions& options() const { return options_; }
  int obstacle_count() const { return obstacle_count_; }
  // Whether a world point lies inside the window.
  bool Contains(const Eigen::Vector2d& p_world) const;

 private:
  const LocalDistanceMapOptions options_;
  double resolution_m_ = 0.05;
  double inv_resolution_ = 20.0;
  // Cell (0, 0) of the window is grid cell (min_cell_x_, min_cell_y_).
  int min_cell_x_ = 0;
  int min_cell_y_ = 0;
  int width_ = 0;
  int height_ = 0;
  int obstacle_count_ = 0;
  cv::Mat obstacles_;  // CV_8UC1, 0 on obstacles
  cv::Mat distance_;   // CV_32FC1, metres, clipped
};

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_LOCAL_DISTANCE_MAP_H_
