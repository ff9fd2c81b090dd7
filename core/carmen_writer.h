#ifndef HSLAM_CORE_CARMEN_WRITER_H_
#define HSLAM_CORE_CARMEN_WRITER_H_

#include <string>

#include "core/sensor_data.h"
#include "core/status.h"

namespace hslam {

// Writes a SensorLog as a CARMEN log in event order: PARAM lines first, then ODOM, laser
// (FLASER for a 180-degree front laser, ROBOTLASER1 otherwise, so that any field of view
// replays) and IMU lines. Invalid (NaN) beams are written as 0. Written atomically.
Status WriteCarmenLog(const std::string& path, const SensorLog& log);
std::string FormatCarmenLog(const SensorLog& log);

}  // namespace hslam

#endif  // HSLAM_CORE_CARMEN_WRITER_H_
