#ifndef HSLAM_BAG_ROS_CONVERSIONS_H_
#define HSLAM_BAG_ROS_CONVERSIONS_H_

#include <cstdint>
#include <string>

#include "bag/ros_messages.h"
#include "core/pose2.h"
#include "core/sensor_data.h"

namespace hslam::bag {

// The ROS 2 types the bag reader knows, by their schema name ("sensor_msgs/msg/LaserScan";
// the ROS 1 spelling "sensor_msgs/LaserScan" is accepted too).
enum class RosType { kOther, kLaserScan, kOdometry, kImu, kTfMessage };
RosType RosTypeOf(const std::string& schema_name);
const char* RosTypeName(RosType type);  // "sensor_msgs/msg/LaserScan", ...

// A message's time: its header stamp, or the bag's log time when the stamp is zero.
double MessageTime(const RosHeader& header, std::uint64_t log_time_ns);
double NanosecondsToSeconds(std::uint64_t ns);

// The planar pose (x, y, yaw) of a 3D position and orientation.
Pose2 PlanarPose(const RosVector3& position, const RosQuaternion& orientation);

// Whether every number HybridSLAM takes from the message is finite (a NaN pose would
// poison everything after it: such a message is an error, not a reading).
bool IsFinite(const RosOdometry& odometry);
bool IsFinite(const RosImu& imu);
bool IsFinite(const RosTransform& transform);

// A LaserScan as HybridSLAM keeps it (core/sensor_data.h), mounted at T_base_laser.
// Angles: a float that is the rounding of a whole number of steps of pi (0.25 deg, pi / k)
// is taken as that value in double, else as it is (see AngleFromFloat in the source).
// Ranges: NaN, -inf, zero, negative or below range_min are invalid beams (NaN); +inf (REP
// 117: nothing within range) becomes range_max, a max-range return; readings above
// range_max stay as they are (also max-range returns, no hit). False, with the reason in
// *why, when the ranges do not match the angle fields (count != (angle_max - angle_min) /
// angle_increment + 1, give or take one for drivers that count the end beam differently)
// or the fields are not finite or the range limits not positive.
bool ToLaserScan(const RosLaserScan& ros, double time_s, const Pose2& T_base_laser, LaserScan* scan,
                 std::string* why);

}  // namespace hslam::bag

#endif  // HSLAM_BAG_ROS_CONVERSIONS_H_
