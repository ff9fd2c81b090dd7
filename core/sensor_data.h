#ifndef HSLAM_CORE_SENSOR_DATA_H_
#define HSLAM_CORE_SENSOR_DATA_H_

#include <cmath>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/pose2.h"

namespace hslam {

// One sweep of a 2D laser range finder. Beam i has bearing angle_min_rad +
// i * angle_increment_rad in the laser frame. Invalid beams (NaN, inf, zero or negative
// in the log) are stored as NaN; a reading >= range_max_m is a max-range return (no hit).
struct LaserScan {
  double time_s = 0.0;
  int sensor_id = 0;  // 0 = front laser (FLASER, ROBOTLASER1, RAWLASER1), 1 = rear, ...
  double angle_min_rad = -M_PI / 2.0;
  double angle_increment_rad = M_PI / 180.0;
  double range_min_m = 0.0;
  double range_max_m = 80.0;
  std::vector<float> ranges_m;
  Pose2 T_robot_laser;             // mounting of the laser on the robot
  std::optional<Pose2> odom_pose;  // robot odometry pose carried by the message, if any

  int size() const { return static_cast<int>(ranges_m.size()); }
  double Bearing(int i) const { return angle_min_rad + i * angle_increment_rad; }
  double FieldOfView() const { return angle_increment_rad * (ranges_m.empty() ? 0 : size() - 1); }
  // A beam that hit something within the sensor's range. Readings within 0.1 mm of
  // range_max_m are max-range returns (the max is often stored in float precision).
  bool IsHit(int i) const {
    const float r = ranges_m[i];
    return std::isfinite(r) && r > range_min_m && r < range_max_m - kMaxRangeTolerance_m;
  }
  static constexpr double kMaxRangeTolerance_m = 1e-4;
};

// A wheel-odometry pose (integrated by the robot) with its velocities.
struct OdometryReading {
  double time_s = 0.0;
  Pose2 pose;
  double tv_mps = 0.0;
  double rv_radps = 0.0;
};

// A planar IMU sample: yaw rate and the two horizontal accelerations, in the robot frame.
struct ImuReading {
  double time_s = 0.0;
  double gyro_z_radps = 0.0;
  double accel_x_mps2 = 0.0;
  double accel_y_mps2 = 0.0;
};

// What a log holds, each kind in its own time-sorted vector, plus `events`: the one
// time-ordered stream that consumers replay.
struct SensorLog {
  enum class Kind : std::uint8_t { kLaser, kOdometry, kImu };
  struct Event {
    Kind kind;
    std::uint32_t index;  // into scans, odometry or imu
    double time_s;
  };

  std::vector<LaserScan> scans;
  std::vector<OdometryReading> odometry;
  std::vector<ImuReading> imu;
  std::vector<Event> events;
  std::map<std::string, std::string> params;  // PARAM name -> value
  std::map<std::string, int> message_counts;  // per message type, as read
  bool odometry_from_scans = false;           // no ODOM lines: taken from the laser messages
  int skipped_lines = 0;
  // Messages whose time stamp was earlier than the previous message of their kind: the
  // reader sorts each kind by time (stable, so repeated stamps keep the file's order).
  int reordered_messages = 0;
  std::vector<std::string> warnings;  // the first few skipped lines, with file:line
  // Odometry poses that jumped faster than any robot drives (CarmenReaderOptions::
  // max_odometry_speed_mps), each taken as no motion, and the first few with file:line.
  int odometry_jumps = 0;
  std::vector<std::string> jump_warnings;

  // Rebuilds `events` from the three vectors (stable by time, lasers after odometry at
  // equal times so that a scan sees the odometry of its own instant).
  void BuildEventStream();
  // Scans of one sensor (the front laser by default).
  std::vector<const LaserScan*> ScansOf(int sensor_id = 0) const;
  double Duration() const;
};

}  // namespace hslam

#endif  // HSLAM_CORE_SENSOR_DATA_H_
