#ifndef HSLAM_CORE_ODOMETRY_INTERPOLATION_H_
#define HSLAM_CORE_ODOMETRY_INTERPOLATION_H_

#include <optional>
#include <vector>

#include "core/log_source.h"
#include "core/sensor_data.h"
#include "core/trajectory_io.h"

namespace hslam {

// The robot's odometry pose at time t, interpolated between the two readings around it
// (clamped to the first/last reading outside their span). `odometry` must be time-sorted
// and non-empty.
Pose2 OdometryAt(const std::vector<OdometryReading>& odometry, double time_s);

// One odometry pose per scan of `sensor_id`, at the scan's timestamp: the raw-odometry
// trajectory (`hslam map --method odometry`). A scan that carries the robot's odometry
// pose (FLASER, ROBOTLASER1) keeps it: that is the pose the robot had when it logged the
// scan, and the published raw-odometry scores of the radish logs are computed from it
// (interpolating ODOM instead moves aces' rotational error from 2.33 to 2.22 degrees).
// Other scans get ODOM interpolated at their time. Empty when the log has no odometry.
Trajectory OdometryAtScans(const SensorLog& log, int sensor_id = 0);
// The same for the front laser of a log source: *trajectory gets one pose per scan (none
// when the log has no odometry).
Status OdometryAtScans(const LogSource& log, Trajectory* trajectory);

// OdometryAtScans for a time-ordered stream: the readings are added as they come, and a
// scan gets the pose it carries, else the readings so far interpolated at its time (the
// last one when none is later yet: a live robot has no later reading). Keeps only the
// readings that later scans can still need.
class StreamOdometry {
 public:
  void Add(const OdometryReading& reading) { readings_.push_back(reading); }
  // nullopt when the scan carries no pose and no reading came yet.
  std::optional<Pose2> At(const LaserScan& scan);

 private:
  std::vector<OdometryReading> readings_;
};

}  // namespace hslam

#endif  // HSLAM_CORE_ODOMETRY_INTERPOLATION_H_
