#include <algorithm>
#include <cstdio>
#include <iostream>
#include <limits>

#include "apps/commands.h"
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

}  // namespace

int RunInfoCommand(int argc, char** argv) {
  ArgumentParser parser("info", "Prints what a CARMEN log (plain, .gz or .bz2) contains.");
  parser.AddPositional("LOG", "the log file");
  parser.AddFlag("--strict", "fail on the first bad line instead of skipping it");
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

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
  const Status status = ScanCarmenLog(parser.Positional(0), options, visit, &log);
  if (!status.ok()) return ExitCodeFor(status);
  // Without ODOM lines, the odometry is the poses the front laser's messages carry.
  const bool odometry_from_scans = odometry_readings == 0 && front_scans_with_odometry > 0;
  if (odometry_from_scans) odometry_readings = front_scans_with_odometry;

  std::printf("log:           %s\n", parser.Positional(0).c_str());
  std::printf("duration:      %.1f s\n", last_s > first_s ? last_s - first_s : 0.0);
  std::printf("messages:     ");
  for (const auto& [type, count] : log.message_counts) std::printf(" %s %d", type.c_str(), count);
  std::printf("\n");
  for (int sensor = 0; sensor < 4; ++sensor) PrintLaser(lasers[sensor], sensor);
  if (odometry_readings == 0)
    std::printf("odometry:      none\n");
  else
    std::printf("odometry:      %zu readings%s\n", odometry_readings,
                odometry_from_scans ? " (from the laser messages: no ODOM lines)" : "");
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
