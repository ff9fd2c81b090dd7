#ifndef HSLAM_MAPPING_MAP_IO_H_
#define HSLAM_MAPPING_MAP_IO_H_

#include <cstdint>
#include <opencv2/core.hpp>
#include <string>

#include "core/pose2.h"
#include "core/status.h"

namespace hslam::mapping {

// How map_server turns pixel values into occupancy (the YAML's optional `mode`).
enum class MapMode { kTrinary, kScale, kRaw };

// map_server's trinary pixel values.
constexpr std::uint8_t kFreePixel = 254;
constexpr std::uint8_t kOccupiedPixel = 0;
constexpr std::uint8_t kUnknownPixel = 205;

// A map in ROS map_server form: an 8-bit image (row 0 = top = largest y) with 254 free,
// 0 occupied and 205 unknown, its resolution and the pose of the lower-left pixel.
struct MapImage {
  cv::Mat image;               // CV_8UC1
  double resolution_m = 0.05;  // metres per pixel
  Pose2 origin;                // world pose of the lower-left corner of pixel (0, rows-1)
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  bool negate = false;
  MapMode mode = MapMode::kTrinary;
};

// Largest image side, in pixels, accepted by the reader and the writers (a 2 km building
// at 5 cm); larger values in a file are treated as corrupt rather than allocated.
constexpr int kMaxMapImageSide = 40000;

// Writes DIR/NAME.pgm (binary P5) and DIR/NAME.yaml from `yaml_path` = DIR/NAME.yaml; the
// YAML's `image` field names the PGM relative to the YAML. Both written atomically (the
// PGM first, so a reader that sees the YAML finds its image). DIR is created if missing.
// Fails, writing nothing, on an empty or non-8-bit image or an invalid resolution,
// origin or threshold.
Status WriteMapFiles(const std::string& yaml_path, const MapImage& map);

// Reads a map_server YAML and the image it names (PGM or PNG, relative paths resolved
// against the YAML's folder). Errors name the file and the bad key or value; absurd
// sizes or resolutions are rejected. Required keys: image, resolution, origin (3 numbers),
// occupied_thresh, free_thresh, negate (0/1 or a bool); `mode` (trinary, scale, raw) is
// optional; other keys are ignored. The image is returned as stored (colour images
// converted to grey); TrinaryImage() applies the thresholds.
Status ReadMapFiles(const std::string& yaml_path, MapImage* map);

// The map as map_server reads it, in the writer's values: occupancy p = (255 − v) / 255
// (v / 255 when negated; in raw mode v / 100 for v <= 100, unknown above); p > occupied_thresh
// gives 0, p < free_thresh 254, anything else 205.
cv::Mat TrinaryImage(const MapImage& map);

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_MAP_IO_H_
