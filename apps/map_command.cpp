#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "apps/back_end_outputs.h"
#include "apps/commands.h"
#include "apps/config.h"
#include "apps/interrupt.h"
#include "apps/map_methods.h"
#include "apps/output_transaction.h"
#include "apps/progress.h"
#include "apps/run_outputs.h"
#include "core/carmen_reader.h"
#include "core/file_io.h"
#include "core/resource_usage.h"
#include "core/trajectory_io.h"
#include "frontend/fastslam.h"
#include "mapping/trajectory_map_builder.h"

namespace hslam::apps {
namespace {

constexpr const char* kSummary =
    "Builds a trajectory (one pose per laser scan) and an occupancy grid map from a log\n"
    "(CARMEN, or a ROS 2 bag in MCAP form). Writes DIR/trajectory.tum, DIR/map.pgm +\n"
    "DIR/map.yaml (map_server), DIR/map.png (the trajectory on the map), DIR/report.json\n"
    "and DIR/report.html (one page: the map and the run's numbers).\n"
    "Methods: odometry (raw wheel odometry), psm (laser odometry by Polar Scan Matching,\n"
    "seeded by wheel odometry, or by a constant-velocity guess with --motion laser),\n"
    "frontend (the FastSLAM particle filter: Eq. 1 prediction, Eq. 2 weights and map),\n"
    "hybrid (the default: the front end's keyframes in a Ceres pose graph with verified\n"
    "loop closures, fed back to the filter; the map rebuilt from the corrected poses; also\n"
    "writes DIR/graph.g2o and DIR/keyframes.tum, the keyframes' scan times and poses).\n"
    "Settings: the defaults (hslam config --dump), then --config FILE, then each --set\n"
    "KEY=VALUE, then the flags below (--motion, --particles, ...), which win.";

// The run's settings: defaults, then --config FILE, then each --set, then the explicit
// flags, then each struct's IsValid. Fails (InvalidInput) with the reason.
Status AssembleMapConfig(const ArgumentParser& parser, HslamConfig* config) {
  if (Status s = BuildConfig(parser.Get("--config"), parser.GetAll("--set"), config); !s.ok())
    return Status::InvalidInput("hslam map: " + s.message());
  frontend::FastSlamOptions& filter = config->frontend;
  const auto unknown = [&](const std::string& flag, const std::string& choices) {
    return Status::InvalidInput("hslam map: unknown " + flag + " '" + parser.Get(flag) + "' (" +
                                choices + ")");
  };
  if (parser.Has("--motion") &&
      !frontend::ParseMotionSource(parser.Get("--motion"), &filter.motion))
    return unknown("--motion", "odometry, laser, imu-velocity, imu-psm");
  if (parser.Has("--map-mode") &&
      !frontend::ParseMapMode(parser.Get("--map-mode"), &filter.map_mode))
    return unknown("--map-mode", "weighted, per-particle");
  if (parser.Has("--measurement") &&
      !frontend::ParseMeasurementModel(parser.Get("--measurement"), &filter.measurement))
    return unknown("--measurement", "energy, likelihood-field");
  if (parser.Has("--particles"))
    if (Status s = parser.GetInt("--particles", &filter.particles.count); !s.ok()) return s;
  if (parser.Has("--threads"))
    if (Status s = parser.GetInt("--threads", &filter.threads); !s.ok()) return s;
  if (parser.Has("--resolution"))
    if (Status s = parser.GetDouble("--resolution", &config->grid.resolution_m); !s.ok()) return s;
  if (parser.Has("--seed")) {
    int seed = 1;
    if (Status s = parser.GetInt("--seed", &seed); !s.ok()) return s;
    filter.seed = static_cast<std::uint64_t>(seed);
  }
  if (parser.Has("--strict")) config->reader.strict = true;
  if (std::string why; !config->grid.IsValid(&why))
    return Status::InvalidInput("hslam map: grid: " + why);
  if (std::string why; !config->FilterOptions().IsValid(&why))
    return Status::InvalidInput("hslam map: " + why);
  return Status::Ok();
}

// One line on the method's settings (--verbose).
std::string MethodSettings(const std::string& method, const HslamConfig& config) {
  const frontend::FastSlamOptions& filter = config.frontend;
  std::string line = "method " + method + ", motion " + frontend::MotionSourceName(filter.motion) +
                     ", grid " + Num(config.grid.resolution_m) + " m";
  if (method == "frontend" || method == "hybrid") {
    line += ", " + std::to_string(filter.particles.count) + " particles, map " +
            frontend::MapModeName(filter.map_mode) + ", measurement " +
            frontend::MeasurementModelName(filter.measurement) + ", seed " +
            std::to_string(filter.seed) + ", update every " + Num(filter.update_distance_m) +
            " m / " + Num(filter.update_angle_rad) + " rad";
  }
  if (method != "odometry") {
    line += ", PSM max range " + Num(config.laser_odometry.psm.max_range_m) +
            " m, reference kept " + Num(config.laser_odometry.reference_distance_m) + " m";
  }
  return line;
}

// The options of hslam map.
void AddMapOptions(ArgumentParser* parser) {
  parser->AddPositional("LOG", "CARMEN log (plain, .gz or .bz2) or ROS 2 bag (MCAP)");
  parser->AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser->AddOption("--method", "NAME", "hybrid, frontend, psm or odometry", "hybrid");
  parser->AddOption("--motion", "MODEL",
                    "odometry (wheel odometry with PSM), laser (ignore odometry), imu-velocity or "
                    "imu-psm (IMU + laser; hybrid and frontend)",
                    "odometry");
  parser->AddOption("--particles", "N", "particles of the frontend filter", "50");
  parser->AddOption("--map-mode", "MODE",
                    "weighted (one particle-weighted grid, Eq. 2) or per-particle (the filter of "
                    "hybrid and frontend)",
                    "weighted");
  parser->AddOption("--measurement", "MODEL",
                    "energy (Eq. 2) or likelihood-field particle weights (hybrid, frontend)",
                    "energy");
  parser->AddOption("--threads", "N",
                    "threads of the filter's particle loop (the output does not depend on it)",
                    "2");
  parser->AddOption("--resolution", "M", "map cell size in metres", "0.05");
  parser->AddOption("--seed", "N", "random seed (methods with sampling)", "1");
  parser->AddFlag("--strict", "fail on the first bad log line instead of skipping it");
  parser->AddFlag("--quiet", "print nothing but errors (no progress)");
  parser->AddFlag("--verbose", "also print what was read and the method's settings");
  AddConfigurationOptions("frontend.energy_c=80", parser);
  AddBagOptions(parser);
}

// What a finished run prints on stdout (unless --quiet).
void PrintSummary(const RunReport& report, double wall_s, const std::string& out, bool back_end) {
  std::printf("%s: %d scans, %.1f s of data, mapped with %s in %.2f s (%.3f ms/scan)\n",
              report.log_path.c_str(), report.scans_processed, report.log_duration_s,
              report.method.c_str(), wall_s, report.per_scan.mean_ms);
  if (!report.method_counters.empty()) {
    std::string counters = report.method + ":";
    for (const auto& [name, value] : report.method_counters)
      counters += " " + name + " " + Num(value) + ",";
    counters.pop_back();
    std::printf("%s\n", counters.c_str());
  }
  std::printf("wrote %s/{trajectory.tum, map.pgm, map.yaml, map.png, report.json, report.html%s}\n",
              out.c_str(), back_end ? ", graph.g2o, keyframes.tum" : "");
}

}  // namespace

int RunMapCommand(int argc, char** argv) {
  ArgumentParser parser("map", kSummary);
  AddMapOptions(&parser);
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

  const Stopwatch wall;
  const std::string method = parser.Get("--method");
  if (method != "odometry" && method != "psm" && method != "frontend" && method != "hybrid") {
    return ExitCodeFor(Status::InvalidInput("hslam map: unknown --method '" + method +
                                            "' (odometry, psm, frontend, hybrid)"));
  }
  if (parser.Has("--quiet") && parser.Has("--verbose"))
    return ExitCodeFor(Status::InvalidInput("hslam map: --quiet and --verbose exclude each other"));
  HslamConfig config;
  if (Status s = AssembleMapConfig(parser, &config); !s.ok()) return ExitCodeFor(s);
  const std::string motion = frontend::MotionSourceName(config.frontend.motion);
  const bool filter_method = method == "frontend" || method == "hybrid";
  if (!filter_method && motion != "odometry" && motion != "laser")
    return ExitCodeFor(Status::InvalidInput("hslam map: --motion " + motion +
                                            " needs --method hybrid or frontend"));
  if (method == "odometry" && motion != "odometry")
    return ExitCodeFor(
        Status::InvalidInput("hslam map: --method odometry needs --motion odometry"));
  const mapping::OccupancyGridOptions& grid_options = config.grid;
  ProgressReporter progress("hslam map", "scans",
                            parser.Has("--quiet")     ? Verbosity::kQuiet
                            : parser.Has("--verbose") ? Verbosity::kVerbose
                                                      : Verbosity::kNormal);
  progress.Info("configuration: defaults" +
                (parser.Has("--config") ? " + " + parser.Get("--config") : std::string()) +
                (parser.Has("--set")
                     ? " + " + std::to_string(parser.GetAll("--set").size()) + " --set"
                     : std::string()));

  const std::string log_path = parser.Positional(0);
  if (Status s = CheckReadableFile(log_path); !s.ok()) return ExitCodeFor(s);
  // From here on Ctrl-C stops the run and writes what it has, marked partial.
  const InterruptFlag interrupt;
  // DIR is locked and known to be writable before the log is read: a bad --out costs no
  // mapping.
  const std::string out = parser.Get("--out");
  std::unique_ptr<OutputTransaction> transaction;
  if (Status s = OutputTransaction::Begin(out, RunOutputNames(), &transaction); !s.ok())
    return ExitCodeFor(s);
  const CarmenReaderOptions& reader_options = config.reader;
  // The log is streamed: each pass below (the run, the alignment, the map) reads it again,
  // and memory holds the map and the keyframes, not the scans.
  std::unique_ptr<RecordedLog> stream;
  const bool quiet = parser.Has("--quiet");
  bag::BagReaderOptions bag_options;
  if (Status s = GetBagOptions(parser, &bag_options); !s.ok()) return ExitCodeFor(s);
  if (Status s = OpenLogForMapping(log_path, reader_options, bag_options, quiet, &stream); !s.ok())
    return ExitCodeFor(s);
  if (interrupt.raised()) return NothingWritten("hslam map", interrupt, out);
  const LogSource& log = *stream;
  const SensorLog& read = stream->summary();
  const LogSource::Counts& counts = log.counts();
  progress.Info("read " + log_path + ": " + std::to_string(counts.front_scans) +
                " front-laser scans, " + std::to_string(counts.odometry) + " odometry, " +
                std::to_string(counts.imu) + " IMU messages, " + Num(stream->duration_s()) +
                " s of data");
  progress.Info(MethodSettings(method, config));
  progress.Start();
  RunControls controls;
  controls.stop = interrupt.flag();
  controls.progress = progress.callback();
  MapMethodResult result;
  // A log that changed or vanished since it was opened fails a later replay too.
  const auto log_failure = [&log_path](const Status& s) {
    return ExitCodeFor(Status::InvalidInput(log_path + ": " + s.message()));
  };
  if (Status s = RunMapMethod(method, config, log, controls, &result); !s.ok())
    return log_failure(s);
  const Trajectory& trajectory = result.trajectory;
  progress.Finish();
  // No scan placed: an empty map and graph would pass for results.
  if (trajectory.empty() && interrupt.raised()) return NothingWritten("hslam map", interrupt, out);
  progress.Info("placed " + std::to_string(trajectory.size()) + " scans after " +
                Num(std::round(wall.ElapsedSeconds() * 100) / 100) + " s");
  const bool partial = interrupt.raised();
  if (Status s = mapping::CheckMapExtent(trajectory, grid_options); !s.ok()) return log_failure(s);
  std::vector<double> insert_ms;
  // A filter stopped before its first scan has no map yet: the empty grid is written. An
  // interrupted run maps the scans it placed.
  mapping::OccupancyGrid grid;
  if (method == "frontend" && result.filter->stats().scans > 0) {
    grid = result.filter->BestMap().Clone();
  } else if (Status s =
                 mapping::BuildMapFromTrajectory(log, trajectory, grid_options, &grid, &insert_ms);
             !s.ok()) {
    return log_failure(s);
  }

  RunReport report;
  report.log_path = log_path;
  report.method = method;
  report.motion = motion;
  report.seed = static_cast<unsigned long long>(config.frontend.seed);
  report.config_path = parser.Get("--config");
  report.config_overrides = parser.GetAll("--set");
  report.scans_read = counts.front_scans;
  report.scans_processed = static_cast<int>(trajectory.size());
  report.partial = partial;
  report.skipped_lines = read.skipped_lines;
  report.odometry_jumps = read.odometry_jumps;
  report.reordered_messages = read.reordered_messages;
  report.log_duration_s = stream->duration_s();
  report.per_scan = Summarize(method == "odometry" ? insert_ms : result.scan_ms);
  FillMethodReport(method, config, result, &report);
  report.wall_time_s = wall.ElapsedSeconds();
  const std::string& staging = transaction->staging_dir();
  if (Status s = WriteRunOutputs(staging, trajectory, grid, report); !s.ok())
    return ExitCodeFor(transaction->AsWrittenToDir(s));
  if (result.back_end != nullptr)
    if (Status s = WriteBackEndOutputs(staging, *result.back_end); !s.ok())
      return ExitCodeFor(transaction->AsWrittenToDir(s));
  if (Status s = transaction->Commit(); !s.ok()) return ExitCodeFor(s);
  if (partial) {
    std::fprintf(stderr,
                 "hslam map: interrupted after %d of %d scans; wrote partial outputs to %s\n",
                 report.scans_processed, report.scans_read, out.c_str());
    return interrupt.exit_code();
  }
  if (!quiet) PrintSummary(report, wall.ElapsedSeconds(), out, result.back_end != nullptr);
  return 0;
}

}  // namespace hslam::apps
