#include <cmath>
#include <cstdio>
#include <iostream>

#include "apps/commands.h"
#include "bag/bag_log_stream.h"
#include "bag/log_format.h"

namespace hslam::apps {

void WriteReportHeader(const ReportHeader& header, JsonWriter* json) {
  json->Key("hslam_version").Value(kHslamVersion);
  json->Key("log").Value(header.log_path);
  if (!header.map_path.empty()) json->Key("map").Value(header.map_path);
  json->Key("method").Value(header.method);
  if (!header.mode.empty()) json->Key("mode").Value(header.mode);
  json->Key("motion").Value(header.motion);
  json->Key("seed").Value(static_cast<long long>(header.seed));
  if (!header.config_path.empty()) json->Key("config").Value(header.config_path);
  if (!header.config_overrides.empty()) {
    json->Key("config_overrides").BeginArray();
    for (const std::string& assignment : header.config_overrides) json->Value(assignment);
    json->EndArray();
  }
}

void WriteRunTimes(double wall_time_s, double log_duration_s, const TimingSummary& per_scan,
                   JsonWriter* json) {
  json->Key("wall_time_s").Value(wall_time_s);
  json->Key("real_time_factor").Value(wall_time_s > 0 ? log_duration_s / wall_time_s : 0.0);
  json->Key("ms_per_scan").BeginObject();
  json->Key("mean").Value(per_scan.mean_ms);
  json->Key("median").Value(per_scan.median_ms);
  json->Key("max").Value(per_scan.max_ms);
  json->Key("first_tenth_mean").Value(per_scan.first_tenth_mean_ms);
  json->Key("last_tenth_mean").Value(per_scan.last_tenth_mean_ms);
  json->EndObject();
}

void AddConfigurationOptions(const std::string& example, ArgumentParser* parser) {
  parser->AddOption("--config", "FILE", "configuration file (YAML; see hslam config --dump)");
  parser->AddRepeatedOption("--set", "KEY=VALUE",
                            "override one configuration key (e.g. " + example + ")");
}

std::string Num(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%g", value);
  return buffer;
}

int NothingWritten(const std::string& prefix, const InterruptFlag& interrupt,
                   const std::string& dir) {
  std::cerr << prefix << ": interrupted before any scan was placed; nothing written to " << dir
            << "\n";
  return interrupt.exit_code();
}

int ExitCodeFor(const Status& status) {
  if (status.ok()) return 0;
  std::cerr << status.message() << "\n";
  return status.code() == Status::Code::kInvalidInput ? 2 : 1;
}

namespace {

// Warns (unless quiet) of what reading the log found: skipped lines, odometry jumps,
// reordered time stamps (a stream's summary).
void WarnOfReading(const std::string& path, const SensorLog& log, bool quiet) {
  if (log.skipped_lines > 0 && !quiet) {
    for (const std::string& warning : log.warnings) std::cerr << "warning: " << warning << "\n";
    const std::size_t unshown = static_cast<std::size_t>(log.skipped_lines) - log.warnings.size();
    if (unshown > 0)
      std::cerr << "warning: ... and " << unshown << " more (skipped_lines in report.json)\n";
    std::cerr << "warning: " << log.skipped_lines << " bad lines skipped in " << path << "\n";
  }
  if (log.odometry_jumps > 0 && !quiet) {
    for (const std::string& warning : log.jump_warnings)
      std::cerr << "warning: " << warning << "\n";
    std::cerr << "warning: " << log.odometry_jumps << " odometry jumps taken as no motion in "
              << path << "\n";
  }
  if (log.reordered_messages > 0 && !quiet)
    std::cerr << "warning: " << log.reordered_messages
              << " messages with time stamps going backwards were put in time order in " << path
              << "\n";
}

Status NoFrontLaser(const std::string& path) {
  return Status::InvalidInput(path + ": no laser scans (front laser) in log");
}

}  // namespace

Status OpenLogForMapping(const std::string& path, const CarmenReaderOptions& options,
                         const bag::BagReaderOptions& bag_options, bool quiet,
                         std::unique_ptr<RecordedLog>* log) {
  bag::LogFormat format = bag::LogFormat::kCarmen;
  if (Status s = bag::DetectLogFormat(path, &format); !s.ok()) return s;
  if (format == bag::LogFormat::kRos1Bag || format == bag::LogFormat::kRosbag2)
    return Status::InvalidInput(path + ": a " + bag::LogFormatName(format) +
                                " is not read yet (CARMEN and MCAP are): convert it to MCAP");
  if (format == bag::LogFormat::kMcap) {
    std::unique_ptr<bag::BagLogStream> stream;
    if (Status s = bag::BagLogStream::Open(path, bag_options, &stream); !s.ok()) return s;
    if (!quiet)
      for (const std::string& warning : stream->summary().warnings)
        std::cerr << "warning: " << warning << "\n";
    *log = std::move(stream);
  } else {
    std::unique_ptr<CarmenLogStream> stream;
    if (Status s = CarmenLogStream::Open(path, options, &stream); !s.ok()) return s;
    *log = std::move(stream);
  }
  WarnOfReading(path, (*log)->summary(), quiet);
  return (*log)->counts().front_scans == 0 ? NoFrontLaser(path) : Status::Ok();
}

void AddBagOptions(ArgumentParser* parser) {
  parser->AddOption("--scan-topic", "TOPIC",
                    "bag: the sensor_msgs/LaserScan topic (default: the only one)");
  parser->AddOption("--odom-topic", "TOPIC",
                    "bag: the nav_msgs/Odometry topic (default: the only one, else odom -> "
                    "base_link on /tf; 'none': no odometry)");
  parser->AddOption("--imu-topic", "TOPIC",
                    "bag: the sensor_msgs/Imu topic (default: the only one; 'none': no IMU)");
  parser->AddOption("--base-frame", "FRAME", "bag: the robot's frame", "base_link");
  parser->AddOption("--odom-frame", "FRAME",
                    "bag: the odometry frame on /tf (default: base frame's parent there)");
  parser->AddOption("--laser-mount", "X,Y,YAW",
                    "bag: the laser's mounting on the robot (m, m, rad) instead of /tf_static");
}

Status GetBagOptions(const ArgumentParser& parser, bag::BagReaderOptions* options) {
  options->scan_topic = parser.Get("--scan-topic");
  options->odom_topic = parser.Get("--odom-topic");
  options->imu_topic = parser.Get("--imu-topic");
  options->base_frame = parser.Get("--base-frame");
  options->odom_frame = parser.Get("--odom-frame");
  if (!parser.Has("--laser-mount")) return Status::Ok();
  const std::string text = parser.Get("--laser-mount");
  double x = 0, y = 0, yaw = 0;
  char end = 0;
  if (std::sscanf(text.c_str(), "%lf,%lf,%lf%c", &x, &y, &yaw, &end) != 3 || !std::isfinite(x) ||
      !std::isfinite(y) || !std::isfinite(yaw))
    return Status::InvalidInput("--laser-mount needs x,y,yaw (m, m, rad), got '" + text + "'");
  options->laser_mount = Pose2(x, y, yaw);
  return Status::Ok();
}

int ParseOrExit(ArgumentParser& parser, int argc, char** argv) {
  const Status status = parser.Parse(argc, argv, 2);
  if (!status.ok()) return ExitCodeFor(status);
  if (parser.help_requested()) {
    std::cout << parser.Help();
    return 0;
  }
  return -1;
}

}  // namespace hslam::apps
