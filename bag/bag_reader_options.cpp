#include "bag/bag_reader_options.h"

#include <cmath>

namespace hslam::bag {

bool BagReaderOptions::IsValid(std::string* why) const {
  if (base_frame.empty() || base_frame == "/") {
    *why = "bag options: base_frame is empty";
    return false;
  }
  if (laser_mount && !(std::isfinite(laser_mount->x) && std::isfinite(laser_mount->y) &&
                       std::isfinite(laser_mount->yaw))) {
    *why = "bag options: laser_mount is not finite";
    return false;
  }
  return true;
}

}  // namespace hslam::bag
