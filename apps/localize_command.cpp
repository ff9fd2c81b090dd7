// hslam localize: Monte Carlo localization of a logged run in a saved map (design §8; the README's
// Commands).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "apps/config.h"
#include "apps/output_transaction.h"
#include "apps/progress.h"
#include "core/carmen_reader.h"
#include "core/file_io.h"
#include "core/json_writer.h"
#include "core/resource_usage.h"
#include "core/trajectory_io.h"
#include "frontend/laser_odometry.h"
#include "frontend/monte_carlo_localization.h"
#include "mapping/map_image.h"
#include "mapping/map_io.h"

namespace hslam::apps {
namespace {

constexpr const char* kPrefix = "hslam localize: ";
// --particles N sets a global localization's particles to this many times N (20000 for
// 200, the configuration's defaults).
constexpr int kGlobalParticlesPerParticle = 100;

constexpr const char* kSummary =
    "Localizes the robot of a log (CARMEN or MCAP) in a saved map (map_server YAML + PGM/PNG) by "
    "Monte\n"
    "Carlo localization: odometry motion model, likelihood-field measurement model. The\n"
    "motion comes from laser odometry (Polar Scan Matching) seeded by wheel odometry (the\n"
    "default), from wheel odometry alone, or from laser odometry alone (no odometry needed).\n"
    "Either tracks from --initial x,y,theta (metres, metres, radians, in the map frame) or\n"
    "localizes globally from particles spread over the map's free cells (--global). When the\n"
    "robot looks lost a global search runs beside the track and takes over only once it fits\n"
    "the scans clearly better (a kidnapped robot). Writes DIR/trajectory.tum (one pose per\n"
    "laser scan), DIR/report.json (timing, particles, convergence) and DIR/map.png (the\n"
    "trajectory on the map).\n"
    "Settings: the defaults (hslam config --dump), then --config FILE, then each --set\n"
    "KEY=VALUE, then the flags below (--particles, --hit-extension, --seed, --strict), which\n"
    "win. The localization and reader sections apply, and laser_odometry with --motion psm\n"
    "or laser; the other sections are checked but unused. An unknown key, a wrong value or\n"
    "a missing file is an error (exit code 2).";

// Parses "x,y,theta" (three finite numbers).
bool ParseInitialPose(const std::string& text, Pose2* pose) {
  std::istringstream in(text);
  double values[3];
  for (int k = 0; k < 3; ++k) {
    if (!(in >> values[k]) || !std::isfinite(values[k])) return false;
    if (k < 2 && in.get() != ',') return false;
  }
  in >> std::ws;
  if (!in.eof()) return false;
  *pose = Pose2(values[0], values[1], values[2]);
  return true;
}

// The run's settings: defaults, then --config FILE, then each --set, then the explicit
// flags, then the options' IsValid. Fails (InvalidInput) with the reason.
Status AssembleLocalizeConfig(const ArgumentParser& parser, HslamConfig* config) {
  if (Status s = BuildConfig(parser.Get("--config"), parser.GetAll("--set"), config); !s.ok())
    return Status::InvalidInput(kPrefix + s.message());
  frontend::MonteCarloLocalizationOptions& options = config->localization;
  if (parser.Has("--particles")) {
    int particles = 0;
    if (Status s = parser.GetInt("--particles", &particles); !s.ok()) return s;
    if (particles < 1 || particles > 10000)
      return Status::InvalidInput(std::string(kPrefix) + "--particles must be in [1, 10000]");
    options.particles = particles;
    options.global_particles = kGlobalParticlesPerParticle * particles;
  }
  if (parser.Has("--hit-extension"))
    if (Status s = parser.GetDouble("--hit-extension", &options.hit_extension_cells); !s.ok())
      return s;
  if (parser.Has("--seed")) {
    int seed = 1;
    if (Status s = parser.GetInt("--seed", &seed); !s.ok()) return s;
    options.seed = static_cast<std::uint64_t>(seed);
  }
  if (parser.Has("--strict")) config->reader.strict = true;
  if (std::string why; !options.IsValid(&why)) return Status::InvalidInput(kPrefix + why);
  return Status::Ok();
}

struct LocalizeReport {
  std::string log_path;
  std::string map_path;
  // The --config file ("" without one) and the --set assignments, in order.
  std::string config_path;
  std::vector<std::string> config_overrides;
  bool global = false;
  std::string motion;
  unsigned long long seed = 0;
  int scans = 0;
  bool partial = false;  // stopped by a signal
  int skipped_lines = 0;
  double log_duration_s = 0.0;
  double first_scan_time_s = 0.0;
  double wall_time_s = 0.0;
  TimingSummary per_scan;
};

std::string FormatReport(const LocalizeReport& report,
                         const frontend::MonteCarloLocalization& localizer) {
  const frontend::MonteCarloLocalizationOptions& options = localizer.options();
  const frontend::MonteCarloLocalizationStats& stats = localizer.stats();
  JsonWriter json;
  json.BeginObject();
  ReportHeader header;
  header.log_path = report.log_path;
  header.map_path = report.map_path;
  header.method = "mcl";
  header.mode = report.global ? "global" : "tracking";
  header.motion = report.motion;
  header.seed = report.seed;
  header.config_path = report.config_path;
  header.config_overrides = report.config_overrides;
  WriteReportHeader(header, &json);
  json.Key("scans_read").Value(report.scans);
  json.Key("scans_processed").Value(stats.scans);
  json.Key("partial").Value(report.partial);
  json.Key("skipped_lines").Value(report.skipped_lines);
  json.Key("log_duration_s").Value(report.log_duration_s);
  WriteRunTimes(report.wall_time_s, report.log_duration_s, report.per_scan, &json);
  json.Key("peak_memory_mib").Value(PeakRssMiB());
  json.Key("particles").Value(options.particles);
  json.Key("global_particles").Value(options.global_particles);
  // Convergence: the first time the cloud's 2-sigma radius and heading spread fell below
  // the thresholds (seconds from the first scan), and the state at the end of the log.
  json.Key("converged").Value(localizer.ever_converged());
  json.Key("convergence_time_s")
      .Value(localizer.first_converged_time_s() - report.first_scan_time_s);
  if (localizer.ever_converged())
    json.Key("convergence_scan").Value(localizer.first_converged_scan());
  else
    json.Key("convergence_scan").Null();
  json.Key("converged_at_end").Value(localizer.converged());
  json.Key("final_spread").BeginObject();
  json.Key("position_2sigma_m").Value(localizer.position_spread_m());
  json.Key("heading_2sigma_deg").Value(localizer.heading_spread_rad() * 180.0 / M_PI);
  json.EndObject();
  json.Key("updates").Value(stats.updates);
  json.Key("resamplings").Value(stats.resamplings);
  json.Key("blank_scans").Value(stats.blank_scans);
  json.Key("tempered_updates").Value(stats.tempered_updates);
  json.Key("random_particles").Value(static_cast<long long>(stats.random_particles));
  json.Key("relocalizations").Value(stats.relocalizations);
  json.Key("search_switches").Value(stats.search_switches);
  json.Key("discarded_jumps").Value(stats.discarded_jumps);
  json.Key("collapses").Value(stats.collapses);
  json.Key("calibration").BeginObject();
  json.Key("samples").Value(stats.calibration_samples);
  json.Key("outliers").Value(stats.calibration_outliers);
  json.Key("odometry_scale").Value(stats.odometry_scale);
  json.Key("odometry_turn_gain").Value(stats.odometry_turn_gain);
  json.Key("odometry_turn_per_metre").Value(stats.odometry_turn_per_metre);
  json.EndObject();
  json.EndObject();
  return json.str();
}

}  // namespace

int RunLocalizeCommand(int argc, char** argv) {
  ArgumentParser parser("localize", kSummary);
  parser.AddPositional("LOG", "CARMEN log (plain, .gz or .bz2) or ROS 2 bag (MCAP)");
  parser.AddOption("--map", "MAP.yaml", "the map (map_server YAML)", std::nullopt, true);
  parser.AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser.AddOption("--initial", "X,Y,THETA", "track from this pose (m, m, rad; map frame)");
  parser.AddFlag("--global", "localize globally (exactly one of --initial, --global)");
  parser.AddOption("--particles", "N",
                   "particles while tracking (localization.particles); sets a global start's "
                   "localization.global_particles to 100 x N",
                   "200");
  parser.AddOption("--hit-extension", "CELLS",
                   "lengthen each hit by this many map cells before scoring it (walls drawn in "
                   "a map start at a pixel edge, half a cell before its centre; "
                   "localization.hit_extension_cells)",
                   "0.5");
  parser.AddOption("--motion", "MODEL",
                   "odometry (wheel odometry), psm (laser odometry seeded by wheel odometry) or "
                   "laser (laser odometry alone; the log needs no odometry): the motion the "
                   "filter predicts with",
                   "psm");
  parser.AddOption("--seed", "N", "random seed (localization.seed)", "1");
  parser.AddFlag("--strict",
                 "fail on the first bad log line instead of skipping it (reader.strict)");
  parser.AddFlag("--quiet", "print nothing but errors");
  AddConfigurationOptions("localization.particles=500", &parser);
  AddBagOptions(&parser);
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

  const Stopwatch wall;
  const bool global = parser.Has("--global");
  if (global == parser.Has("--initial"))
    return ExitCodeFor(
        Status::InvalidInput(std::string(kPrefix) + "give exactly one of --initial and --global"));
  Pose2 initial;
  if (!global && !ParseInitialPose(parser.Get("--initial"), &initial))
    return ExitCodeFor(Status::InvalidInput(std::string(kPrefix) +
                                            "--initial needs x,y,theta (m, m, rad), got '" +
                                            parser.Get("--initial") + "'"));
  const std::string motion = parser.Get("--motion");
  if (motion != "odometry" && motion != "psm" && motion != "laser")
    return ExitCodeFor(Status::InvalidInput(
        std::string(kPrefix) + "--motion must be odometry, psm or laser, got '" + motion + "'"));
  HslamConfig config;
  if (Status s = AssembleLocalizeConfig(parser, &config); !s.ok()) return ExitCodeFor(s);
  const frontend::MonteCarloLocalizationOptions& options = config.localization;

  // From here on Ctrl-C stops the run and writes what it has, marked partial.
  const InterruptFlag interrupt;
  // DIR is locked and known to be writable before anything is read.
  const std::string out = parser.Get("--out");
  std::unique_ptr<OutputTransaction> transaction;
  if (Status s =
          OutputTransaction::Begin(out, {"trajectory.tum", "map.png", "report.json"}, &transaction);
      !s.ok())
    return ExitCodeFor(s);
  const std::string map_path = parser.Get("--map");
  mapping::MapImage map;
  if (Status s = mapping::ReadMapFiles(map_path, &map); !s.ok()) return ExitCodeFor(s);
  if (std::string why; !frontend::MonteCarloLocalization::IsUsableMap(map, options, &why))
    return ExitCodeFor(Status::InvalidInput(map_path + ": " + why));
  if (!global) {
    // Tracking from a pose off the map has nothing to match against: a typo, not a start.
    const cv::Point2d pixel = mapping::WorldToPixel(map, initial.translation());
    if (!(pixel.x >= 0.0 && pixel.y >= 0.0 && pixel.x < map.image.cols && pixel.y < map.image.rows))
      return ExitCodeFor(Status::InvalidInput(std::string(kPrefix) + "--initial " +
                                              parser.Get("--initial") + " lies outside the map " +
                                              map_path + " (" + std::to_string(map.image.cols) +
                                              " x " + std::to_string(map.image.rows) + " cells)"));
  }

  const CarmenReaderOptions& reader_options = config.reader;
  // The log is streamed, as in hslam map: memory holds the map and the particles.
  std::unique_ptr<RecordedLog> stream;
  const std::string log_path = parser.Positional(0);
  const bool quiet = parser.Has("--quiet");
  bag::BagReaderOptions bag_options;
  if (Status s = GetBagOptions(parser, &bag_options); !s.ok()) return ExitCodeFor(s);
  if (Status s = OpenLogForMapping(log_path, reader_options, bag_options, quiet, &stream); !s.ok())
    return ExitCodeFor(s);
  const int scans = stream->counts().front_scans;
  if (stream->counts().odometry == 0 && motion != "laser")
    return ExitCodeFor(Status::InvalidInput(
        log_path + ": no odometry in log; localize needs ODOM or laser poses, or --motion laser"));
  // The laser-odometry track is the motion unless the wheels are: its time per scan counts
  // as the filter's.
  frontend::LaserOdometryOptions laser_options = config.laser_odometry;
  laser_options.use_odometry = motion == "psm";

  frontend::MonteCarloLocalization localizer(map, options);
  if (global)
    localizer.StartGlobal();
  else
    localizer.StartTracking(initial);
  std::vector<double> scan_ms;
  ProgressReporter progress("hslam localize", "scans",
                            quiet ? Verbosity::kQuiet : Verbosity::kNormal);
  progress.Start();
  RunControls controls;
  controls.stop = interrupt.flag();
  controls.progress = progress.callback();
  controls.on_scan = [&scan_ms](int, double ms) { scan_ms.push_back(ms); };
  Trajectory trajectory;
  if (Status s = frontend::RunMonteCarloLocalization(
          *stream, &localizer, motion != "odometry" ? &laser_options : nullptr, controls,
          &trajectory);
      !s.ok())
    return ExitCodeFor(Status::InvalidInput(log_path + ": " + s.message()));
  progress.Finish();
  if (trajectory.empty() && interrupt.raised())
    return NothingWritten("hslam localize", interrupt, out);
  if (trajectory.size() != static_cast<std::size_t>(scans) && !interrupt.raised())
    return ExitCodeFor(Status::Internal(std::string(kPrefix) + "odometry missing for some scans"));

  LocalizeReport report;
  report.log_path = log_path;
  report.map_path = map_path;
  report.config_path = parser.Get("--config");
  report.config_overrides = parser.GetAll("--set");
  report.global = global;
  report.motion = motion;
  report.seed = static_cast<unsigned long long>(options.seed);
  report.scans = scans;
  report.partial = interrupt.raised();
  report.skipped_lines = stream->summary().skipped_lines;
  report.log_duration_s = stream->duration_s();
  report.first_scan_time_s = trajectory.front().time_s;
  report.per_scan = Summarize(scan_ms);

  const std::string& staging = transaction->staging_dir();
  if (Status s = WriteTumTrajectory(staging + "/trajectory.tum", trajectory); !s.ok())
    return ExitCodeFor(transaction->AsWrittenToDir(s));
  mapping::TrajectoryOverlay overlay;
  overlay.label = global ? "mcl (global)" : "mcl";
  overlay.colour_bgr = mapping::TrajectoryColour(0);
  overlay.poses.reserve(trajectory.size());
  for (const StampedPose& stamped : trajectory) overlay.poses.push_back(stamped.pose);
  mapping::MapPngOptions png_options;
  png_options.scale = map.image.cols < 600 ? 2 : 1;
  if (Status s = mapping::WriteMapPng(staging + "/map.png", map, {overlay}, png_options); !s.ok())
    return ExitCodeFor(transaction->AsWrittenToDir(s));
  report.wall_time_s = wall.ElapsedSeconds();
  if (Status s = WriteFileAtomically(staging + "/report.json", FormatReport(report, localizer));
      !s.ok())
    return ExitCodeFor(transaction->AsWrittenToDir(s));
  if (Status s = transaction->Commit(); !s.ok()) return ExitCodeFor(s);
  if (report.partial) {
    std::fprintf(stderr,
                 "hslam localize: interrupted after %zu of %d scans; wrote partial outputs to "
                 "%s\n",
                 trajectory.size(), report.scans, out.c_str());
    return interrupt.exit_code();
  }

  if (!quiet) {
    std::printf(
        "%s: %d scans, %.1f s of data, localized (%s, %d particles) in %.2f s (%.3f ms/scan)\n",
        log_path.c_str(), report.scans, report.log_duration_s, global ? "global" : "tracking",
        options.particles, report.wall_time_s, report.per_scan.mean_ms);
    if (localizer.ever_converged())
      std::printf("converged after %.1f s (scan %d)%s\n",
                  localizer.first_converged_time_s() - report.first_scan_time_s,
                  localizer.first_converged_scan(),
                  localizer.converged() ? "" : "; not converged at the end of the log");
    else
      std::printf("did not converge\n");
    const frontend::MonteCarloLocalizationStats& stats = localizer.stats();
    if (stats.relocalizations > 0)
      std::printf("looked lost %d times: a global search took over %d of them\n",
                  stats.relocalizations, stats.search_switches);
    std::printf("wrote %s/{trajectory.tum, map.png, report.json}\n", out.c_str());
  }
  return 0;
}

}  // namespace hslam::apps
