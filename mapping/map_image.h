#ifndef HSLAM_MAPPING_MAP_IMAGE_H_
#define HSLAM_MAPPING_MAP_IMAGE_H_

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/status.h"
#include "mapping/map_io.h"

namespace hslam::mapping {

// One trajectory to draw on a map picture.
struct TrajectoryOverlay {
  std::vector<Pose2> poses;          // world frame, in order
  cv::Scalar colour_bgr{0, 0, 255};  // OpenCV channel order: blue, green, red
  std::string label;                 // legend text; empty: not in the legend
};

struct MapPngOptions {
  // Crop to the known pixels (value != 205) and the trajectories, plus the margin; when
  // false the whole image is drawn.
  bool crop_to_known = true;
  int crop_margin_px = 20;
  // Each map pixel becomes scale × scale output pixels (1..16), so thin lines and text stay
  // readable on small maps.
  int scale = 1;
  int line_thickness_px = 2;
  bool draw_scale_bar = true;
  bool draw_legend = true;
};

// Continuous pixel coordinates (x = column, y = row) of a world point: pixel (c, r) covers
// [c, c+1) × [r, r+1), row 0 at the top (largest y), the origin pose at the lower-left
// corner (0, rows).
cv::Point2d WorldToPixel(const MapImage& map, const Eigen::Vector2d& p_world);
// The inverse of WorldToPixel.
Eigen::Vector2d PixelToWorld(const MapImage& map, const cv::Point2d& pixel);

// A distinct colour per trajectory index (cycles after 8), none of them grey.
cv::Scalar TrajectoryColour(int index);

// The map in colour (free white, occupied black, unknown grey) with every trajectory as a
// polyline in its colour, a circle at its start and a square at its end, a labelled scale
// bar (a round 1-2-5 length about a fifth of the width) and a legend. CV_8UC3 (BGR).
// An empty map image gives an empty result.
cv::Mat RenderMap(const MapImage& map, const std::vector<TrajectoryOverlay>& trajectories,
                  const MapPngOptions& options = {});

// RenderMap encoded as PNG and written atomically to `path`. Fails on an empty map, invalid
// options or an unwritable path.
Status WriteMapPng(const std::string& path, const MapImage& map,
                   const std::vector<TrajectoryOverlay>& trajectories,
                   const MapPngOptions& options = {});

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_MAP_IMAGE_H_
