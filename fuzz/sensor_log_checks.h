#ifndef HSLAM_FUZZ_SENSOR_LOG_CHECKS_H_
#define HSLAM_FUZZ_SENSOR_LOG_CHECKS_H_

#include <cmath>
#include <cstddef>
#include <string>

#include "core/sensor_data.h"
#include "fuzz/fuzz_support.h"

namespace hslam::fuzz {

// What every log reader promises of a log it read without error: the event stream holds
// every message in time order; scans have beams, finite times, angles, bearings, max range
// and mounting, and an invalid beam is NaN; odometry and IMU readings are finite; each
// warning is one line.
inline void CheckSensorLog(const SensorLog& log) {
  Check(log.events.size() == log.scans.size() + log.odometry.size() + log.imu.size(),
        "the event stream misses messages");
  for (std::size_t i = 1; i < log.events.size(); ++i)
    Check(log.events[i - 1].time_s <= log.events[i].time_s, "events are not in time order");
  for (const LaserScan& scan : log.scans) {
    Check(scan.size() > 0, "a scan without beams");
    Check(std::isfinite(scan.time_s), "a scan time is not finite");
    Check(std::isfinite(scan.angle_min_rad) && std::isfinite(scan.angle_increment_rad),
          "scan angles are not finite");
    Check(std::isfinite(scan.Bearing(scan.size() - 1)), "a beam bearing is not finite");
    Check(std::isfinite(scan.range_max_m) && scan.range_max_m > 0.0,
          "the maximum range is not positive and finite");
    Check(Finite(scan.T_robot_laser), "the laser mounting is not finite");
    if (scan.odom_pose) Check(Finite(*scan.odom_pose), "a scan's odometry pose is not finite");
    for (const float r : scan.ranges_m)
      Check(std::isnan(r) || (std::isfinite(r) && r > 0.0f), "an invalid beam is not NaN");
  }
  for (const OdometryReading& odometry : log.odometry)
    Check(std::isfinite(odometry.time_s) && Finite(odometry.pose), "odometry is not finite");
  for (const ImuReading& imu : log.imu)
    Check(std::isfinite(imu.time_s) && std::isfinite(imu.gyro_z_radps) &&
              std::isfinite(imu.accel_x_mps2) && std::isfinite(imu.accel_y_mps2),
          "an IMU reading is not finite");
  for (const std::string& warning : log.warnings)
    Check(OneLine(warning), "a warning is not one line");
}

}  // namespace hslam::fuzz

#endif  // HSLAM_FUZZ_SENSOR_LOG_CHECKS_H_
