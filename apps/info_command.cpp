#include <cstdio>
#include <iostream>

#include "apps/commands.h"
#include "core/carmen_reader.h"

namespace hslam::apps {
namespace {

void PrintLaser(const SensorLog& log, int sensor_id) {
  const std::vector<const LaserScan*> scans = log.ScansOf(sensor_id);
  if (scans.empty()) return;
  const LaserScan& first = *scans.front();
  int min_beams = first.size(), max_beams = first.size();
  long long hits = 0, beams = 0;
  for (const LaserScan* scan : scans) {
    min_beams = std::min(min_beams, scan->size());
    max_beams = std::max(max_beams, scan->size());
    for (int i = 0; i < scan->size(); ++i) hits += scan->IsHit(i) ? 1 : 0;
    beams += scan->size();
  }
  const double span_s = scans.back()->time_s - first.time_s;
  std::printf("laser %d:       %zu scans, %.2f Hz\n", sensor_id, scans.size(),
              span_s > 0 ? (scans.size() - 1) / span_s : 0.0);
  if (min_beams == max_beams)
    std::printf("  beams:        %d\n", min_beams);
  else
    std::printf("  beams:        %d..%d\n", min_beams, max_beams);
  std::printf("  field of view %.1f deg (%.1f .. %.1f deg, step %.3f deg)\n",
              first.FieldOfView() * 180.0 / M_PI, first.angle_min_rad * 180.0 / M_PI,
              first.Bearing(first.size() - 1) * 180.0 / M_PI,
              first.angle_increment_rad * 180.0 / M_PI);
  std::printf("  max range:    %.2f m\n", first.range_max_m);
  std::printf("  mounting:     x %.3f m, y %.3f m, yaw %.1f deg\n", first.T_robot_laser.x,
              first.T_robot_laser.y, first.T_robot_laser.yaw * 180.0 / M_PI);
  std::printf("  valid hits:   %.1f %% of beams\n", beams > 0 ? 100.0 * hits / beams : 0.0);
}

}  // namespace

int RunInfoCommand(int argc, char** argv) {
  ArgumentParser parser("info", "Prints what a CARMEN log (plain, .gz or .bz2) contains.");
  parser.AddPositional("LOG", "the log file");
  parser.AddFlag("--strict", "fail on the first bad line instead of skipping it");
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

  CarmenReaderOptions options;
  options.strict = parser.Has("--strict");
  SensorLog log;
  const Status status = ReadCarmenLog(parser.Positional(0), options, &log);
  if (!status.ok()) return ExitCodeFor(status);

  std::printf("log:           %s\n", parser.Positional(0).c_str());
  std::printf("duration:      %.1f s\n", log.Duration());
  std::printf("messages:     ");
  for (const auto& [type, count] : log.message_counts) std::printf(" %s %d", type.c_str(), count);
  std::printf("\n");
  for (int sensor = 0; sensor < 4; ++sensor) PrintLaser(log, sensor);
  if (log.odometry.empty())
    std::printf("odometry:      none\n");
  else
    std::printf("odometry:      %zu readings%s\n", log.odometry.size(),
                log.odometry_from_scans ? " (from the laser messages: no ODOM lines)" : "");
  std::printf("imu:           %s\n",
              log.imu.empty() ? "none" : (std::to_string(log.imu.size()) + " readings").c_str());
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
