#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "apps/commands.h"
#include "apps/interrupt.h"
#include "apps/run_outputs.h"
#include "core/carmen_reader.h"
#include "core/odometry_interpolation.h"
#include "core/resource_usage.h"
#include "frontend/fastslam.h"
#include "frontend/fastslam_runner.h"
#include "frontend/laser_odometry.h"
#include "mapping/trajectory_map_builder.h"

namespace hslam::apps {
namespace {

constexpr const char* kSummary =
    "Builds a trajectory (one pose per laser scan) and an occupancy grid map from a CARMEN\n"
    "log. Writes DIR/trajectory.tum, DIR/map.pgm + DIR/map.yaml (map_server), DIR/map.png\n"
    "(the trajectory on the map) and DIR/report.json.\n"
    "Methods: odometry (raw wheel odometry), psm (laser odometry by Polar Scan Matching,\n"
    "seeded by wheel odometry, or by a constant-velocity guess with --motion laser),\n"
    "frontend (the FastSLAM particle filter: Eq. 1 prediction, Eq. 2 weights and map).\n"
    "hybrid is being built and is refused until it lands.";

}  // namespace

int RunMapCommand(int argc, char** argv) {
  ArgumentParser parser("map", kSummary);
  parser.AddPositional("LOG", "CARMEN log (plain, .gz or .bz2)");
  parser.AddOption("--out", "DIR", "output folder (created if missing)", std::nullopt, true);
  parser.AddOption("--method", "NAME",
                   "frontend, psm or odometry (hybrid: not yet available; the default becomes "
                   "hybrid when it lands)",
                   "psm");
  parser.AddOption("--motion", "MODEL",
                   "odometry (wheel odometry with PSM), laser (ignore odometry), imu-velocity or "
                   "imu-psm (IMU + laser; frontend only)",
                   "odometry");
  parser.AddOption("--particles", "N", "particles of the frontend filter", "50");
  parser.AddOption("--map-mode", "MODE",
                   "weighted (one particle-weighted grid, Eq. 2) or per-particle (frontend)",
                   "weighted");
  parser.AddOption("--measurement", "MODEL",
                   "energy (Eq. 2) or likelihood-field particle weights (frontend)", "energy");
  parser.AddOption("--resolution", "M", "map cell size in metres", "0.05");
  parser.AddOption("--seed", "N", "random seed (methods with sampling)", "1");
  parser.AddFlag("--strict", "fail on the first bad log line instead of skipping it");
  parser.AddFlag("--quiet", "print nothing but errors");
  if (const int code = ParseOrExit(parser, argc, argv); code >= 0) return code;

  const Stopwatch wall;
  const std::string method = parser.Get("--method");
  if (method != "odometry" && method != "psm" && method != "frontend") {
    if (method == "hybrid")
      return ExitCodeFor(Status::InvalidInput("hslam map: --method " + method +
                                              " is not available in this version yet"));
    return ExitCodeFor(Status::InvalidInput("hslam map: unknown --method '" + method +
                                            "' (odometry, psm, frontend, hybrid)"));
  }
  const std::string motion = parser.Get("--motion");
  frontend::FastSlamOptions filter_options;
  if (!frontend::ParseMotionSource(motion, &filter_options.motion))
    return ExitCodeFor(Status::InvalidInput("hslam map: unknown --motion '" + motion +
                                            "' (odometry, laser, imu-velocity, imu-psm)"));
  if (method != "frontend" && motion != "odometry" && motion != "laser")
    return ExitCodeFor(
        Status::InvalidInput("hslam map: --motion " + motion + " needs --method frontend"));
  if (!frontend::ParseMapMode(parser.Get("--map-mode"), &filter_options.map_mode))
    return ExitCodeFor(Status::InvalidInput("hslam map: unknown --map-mode '" +
                                            parser.Get("--map-mode") +
                                            "' (weighted, per-particle)"));
  if (!frontend::ParseMeasurementModel(parser.Get("--measurement"), &filter_options.measurement))
    return ExitCodeFor(Status::InvalidInput("hslam map: unknown --measurement '" +
                                            parser.Get("--measurement") +
                                            "' (energy, likelihood-field)"));
  if (Status s = parser.GetInt("--particles", &filter_options.particles.count); !s.ok())
    return ExitCodeFor(s);
  if (method == "odometry" && motion != "odometry")
    return ExitCodeFor(
        Status::InvalidInput("hslam map: --method odometry needs --motion odometry"));
  mapping::OccupancyGridOptions grid_options;
  int seed = 1;
  if (Status s = parser.GetDouble("--resolution", &grid_options.resolution_m); !s.ok())
    return ExitCodeFor(s);
  if (Status s = parser.GetInt("--seed", &seed); !s.ok()) return ExitCodeFor(s);
  if (std::string why; !grid_options.IsValid(&why))
    return ExitCodeFor(Status::InvalidInput("hslam map: " + why));
  filter_options.grid = grid_options;
  filter_options.seed = static_cast<std::uint64_t>(seed);
  if (std::string why; !filter_options.IsValid(&why))
    return ExitCodeFor(Status::InvalidInput("hslam map: " + why));

  // From here on Ctrl-C stops the run and writes what it has, marked partial.
  const InterruptFlag interrupt;
  CarmenReaderOptions reader_options;
  reader_options.strict = parser.Has("--strict");
  SensorLog log;
  const std::string log_path = parser.Positional(0);
  if (Status s = ReadCarmenLog(log_path, reader_options, &log); !s.ok()) return ExitCodeFor(s);
  const bool quiet = parser.Has("--quiet");
  if (log.skipped_lines > 0 && !quiet) {
    for (const std::string& warning : log.warnings) std::cerr << "warning: " << warning << "\n";
    std::cerr << "warning: " << log.skipped_lines << " bad lines skipped in " << log_path << "\n";
  }
  const std::vector<const LaserScan*> scans = log.ScansOf(0);
  if (scans.empty())
    return ExitCodeFor(Status::InvalidInput(log_path + ": no laser scans (front laser) in log"));
  std::vector<double> method_ms;
  frontend::LaserOdometryStats psm_stats;
  std::unique_ptr<frontend::FastSlam> filter;
  Trajectory trajectory;
  if (method == "odometry") {
    trajectory = OdometryAtScans(log);
    if (trajectory.empty())
      return ExitCodeFor(Status::InvalidInput(
          log_path + ": no odometry in log; --method odometry needs ODOM or laser poses"));
  } else if (method == "frontend") {
    filter = std::make_unique<frontend::FastSlam>(filter_options);
    if (Status s = frontend::RunFastSlam(log, frontend::LaserOdometryOptions{}, filter.get(),
                                         &method_ms, interrupt.flag());
        !s.ok())
      return ExitCodeFor(Status::InvalidInput(log_path + ": " + s.message()));
    trajectory = filter->BestTrajectory();
  } else {
    const bool use_odometry = motion == "odometry";
    if (use_odometry && log.odometry.empty())
      return ExitCodeFor(Status::InvalidInput(
          log_path + ": no odometry in log; use --motion laser to map from the laser alone"));
    frontend::LaserOdometryOptions options;
    options.use_odometry = use_odometry;
    trajectory = frontend::RunLaserOdometry(log, options, &psm_stats, &method_ms, interrupt.flag());
  }
  const bool partial = interrupt.raised();
  // An interrupted run maps the scans it placed.
  const std::vector<const LaserScan*> mapped_scans(
      scans.begin(), scans.begin() + std::min(scans.size(), trajectory.size()));
  std::vector<double> insert_ms;
  mapping::OccupancyGrid grid =
      filter != nullptr
          ? filter->BestMap().Clone()
          : mapping::BuildMapFromTrajectory(mapped_scans, trajectory, grid_options, &insert_ms);

  RunReport report;
  report.log_path = log_path;
  report.method = method;
  report.motion = motion;
  report.seed = static_cast<unsigned long long>(seed);
  report.scans_read = static_cast<int>(scans.size());
  report.scans_processed = static_cast<int>(trajectory.size());
  report.partial = partial;
  report.skipped_lines = log.skipped_lines;
  report.log_duration_s = log.Duration();
  report.per_scan = Summarize(method == "odometry" ? insert_ms : method_ms);
  if (method == "psm") {
    report.method_counters = {{"matched", psm_stats.matched},
                              {"failed", psm_stats.failed},
                              {"gated", psm_stats.gated},
                              {"corridor_scans", psm_stats.corridor_scans},
                              {"reference_updates", psm_stats.reference_updates},
                              {"odometry_overruled", psm_stats.odometry_overruled}};
  }
  if (filter != nullptr) {
    const frontend::FastSlamStats& stats = filter->stats();
    report.particles = filter_options.particles.count;
    report.resamplings = stats.resamplings;
    report.method_counters = {{"updates", stats.updates},
                              {"resamplings", stats.resamplings},
                              {"weight_collapses", stats.collapses},
                              {"low_weight_updates", stats.low_weight_updates},
                              {"refinements", stats.refinements},
                              {"refinements_converged", stats.refined}};
    report.effective_sample_size = SummarizeValues(stats.effective_sample_sizes);
    report.map_mode = frontend::MapModeName(filter_options.map_mode);
    report.measurement = frontend::MeasurementModelName(filter_options.measurement);
  }
  report.wall_time_s = wall.ElapsedSeconds();
  const std::string out = parser.Get("--out");
  if (Status s = WriteRunOutputs(out, trajectory, grid, report); !s.ok()) return ExitCodeFor(s);
  if (partial) {
    std::fprintf(stderr,
                 "hslam map: interrupted after %d of %d scans; wrote partial outputs to %s\n",
                 report.scans_processed, report.scans_read, out.c_str());
    return kInterruptedExitCode;
  }
  if (!quiet) {
    std::printf("%s: %d scans, %.1f s of data, mapped with %s in %.2f s (%.3f ms/scan)\n",
                log_path.c_str(), report.scans_processed, report.log_duration_s, method.c_str(),
                wall.ElapsedSeconds(), report.per_scan.mean_ms);
    std::printf("wrote %s/{trajectory.tum, map.pgm, map.yaml, map.png, report.json}\n",
                out.c_str());
  }
  return 0;
}

}  // namespace hslam::apps
