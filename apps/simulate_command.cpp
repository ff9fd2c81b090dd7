// `hslam simulate`: drives the simulated robot through a built-in or image world and
// writes the CARMEN log, the ground truth and the world map (SPEC §2.2, §3).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string_view>
#include <vector>

#include "apps/commands.h"
#include "core/builtin_worlds.h"
#include "core/carmen_writer.h"
#include "core/file_io.h"
#include "core/line_reader.h"
#include "core/simulator.h"
#include "core/text_parsing.h"
#include "core/trajectory_io.h"
#include "mapping/map_io.h"

namespace hslam::apps {
namespace {

constexpr char kPrefix[] = "hslam simulate: ";

// Bad input from the library gets the command's name in front of its reason.
Status WithPrefix(const Status& status) {
  if (status.code() != Status::Code::kInvalidInput) return status;
  return Status::InvalidInput(kPrefix + status.message());
}

bool IsBuiltinWorld(const std::string& name) {
  for (const std::string& builtin : BuiltinWorldNames())
    if (name == builtin) return true;
  return false;
}

// A world that is not built in names an image file: it has a folder or an extension
// (World::FromImage then insists on .pgm or .png). A bare word is a mistyped name.
bool LooksLikeAPath(const std::string& world) {
  return world.find('/') != std::string::npos || world.find('.') != std::string::npos;
}

// A waypoint file: one "x y" pair (metres) per line, blank lines and '#' comments
// allowed. The first point is the start, facing the second; the rest are driven in order.
Status ReadWaypoints(const std::string& path, Route* route) {
  std::unique_ptr<LineReader> reader;
  Status status = LineReader::Open(path, &reader);
  if (!status.ok()) return status;
  std::vector<Eigen::Vector2d> points;
  Tokens tokens;
  std::string_view line;
  while (reader->Next(&line)) {
    Tokenize(line, &tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    double x = 0.0;
    double y = 0.0;
    if (tokens.size() != 2 || !ParseFiniteDouble(tokens[0], &x) ||
        !ParseFiniteDouble(tokens[1], &y)) {
      return Status::InvalidInput(path + ":" + std::to_string(reader->line_number()) +
                                  ": expected a waypoint 'x y' in metres");
    }
    points.emplace_back(x, y);
  }
  if (!reader->status().ok()) return reader->status();
  if (points.size() < 2)
    return Status::InvalidInput(path + ": needs at least two waypoints (the start and one more)");
  const Eigen::Vector2d heading = points[1] - points[0];
  route->start_pose = Pose2(points[0].x(), points[0].y(), std::atan2(heading.y(), heading.x()));
  route->waypoints_m.assign(points.begin() + 1, points.end());
  return Status::Ok();
}

Status ParseSeed(const std::string& text, std::uint64_t* seed) {
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, *seed);
  if (text.empty() || ec != std::errc() || ptr != end)
    return Status::InvalidInput(std::string(kPrefix) +
                                "--seed expects a non-negative integer, got '" + text + "'");
  return Status::Ok();
}

// Everything but the parsing: returns the status main turns into an exit code.
Status Run(const ArgumentParser& parser) {
  SimulatorOptions options;
  LaserPreset preset;
  if (!ParseLaserPreset(parser.Get("--laser"), &preset))
    return Status::InvalidInput(std::string(kPrefix) + "unknown --laser '" + parser.Get("--laser") +
                                "' (lms200, urg04lx, utm30lx)");
  options.laser = MakeLaserOptions(preset);
  Status status = parser.GetDouble("--odometry-error", &options.odometry_error);
  if (status.ok()) status = parser.GetInt("--laps", &options.laps);
  if (status.ok()) status = ParseSeed(parser.Get("--seed"), &options.seed);
  if (!status.ok()) return status;
  options.imu = parser.Has("--imu");
  std::string why;
  if (!options.IsValid(&why)) return Status::InvalidInput(kPrefix + why);

  const std::string world_name = parser.Get("--world");
  BuiltinWorld world;
  if (IsBuiltinWorld(world_name)) {
    if (parser.Has("--resolution"))
      return Status::InvalidInput(std::string(kPrefix) +
                                  "--resolution applies to image worlds only");
    status = WithPrefix(MakeBuiltinWorld(world_name, &world));
  } else if (LooksLikeAPath(world_name)) {
    double resolution_m = 0.0;
    status = parser.GetDouble("--resolution", &resolution_m);
    if (!status.ok()) return status;
    status = WithPrefix(World::FromImage(world_name, resolution_m, &world.world));
    if (status.ok() && !parser.Has("--waypoints"))
      return Status::InvalidInput(std::string(kPrefix) +
                                  "an image world needs --waypoints FILE (one 'x y' per line)");
    world.name = world_name;
  } else {
    return Status::InvalidInput(std::string(kPrefix) + "unknown --world '" + world_name +
                                "' (office, corridor-loop, or a .pgm/.png image)");
  }
  if (status.ok() && parser.Has("--waypoints"))
    status = WithPrefix(ReadWaypoints(parser.Get("--waypoints"), &world.route));
  if (!status.ok()) return status;

  SimulationResult result;
  status = Simulate(world, options, &result);
  if (!status.ok()) return WithPrefix(status);

  const std::string out = parser.Get("--out");
  const std::string log_path = out + "/log.clf";
  const std::string groundtruth_path = out + "/groundtruth.tum";
  mapping::MapImage map;
  map.image = result.world.ToMapServerImage();
  map.resolution_m = result.world.resolution_m();
  map.origin = Pose2(result.world.origin().x(), result.world.origin().y(), 0.0);
  status = EnsureDirectory(out);
  if (status.ok()) status = WriteCarmenLog(log_path, result.log);
  if (status.ok()) status = WriteTumTrajectory(groundtruth_path, result.groundtruth);
  if (status.ok()) status = mapping::WriteMapFiles(out + "/world.yaml", map);
  if (!status.ok()) return status;

  char summary[256];
  std::snprintf(summary, sizeof(summary),
                "simulated %s with %s: %zu scans, %.1f m in %.1f s (seed %llu, odometry error "
                "%+.3f, %d lap%s%s)\n",
                world.name.c_str(), LaserPresetName(preset).c_str(), result.log.scans.size(),
                result.distance_m, result.duration_s, static_cast<unsigned long long>(options.seed),
                options.odometry_error, options.laps, options.laps == 1 ? "" : "s",
                options.imu ? ", IMU" : "");
  std::cout << summary << "wrote " << log_path << ", " << groundtruth_path << ", " << out
            << "/world.pgm, " << out << "/world.yaml\n";
  return Status::Ok();
}

}  // namespace

int RunSimulateCommand(int argc, char** argv) {
  ArgumentParser parser("simulate",
                        "Simulates a robot run: a differential-drive robot follows the world's "
                        "route with\nerroneous wheel encoders, a laser and optionally an IMU. "
                        "Writes DIR/log.clf (CARMEN),\nDIR/groundtruth.tum (the true pose at "
                        "each scan) and DIR/world.pgm + DIR/world.yaml.\nAn image world "
                        "(black = wall) has no route: give --waypoints FILE, one 'x y' (m) per\n"
                        "line; the first point is the start, the robot starts facing the "
                        "second.");
  parser.AddOption("--world", "W", "office, corridor-loop, or a .pgm/.png image", std::nullopt,
                   true);
  parser.AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser.AddOption("--laser", "NAME", "lms200, urg04lx or utm30lx", "lms200");
  parser.AddOption("--odometry-error", "F", "left-wheel encoder scale error", "0.10");
  parser.AddFlag("--imu", "also record a 100 Hz IMU (gyro z, accel x/y)");
  parser.AddOption("--seed", "N", "random seed; the same seed gives the same files", "1");
  parser.AddOption("--laps", "N", "times to drive the route (1..100)", "1");
  parser.AddOption("--resolution", "M", "metres per pixel of an image world", "0.05");
  parser.AddOption("--waypoints", "FILE", "route file (required for image worlds)");
  const int parse_exit = ParseOrExit(parser, argc, argv);
  if (parse_exit >= 0) return parse_exit;
  return ExitCodeFor(Run(parser));
}

}  // namespace hslam::apps
