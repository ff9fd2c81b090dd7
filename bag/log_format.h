#ifndef HSLAM_BAG_LOG_FORMAT_H_
#define HSLAM_BAG_LOG_FORMAT_H_

#include <string>

#include "core/status.h"

namespace hslam::bag {

enum class LogFormat {
  kCarmen,   // CARMEN text, plain or gzip / bzip2 compressed
  kMcap,     // an MCAP file (ROS 2's default bag storage)
  kRos1Bag,  // a ROS 1 bag, version 2.0
  kRosbag2,  // a rosbag2 folder (metadata.yaml beside .db3 or .mcap files)
};

// "CARMEN", "MCAP", "ROS 1 bag", "rosbag2 folder".
const char* LogFormatName(LogFormat format);

// Tells a log's format by its first bytes, never by its name: "\x89MCAP0\r\n" is MCAP,
// "#ROSBAG V2.0\n" a ROS 1 bag, gzip (1f 8b) or bzip2 ("BZh") magic or text without NUL
// bytes CARMEN; a folder with metadata.yaml is a rosbag2 bag. Binary data of no known
// format is an InvalidInput naming the file. A path with nothing to read (missing,
// unreadable, empty, another folder) is taken as CARMEN: its reader names the problem.
Status DetectLogFormat(const std::string& path, LogFormat* format);

}  // namespace hslam::bag

#endif  // HSLAM_BAG_LOG_FORMAT_H_
