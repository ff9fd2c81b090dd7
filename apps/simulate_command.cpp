// `hslam simulate`: drives the simulated robot through a built-in or image world and
// writes the CARMEN log, the ground truth and the world map (design §3; the README's Commands).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string_view>
#include <vector>

#include "apps/commands.h"
#include "apps/output_transaction.h"
#include "core/builtin_worlds.h"
#include "core/carmen_writer.h"
#include "core/file_io.h"
#include "core/line_reader.h"
#include "core/random_world.h"
#include "core/simulator.h"
#include "core/text_parsing.h"
#include "core/trajectory_io.h"
#include "mapping/map_io.h"

namespace hslam::apps {
namespace {

constexpr char kPrefix[] = "hslam simulate: ";
constexpr double kDegree = M_PI / 180.0;

// Bad input from the library gets the command's name in front of its reason.
Status WithPrefix(const Status& status) {
  if (status.code() != Status::Code::kInvalidInput) return status;
  return Status::InvalidInput(kPrefix + status.message());
}

bool IsBuiltinWorld(const std::string& name) {
  if (name == kRandomWorldName) return true;
  for (const std::string& builtin : BuiltinWorldNames())
    if (name == builtin) return true;
  return false;
}

// Reads option `name` as a number in [lo, hi] (or (lo, hi] when `open_below`), into
// *value times `scale` (degrees to radians); untouched when the option is absent.
Status GetInRange(const ArgumentParser& parser, const std::string& name, double lo, double hi,
                  bool open_below, const char* unit, double scale, double* value) {
  if (!parser.Has(name)) return Status::Ok();
  double number = 0.0;
  Status status = parser.GetDouble(name, &number);
  if (!status.ok()) return status;
  if (number < lo || number > hi || (open_below && number == lo)) {
    char range[128];
    std::snprintf(range, sizeof(range), "%s%g, %g]%s%s", open_below ? "(" : "[", lo, hi,
                  *unit != '\0' ? " " : "", unit);
    return Status::InvalidInput(std::string(kPrefix) + name + " must be in " + range + ", got '" +
                                parser.Get(name) + "'");
  }
  *value = number * scale;
  return Status::Ok();
}

// The laser rate must divide the 100 Hz integration rate: 1, 2, 4, 5, 10, 20, 25, 50 or
// 100 Hz, or a rate such as 1.25 Hz (80 steps).
Status GetLaserRate(const ArgumentParser& parser, const SimulatorOptions& defaults,
                    double* rate_hz) {
  if (!parser.Has("--laser-rate")) return Status::Ok();
  double rate = 0.0;
  Status status = parser.GetDouble("--laser-rate", &rate);
  if (!status.ok()) return status;
  const double steps = defaults.step_rate_hz / rate;
  if (!(rate > 0.0) || rate > defaults.step_rate_hz ||
      std::abs(steps - std::round(steps)) > 1e-9 * steps)
    return Status::InvalidInput(std::string(kPrefix) +
                                "--laser-rate must divide 100 Hz (e.g. 1, 2, 5, 10, 20), got '" +
                                parser.Get("--laser-rate") + "'");
  *rate_hz = rate;
  return Status::Ok();
}

// The options beyond the preset: rate, range step, heading errors and thinning.
Status GetSensorOptions(const ArgumentParser& parser, SimulatorOptions* options) {
  Status status = GetLaserRate(parser, *options, &options->laser.rate_hz);
  const auto get = [&](const char* name, double lo, double hi, bool open_below, const char* unit,
                       double scale, double* value) {
    if (status.ok()) status = GetInRange(parser, name, lo, hi, open_below, unit, scale, value);
  };
  get("--range-step", 0.0, 1.0, false, "m", 1.0, &options->laser.range_step_m);
  get("--turn-gain-error", -1.0, 1.0, true, "", 1.0, &options->turn_gain_error);
  get("--heading-drift", -57.0, 57.0, false, "deg/m", kDegree, &options->heading_drift_rad_per_m);
  get("--heading-walk", 0.0, 57.0, false, "deg/sqrt(m)", kDegree,
      &options->heading_walk_rad_per_sqrt_m);
  get("--heading-bumps", 0.0, 1000.0, false, "per 100 m", 1.0, &options->heading_bumps_per_100m);
  get("--heading-bump-deg", 0.0, 90.0, false, "deg", kDegree, &options->heading_bump_rad);
  get("--scan-spacing", 0.0, 1000.0, false, "m", 1.0, &options->scan_spacing_m);
  get("--scan-angle", 0.0, 180.0, false, "deg", kDegree, &options->scan_angle_rad);
  return status;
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
                                "' (lms200, urg04lx, utm30lx, lms291)");
  options.laser = MakeLaserOptions(preset);
  Status status = parser.GetDouble("--odometry-error", &options.odometry_error);
  if (status.ok()) status = parser.GetInt("--laps", &options.laps);
  if (status.ok()) status = ParseSeed(parser.Get("--seed"), &options.seed);
  if (status.ok()) status = GetSensorOptions(parser, &options);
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
    if (world_name == kRandomWorldName) {
      world = MakeRandomWorld(options.seed);
    } else {
      status = WithPrefix(MakeBuiltinWorld(world_name, &world));
    }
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
                                "' (office, corridor-loop, random, or a .pgm/.png image)");
  }
  if (status.ok() && parser.Has("--waypoints"))
    status = WithPrefix(ReadWaypoints(parser.Get("--waypoints"), &world.route));
  if (!status.ok()) return status;

  // DIR is locked and known to be writable before the simulation runs.
  const std::string out = parser.Get("--out");
  std::unique_ptr<OutputTransaction> transaction;
  status = OutputTransaction::Begin(out, {"log.clf", "groundtruth.tum", "world.pgm", "world.yaml"},
                                    &transaction);
  if (!status.ok()) return status;
  SimulationResult result;
  status = Simulate(world, options, &result);
  if (!status.ok()) return WithPrefix(status);

  const std::string& staging = transaction->staging_dir();
  const std::string log_path = out + "/log.clf";
  const std::string groundtruth_path = out + "/groundtruth.tum";
  mapping::MapImage map;
  map.image = result.world.ToMapServerImage();
  map.resolution_m = result.world.resolution_m();
  map.origin = Pose2(result.world.origin().x(), result.world.origin().y(), 0.0);
  status = WriteCarmenLog(staging + "/log.clf", result.log);
  if (status.ok()) status = WriteTumTrajectory(staging + "/groundtruth.tum", result.groundtruth);
  if (status.ok()) status = mapping::WriteMapFiles(staging + "/world.yaml", map);
  if (status.ok()) status = transaction->Commit();
  if (!status.ok()) return transaction->AsWrittenToDir(status);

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
                        "second.\nThe random world is a building generated from --seed; the "
                        "heading errors add to the\nleft-wheel error (set --odometry-error 0 "
                        "for them alone).");
  parser.AddOption("--world", "W",
                   "office, corridor-loop, random (a building generated from --seed: 2-4 "
                   "corridor loops of 100-600 m, rooms, a hall), or a .pgm/.png image",
                   std::nullopt, true);
  parser.AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser.AddOption("--laser", "NAME",
                   "lms200 (181 beams/180 deg/8 m/10 Hz), urg04lx (682/240/5.6 m/10 Hz), "
                   "utm30lx (1081/270/30 m/20 Hz) or lms291 (361/180/30 m/5 Hz)",
                   "lms200");
  parser.AddOption("--laser-rate", "HZ",
                   "scans per second, dividing 100 (1, 2, 5, 10, ...; default: the laser's)");
  parser.AddOption("--range-step", "M", "ranges rounded to multiples of M metres (0: off)", "0");
  parser.AddOption("--odometry-error", "F", "left-wheel encoder scale error", "0.10");
  parser.AddOption("--turn-gain-error", "F", "reported turn = true turn x (1 + F), F in (-1, 1]",
                   "0");
  parser.AddOption("--heading-drift", "DEG_PER_M", "heading error added per metre travelled", "0");
  parser.AddOption("--heading-walk", "DEG_PER_SQRT_M",
                   "random walk of the heading error (sigma per square-root metre)", "0");
  parser.AddOption("--heading-bumps", "RATE_PER_100M",
                   "sudden heading errors of +-D degrees (--heading-bump-deg), this many per "
                   "100 m on average",
                   "0");
  parser.AddOption("--heading-bump-deg", "D", "size of a heading bump (degrees)", "2");
  parser.AddOption("--scan-spacing", "M",
                   "thinning: record a scan (and its odometry) only once the robot moved M "
                   "metres since the last recorded scan ... (0: off)",
                   "0");
  parser.AddOption("--scan-angle", "DEG", "... or turned DEG degrees (0: off)", "0");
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
