#ifndef HSLAM_BAG_ROS_MESSAGES_H_
#define HSLAM_BAG_ROS_MESSAGES_H_

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hslam::bag {

// The fields HybridSLAM uses of the ROS 2 messages it reads, decoded from CDR
// (bag/cdr_reader.h). Field order and types are those of the .msg definitions (ROS 2
// Humble..Jazzy; unchanged since Foxy). Each Decode* returns false with a one-line reason
// in *why naming the field ("CDR overrun reading ranges: ..."); it never reads out of
// bounds. Trailing bytes after the last field are allowed (a newer message version).

// builtin_interfaces/msg/Time + std_msgs/msg/Header.
struct RosHeader {
  std::int32_t stamp_sec = 0;
  std::uint32_t stamp_nanosec = 0;
  std::string frame_id;

  bool stamp_is_zero() const { return stamp_sec == 0 && stamp_nanosec == 0; }
};

// sensor_msgs/msg/LaserScan (intensities skipped).
struct RosLaserScan {
  RosHeader header;
  float angle_min = 0, angle_max = 0, angle_increment = 0;
  float time_increment = 0, scan_time = 0;
  float range_min = 0, range_max = 0;
  std::vector<float> ranges;
};

// geometry_msgs Vector3 / Quaternion / Pose as plain doubles.
struct RosVector3 {
  double x = 0, y = 0, z = 0;
};
struct RosQuaternion {
  double x = 0, y = 0, z = 0, w = 1;
  // Heading of the rotation about z (ZYX Euler yaw), in (-pi, pi].
  double Yaw() const;
};

// nav_msgs/msg/Odometry (covariances skipped).
struct RosOdometry {
  RosHeader header;
  std::string child_frame_id;
  RosVector3 position;
  RosQuaternion orientation;
  RosVector3 linear_velocity;   // twist.twist.linear, in child_frame_id
  RosVector3 angular_velocity;  // twist.twist.angular
};

// sensor_msgs/msg/Imu (orientation and covariances skipped).
struct RosImu {
  RosHeader header;
  RosVector3 angular_velocity;
  RosVector3 linear_acceleration;
};

// geometry_msgs/msg/TransformStamped.
struct RosTransform {
  RosHeader header;  // header.frame_id is the parent
  std::string child_frame_id;
  RosVector3 translation;
  RosQuaternion rotation;
};

// tf2_msgs/msg/TFMessage.
struct RosTfMessage {
  std::vector<RosTransform> transforms;
};

bool DecodeLaserScan(const std::uint8_t* data, std::size_t size, RosLaserScan* scan,
                     std::string* why);
bool DecodeOdometry(const std::uint8_t* data, std::size_t size, RosOdometry* odometry,
                    std::string* why);
bool DecodeImu(const std::uint8_t* data, std::size_t size, RosImu* imu, std::string* why);
bool DecodeTfMessage(const std::uint8_t* data, std::size_t size, RosTfMessage* tf,
                     std::string* why);
// The std_msgs/Header that starts a message (any of the above but TFMessage).
bool DecodeHeader(const std::uint8_t* data, std::size_t size, RosHeader* header, std::string* why);

}  // namespace hslam::bag

#endif  // HSLAM_BAG_ROS_MESSAGES_H_
