#include "apps/map_methods.h"

#include <utility>

#include "apps/back_end_outputs.h"
#include "core/odometry_interpolation.h"
#include "frontend/fastslam_runner.h"

namespace hslam::apps {
namespace {

// The controls with each scan's time also kept in *scan_ms.
RunControls TimedControls(const RunControls& controls, std::vector<double>* scan_ms) {
  RunControls timed = controls;
  timed.on_scan = [scan_ms, &controls](int scan, double ms) {
    scan_ms->push_back(ms);
    if (controls.on_scan) controls.on_scan(scan, ms);
  };
  return timed;
}

Status RunOdometry(const LogSource& log, MapMethodResult* result) {
  if (Status s = OdometryAtScans(log, &result->trajectory); !s.ok()) return s;
  if (result->trajectory.empty())
    return Status::InvalidInput("no odometry in log; --method odometry needs ODOM or laser poses");
  return Status::Ok();
}

Status RunPsm(const HslamConfig& config, const LogSource& log, const RunControls& controls,
              MapMethodResult* result) {
  frontend::LaserOdometryOptions options = config.laser_odometry;
  options.use_odometry = config.frontend.motion == frontend::MotionSource::kOdometry;
  if (options.use_odometry && log.counts().odometry == 0)
    return Status::InvalidInput(
        "no odometry in log; use --motion laser to map from the laser alone");
  return frontend::RunLaserOdometry(log, options, &result->track,
                                    TimedControls(controls, &result->scan_ms), &result->trajectory);
}

Status RunFrontend(const HslamConfig& config, const LogSource& log, const RunControls& controls,
                   MapMethodResult* result) {
  result->filter = std::make_unique<frontend::FastSlam>(config.FilterOptions());
  if (Status s = frontend::RunFastSlam(log, config.laser_odometry, result->filter.get(),
                                       TimedControls(controls, &result->scan_ms), &result->track);
      !s.ok())
    return s;
  result->trajectory = result->filter->BestTrajectory();
  return Status::Ok();
}

Status RunHybrid(const HslamConfig& config, const LogSource& log, const RunControls& controls,
                 MapMethodResult* result) {
  backend::HybridSlamRun& run = result->hybrid;
  if (Status s = backend::RunHybridSlam(log, config.HybridOptions(), &run, controls); !s.ok())
    return s;
  result->trajectory = run.trajectory;
  result->scan_ms = run.scan_ms;
  result->track = run.track;
  result->filter = std::move(run.filter);
  result->back_end = std::move(run.back_end);
  return Status::Ok();
}

}  // namespace

Status RunMapMethod(const std::string& method, const HslamConfig& config, const LogSource& log,
                    const RunControls& controls, MapMethodResult* result) {
  if (method == "odometry") return RunOdometry(log, result);
  if (method == "psm") return RunPsm(config, log, controls, result);
  if (method == "frontend") return RunFrontend(config, log, controls, result);
  if (method == "hybrid") return RunHybrid(config, log, controls, result);
  return Status::InvalidInput("unknown method '" + method + "'");
}

void FillMethodReport(const std::string& method, const HslamConfig& config,
                      const MapMethodResult& result, RunReport* report) {
  const frontend::LaserOdometryStats& track = result.track;
  if (method == "psm") {
    report->method_counters = {{"matched", track.matched},
                               {"failed", track.failed},
                               {"gated", track.gated},
                               {"corridor_scans", track.corridor_scans},
                               {"reference_updates", track.reference_updates},
                               {"odometry_overruled", track.odometry_overruled}};
  }
  if (result.filter != nullptr) {
    const frontend::FastSlamOptions filter_options = config.FilterOptions();
    const frontend::FastSlamStats& stats = result.filter->stats();
    report->particles = filter_options.particles.count;
    report->resamplings = stats.resamplings;
    report->method_counters = {{"updates", stats.updates},
                               {"resamplings", stats.resamplings},
                               {"weight_collapses", stats.collapses},
                               {"low_weight_updates", stats.low_weight_updates},
                               {"refinements", stats.refinements},
                               {"refinements_converged", stats.refined}};
    report->effective_sample_size = SummarizeValues(stats.effective_sample_sizes);
    report->map_mode = frontend::MapModeName(filter_options.map_mode);
    report->measurement = frontend::MeasurementModelName(filter_options.measurement);
  }
  if (result.back_end != nullptr) {
    const backend::HybridSlamRun& hybrid = result.hybrid;
    FillBackEndReport(result.back_end->stats(), report);
    report->method_counters.emplace_back("reanchors", hybrid.reanchors);
    report->method_counters.emplace_back("reanchor_s", hybrid.reanchor_time_s);
    report->method_counters.emplace_back("finish_s", hybrid.finish_time_s);
    report->method_counters.emplace_back("scans_aligned", hybrid.alignment.aligned);
    report->method_counters.emplace_back("scans_not_aligned", hybrid.alignment.rejected);
    report->method_counters.emplace_back("alignment_s", hybrid.alignment.seconds);
  }
  if (method != "odometry" && track.scans > 0 && track.calibration_samples > 0) {
    report->method_counters.emplace_back("calibration_samples", track.calibration_samples);
    report->method_counters.emplace_back("calibration_outliers", track.calibration_outliers);
    report->method_counters.emplace_back("odometry_scale", track.odometry_scale);
    report->method_counters.emplace_back("odometry_turn_gain", track.odometry_turn_gain);
    report->method_counters.emplace_back("odometry_turn_per_metre", track.odometry_turn_per_metre);
  }
}

}  // namespace hslam::apps
