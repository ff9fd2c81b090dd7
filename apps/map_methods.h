#ifndef HSLAM_APPS_MAP_METHODS_H_
#define HSLAM_APPS_MAP_METHODS_H_

#include <memory>
#include <string>
#include <vector>

#include "apps/config.h"
#include "apps/run_outputs.h"
#include "backend/hybrid_slam.h"
#include "core/log_replay.h"
#include "core/log_source.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "frontend/fastslam.h"
#include "frontend/laser_odometry.h"

// The four methods of `hslam map` (odometry, psm, frontend, hybrid), each one run over a
// streamed log behind one result.

namespace hslam::apps {

struct MapMethodResult {
  // One pose per scan placed (fewer than the log's when the run was stopped).
  Trajectory trajectory;
  // The method's milliseconds per scan (none for odometry, which only looks poses up).
  std::vector<double> scan_ms;
  // The laser odometry's counters (psm; the track of frontend and hybrid).
  frontend::LaserOdometryStats track;
  // frontend and hybrid: the filter; hybrid: the back end and the run's counters.
  std::unique_ptr<frontend::FastSlam> filter;
  std::unique_ptr<backend::BackEnd> back_end;
  backend::HybridSlamRun hybrid;
};

// Runs `method` with `config` (its motion source among them) over `log`, as `controls` say.
// Fails when the log lacks what the method needs, a replay of the log fails, or (hybrid)
// the back end does; the message names neither the log nor the method.
Status RunMapMethod(const std::string& method, const HslamConfig& config, const LogSource& log,
                    const RunControls& controls, MapMethodResult* result);

// The method's part of report.json: particles, resamplings, the back end's numbers, the
// counters of the filter, the back end and the laser odometry.
void FillMethodReport(const std::string& method, const HslamConfig& config,
                      const MapMethodResult& result, RunReport* report);

}  // namespace hslam::apps

#endif  // HSLAM_APPS_MAP_METHODS_H_
