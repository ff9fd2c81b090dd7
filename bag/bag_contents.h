#ifndef HSLAM_BAG_BAG_CONTENTS_H_
#define HSLAM_BAG_BAG_CONTENTS_H_

#include <cstdint>
#include <string>
#include <vector>

#include "bag/bag_reader_options.h"
#include "bag/ros_conversions.h"
#include "core/pose2.h"
#include "core/status.h"

namespace hslam::bag {

// One topic of a bag, as `hslam info` lists it.
struct BagTopic {
  std::string topic;
  std::string type;              // the schema name, "sensor_msgs/msg/LaserScan"
  std::string message_encoding;  // "cdr" for ROS 2
  RosType kind = RosType::kOther;
  std::int64_t count = 0;
  double first_s = 0.0, last_s = 0.0;  // log times of the first and last message
  // Distinct header frame ids of the known types ("parent -> child" for odometry and
  // TF), the first few.
  std::vector<std::string> frame_ids;

  // Messages per second over the topic's span; 0 with fewer than two messages.
  double RateHz() const;
};

// What a bag holds, and which of its topics and frames the reader takes.
struct BagContents {
  std::string path;
  std::string profile;                // the MCAP header's profile ("ros2")
  std::vector<BagTopic> topics;       // sorted by topic name
  std::vector<std::string> warnings;  // a truncated file

  // The choice (BagReaderOptions applied); `selection` says why it failed, if it did.
  Status selection;
  std::string scan_topic, odom_topic, imu_topic;  // empty: none
  bool odometry_from_tf = false;                  // odom_frame -> base_frame on /tf
  std::int64_t tf_odometry_count = 0;
  std::string laser_frame, base_frame, odom_frame;
  Pose2 T_base_laser;
  bool mount_from_tf = false;  // else given in the options, or the scans' own frame

  const BagTopic* Find(const std::string& topic) const;
};

// Reads the MCAP file `path` through once (a stream: memory is one chunk), counting
// every topic's messages and decoding the frame ids of the known types and the
// transforms of /tf_static and /tf; then chooses the topics and frames. A file that
// cannot be read as MCAP is the returned error (naming the file and the byte offset);
// a choice that cannot be made (two LaserScan topics, a wrong type, no transform for the
// laser) is contents->selection, with the topics still listed.
Status ListBagTopics(const std::string& path, const BagReaderOptions& options,
                     BagContents* contents);

}  // namespace hslam::bag

#endif  // HSLAM_BAG_BAG_CONTENTS_H_
