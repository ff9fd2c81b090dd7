#ifndef HSLAM_BAG_BAG_READER_OPTIONS_H_
#define HSLAM_BAG_BAG_READER_OPTIONS_H_

#include <optional>
#include <string>

#include "core/pose2.h"

namespace hslam::bag {

// Which of a bag's topics and frames become the log's laser, odometry and IMU. Empty
// fields are chosen from the bag: a kind with one topic takes it; several are an error
// that lists them (choose one here).
struct BagReaderOptions {
  // The sensor_msgs/LaserScan topic mapped; empty: the bag's only one.
  std::string scan_topic;
  // The nav_msgs/Odometry topic; empty: the only one, else odom_frame -> base_frame on
  // /tf, else none. "none": no odometry.
  std::string odom_topic;
  // The sensor_msgs/Imu topic; empty: the only one, else none. "none": no IMU.
  std::string imu_topic;
  // The robot's frame: the laser's mounting is base_frame <- the scans' frame_id.
  std::string base_frame = "base_link";
  // The odometry frame of odom_frame -> base_frame on /tf (used without an odometry
  // topic); empty: base_frame's parent there.
  std::string odom_frame;
  // T_base_laser given by hand; empty: from /tf_static (or /tf).
  std::optional<Pose2> laser_mount;

  // False, with the reason in *why, for an empty base_frame or a non-finite laser_mount.
  bool IsValid(std::string* why) const;
};

}  // namespace hslam::bag

#endif  // HSLAM_BAG_BAG_READER_OPTIONS_H_
