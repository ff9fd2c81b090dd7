#ifndef HSLAM_BAG_BAG_READER_H_
#define HSLAM_BAG_BAG_READER_H_

#include <string>

#include "bag/bag_contents.h"
#include "bag/bag_reader_options.h"
#include "core/carmen_reader.h"
#include "core/sensor_data.h"
#include "core/status.h"

namespace hslam::bag {

// Reads a ROS 2 bag in MCAP form into one time-ordered SensorLog, as ReadCarmenLog does a
// CARMEN log: the chosen sensor_msgs/LaserScan topic (bag/ros_conversions.h: time =
// header.stamp, or the log time when the stamp is zero; mounting from /tf_static), the
// nav_msgs/Odometry topic (pose x, y, yaw; twist linear.x, angular.z) or, without one,
// odom -> base_link on /tf, and the sensor_msgs/Imu topic (angular_velocity.z,
// linear_acceleration.x/y). Each kind stable-sorted by time (reordered_messages counts the
// steps back), message_counts per topic, warnings: a truncated file. Errors (one line,
// naming the file and the byte offset of the record): not MCAP, a corrupt record or
// chunk, an unknown compression, a CDR overrun, a topic that cannot be chosen or has
// the wrong type, ranges that do not match their angles, no transform for the laser.
Status ReadBagLog(const std::string& path, const BagReaderOptions& options, SensorLog* log);

// The same messages, handed to `visit` in file order and not kept: memory is one chunk
// of the file, whatever its length. Two passes (bag/bag_contents.h first, to choose the
// topics and find the laser's mounting). *summary gets all but the messages; *contents,
// if given, the topic list and the choice.
Status ScanBagLog(const std::string& path, const BagReaderOptions& options,
                  const CarmenVisitor& visit, SensorLog* summary, BagContents* contents = nullptr);

// ScanBagLog's second pass: the chosen topics of a listed bag (ListBagTopics, whose
// selection must be ok) decoded in file order. Stops early, with Ok, once *stop (if given)
// is set by a visitor.
Status DecodeBagTopics(const BagContents& contents, const CarmenVisitor& visit, SensorLog* summary,
                       const bool* stop = nullptr);

}  // namespace hslam::bag

#endif  // HSLAM_BAG_BAG_READER_H_
