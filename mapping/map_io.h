#ifndef HSLAM_MAPPING_MAP_IO_H_
#define HSLAM_MAPPING_MAP_IO_H_

#include <string>

#include <opencv2/core.hpp>

#include "core/pose2.h"
#include "core/status.h"

namespace hslam::mapping {

// A map in ROS map_server form: an 8-bit image (row 0 = top = largest y) with 254 free,
// 0 occupied and 205 unknown, its resolution and the pose of the lower-left pixel.
struct MapImage {
  cv::Mat image;                 // CV_8UC1
  double resolution_m = 0.05;    // metres per pixel
  Pose2 origin;                  // world pose of the lower-left corner of pixel (0, rows-1)
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  bool negate = false;
};

// Writes DIR/NAME.pgm (binary P5) and DIR/NAME.yaml from `yaml_path` = DIR/NAME.yaml; the
// YAML's `image` field names the PGM relative to the YAML. Both written atomically.
Status WriteMapFiles(const std::string& yaml_path, const MapImage& map);

// Reads a map_server YAML and the image it names (PGM or PNG, relative paths resolved
// against the YAML's folder). Errors name the file and the bad key or value; absurd
// sizes or resolutions are rejected.
Status ReadMapFiles(const std::string& yaml_path, MapImage* map);

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_MAP_IO_H_
