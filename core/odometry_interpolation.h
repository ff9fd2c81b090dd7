#ifndef HSLAM_CORE_ODOMETRY_INTERPOLATION_H_
#define HSLAM_CORE_ODOMETRY_INTERPOLATION_H_

#include <vector>

#include "core/sensor_data.h"
#include "core/trajectory_io.h"

namespace hslam {

// The robot's odometry pose at time t, interpolated between the two readings around it
// (clamped to the first/last reading outside their span). `odometry` must be time-sorted
// and non-empty.
Pose2 OdometryAt(const std::vector<OdometryReading>& odometry, double time_s);

// One odometry pose per scan of `sensor_id`, at the scan's timestamp: the raw-odometry
// trajectory (`hslam map --method odometry`). Empty when the log has no odometry.
Trajectory OdometryAtScans(const SensorLog& log, int sensor_id = 0);

}  // namespace hslam

#endif  // HSLAM_CORE_ODOMETRY_INTERPOLATION_H_
