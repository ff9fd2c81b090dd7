#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>

#include "apps/commands.h"
#include "bag/bag_reader.h"
#include "bag/log_format.h"
#include "core/carmen_reader.h"

namespace hslam::apps {
namespace {

// What info prints of one laser, gathered scan by scan (the log is streamed, not kept).
struct LaserSummary {
  int scans = 0;
  double first_s = 0.0, last_s = 0.0;
  int min_beams = 0, max_beams = 0;
  long long hits = 0, beams = 0;
  LaserScan first;  // the earliest scan (in time, then in the file), whose geometry is shown

  void Add(const LaserScan& scan) {
    if (scans == 0) min_beams = max_beams = scan.size();
    if (scans == 0 || scan.time_s < first_s) {
      first_s = scan.time_s;
      first = scan;
    }
    last_s = scans == 0 ? scan.time_s : std::max(last_s, scan.time_s);
    ++scans;
    min_beams = std::min(min_beams, scan.size());
    max_beams = std::max(max_beams, scan.size());
    for (int i = 0; i < scan.size(); ++i) hits += scan.IsHit(i) ? 1 : 0;
    beams += scan.size();
  }
};

void PrintLaser(const LaserSummary& laser, int sensor_id) {
  if (laser.scans == 0) return;
  const LaserScan& first = laser.first;
  const double span_s = laser.last_s - laser.first_s;
  std::printf("laser %d:       %d scans, %.2f Hz\n", sensor_id, laser.scans,
              span_s > 0 ? (laser.scans - 1) / span_s : 0.0);
  if (laser.min_beams == laser.max_beams)
    std::printf("  beams:        %d\n", laser.min_beams);
  else
    std::printf("  beams:        %d..%d\n", laser.min_beams, laser.max_beams);
  std::printf("  field of view %.1f deg (%.1f .. %.1f deg, step %.3f deg)\n",
              first.FieldOfView() * 180.0 / M_PI, first.angle_min_rad * 180.0 / M_PI,
              first.Bearing(first.size() - 1) * 180.0 / M_PI,
              first.angle_increment_rad * 180.0 / M_PI);
  std::printf("  max range:    %.2f m\n", first.range_max_m);
  std::printf("  mounting:     x %.3f m, y %.3f m, yaw %.1f deg\n", first.T_robot_laser.x,
              first.T_robot_laser.y, first.T_robot_laser.yaw * 180.0 / M_PI);
  std::printf("  valid hits:   %.1f %% of beams\n",
              laser.beams > 0 ? 100.0 * laser.hits / laser.beams : 0.0);
}

// Every topic of a bag: type, count, rate (log times), frame ids.
void PrintTopics(const bag::BagContents& contents) {
  std::size_t topic_width = 5, type_width = 4;
  for (const bag::BagTopic& topic : contents.topics) {
    topic_width = std::max(topic_width, topic.topic.size());
    type_width = std::max(type_width, topic.type.size());
  }
  std::printf("format:        MCAP%s\n",
              contents.profile.empty() ? "" : (" (profile " + contents.profile + ")").c_str());
  std::printf("topics:        %zu\n", contents.topics.size());
  for (const bag::BagTopic& topic : contents.topics) {
    std::string frames;
    for (const std::string& frame : topic.frame_ids) frames += (frames.empty() ? "" : ", ") + frame;
    std::printf("  %-*s  %-*s  %7lld msgs  %8.2f Hz  %s\n", int(topic_width), topic.topic.c_str(),
                int(type_width), topic.type.c_str(), static_cast<long long>(topic.count),
                topic.RateHz(), frames.empty() ? "-" : frames.c_str());
  }
}

// Which topics and frames became the laser, odometry and IMU.
void PrintChoice(const bag::BagContents& contents) {
  std::printf("laser topic:   %s (frame %s, mounting %s)\n", contents.scan_topic.c_str(),
              contents.laser_frame.empty() ? "-" : contents.laser_frame.c_str(),
              contents.mount_from_tf
                  ? (contents.base_frame + " <- " + contents.laser_frame + " from tf").c_str()
                  : "given or none");
  if (!contents.odom_topic.empty())
    std::printf("odometry from: %s\n", contents.odom_topic.c_str());
  else if (contents.odometry_from_tf)
    std::printf("odometry from: %s -> %s on /tf\n", contents.odom_frame.c_str(),
                contents.base_frame.c_str());
  if (!contents.imu_topic.empty()) std::printf("imu from:      %s\n", contents.imu_topic.c_str());
}

}  // namespace

int RunInfoCommand(int argc, char** argv) {
  ArgumentParser parser("info",
                        "Prints what a log contains: a CARMEN log (plain, .gz or .bz2) or a ROS 2 "
                        "bag in MCAP form (every topic, then the laser chosen).");
  parser.AddPositional("LOG", "the log file");
  parser.AddFlag("--strict", "fail on the first bad line instead of skipping it");
  AddBagOptions(&parser);
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;
  bag::BagReaderOptions bag_options;
  if (Status s = GetBagOptions(parser, &bag_options); !s.ok()) return ExitCodeFor(s);
  const std::string& path = parser.Positional(0);
  bag::LogFormat format = bag::LogFormat::kCarmen;
  if (Status s = bag::DetectLogFormat(path, &format); !s.ok()) return ExitCodeFor(s);
  if (format == bag::LogFormat::kRos1Bag || format == bag::LogFormat::kRosbag2)
    return ExitCodeFor(Status::InvalidInput(path + ": a " + bag::LogFormatName(format) +
                                            " is not read yet (CARMEN and MCAP are)"));

  CarmenReaderOptions options;
  options.strict = parser.Has("--strict");
  // Streamed: memory is one message whatever the log's length.
  LaserSummary lasers[4];
  std::size_t odometry_readings = 0, imu_readings = 0, front_scans_with_odometry = 0;
  double first_s = std::numeric_limits<double>::infinity();
  double last_s = -std::numeric_limits<double>::infinity();
  const auto seen = [&](double time_s) {
    first_s = std::min(first_s, time_s);
    last_s = std::max(last_s, time_s);
  };
  CarmenVisitor visit;
  visit.scan = [&](const LaserScan& scan) {
    seen(scan.time_s);
    if (scan.sensor_id >= 0 && scan.sensor_id < 4) lasers[scan.sensor_id].Add(scan);
    front_scans_with_odometry += scan.sensor_id == 0 && scan.odom_pose ? 1 : 0;
  };
  visit.odometry = [&](const OdometryReading& reading) {
    seen(reading.time_s);
    ++odometry_readings;
  };
  visit.imu = [&](const ImuReading& reading) {
    seen(reading.time_s);
    ++imu_readings;
  };
  SensorLog log;
  bag::BagContents contents;
  if (format == bag::LogFormat::kMcap) {
    // The topics first, so that they are listed even when no laser can be chosen.
    if (Status s = bag::ListBagTopics(path, bag_options, &contents); !s.ok()) return ExitCodeFor(s);
    std::printf("log:           %s\n", path.c_str());
    PrintTopics(contents);
    if (!contents.selection.ok()) return ExitCodeFor(contents.selection);
    if (Status s = bag::ScanBagLog(path, bag_options, visit, &log, &contents); !s.ok())
      return ExitCodeFor(s);
    PrintChoice(contents);
  } else {
    const Status status = ScanCarmenLog(path, options, visit, &log);
    if (!status.ok()) return ExitCodeFor(status);
    std::printf("log:           %s\n", path.c_str());
  }
  // Without ODOM lines, the odometry is the poses the front laser's messages carry.
  const bool odometry_from_scans = odometry_readings == 0 && front_scans_with_odometry > 0;
  if (odometry_from_scans) odometry_readings = front_scans_with_odometry;

  std::printf("duration:      %.1f s\n", last_s > first_s ? last_s - first_s : 0.0);
  if (format == bag::LogFormat::kCarmen) {
    std::printf("messages:     ");
    for (const auto& [type, count] : log.message_counts) std::printf(" %s %d", type.c_str(), count);
    std::printf("\n");
  }
  for (int sensor = 0; sensor < 4; ++sensor) PrintLaser(lasers[sensor], sensor);
  if (odometry_readings == 0)
    std::printf("odometry:      none\n");
  else
    std::printf("odometry:      %zu readings%s\n", odometry_readings,
                odometry_from_scans ? " (from the laser messages: no ODOM lines)" : "");
  for (const std::string& warning : contents.warnings)
    std::fprintf(stderr, "warning: %s\n", warning.c_str());
  std::printf("imu:           %s\n",
              imu_readings == 0 ? "none" : (std::to_string(imu_readings) + " readings").c_str());
  if (log.odometry_jumps > 0) {
    std::printf("odometry jumps: %d, taken as no motion\n", log.odometry_jumps);
    for (const std::string& warning : log.jump_warnings)
      std::fprintf(stderr, "warning: %s\n", warning.c_str());
  }
  if (log.reordered_messages > 0)
    std::printf("reordered:     %d messages whose time stamps went backwards, put in time order\n",
                log.reordered_messages);
  if (log.skipped_lines > 0) {
    std::printf("skipped lines: %d\n", log.skipped_lines);
    for (const std::string& warning : log.warnings)
      std::fprintf(stderr, "warning: %s\n", warning.c_str());
    const std::size_t unshown = static_cast<std::size_t>(log.skipped_lines) - log.warnings.size();
    if (unshown > 0) std::fprintf(stderr, "warning: ... and %zu more\n", unshown);
  }
  return 0;
}

}  // namespace hslam::apps
