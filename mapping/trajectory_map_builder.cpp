#include "mapping/trajectory_map_builder.h"

#include <cassert>

#include "core/resource_usage.h"

namespace hslam::mapping {

OccupancyGrid BuildMapFromTrajectory(const std::vector<const LaserScan*>& scans,
                                     const Trajectory& poses, const OccupancyGridOptions& options,
                                     std::vector<double>* insert_ms) {
  assert(scans.size() == poses.size());
  OccupancyGrid grid(options);
  if (insert_ms != nullptr) insert_ms->reserve(scans.size());
  for (size_t i = 0; i < scans.size() && i < poses.size(); ++i) {
    const Stopwatch stopwatch;
    grid.InsertScan(*scans[i], poses[i].pose);
    if (insert_ms != nullptr) insert_ms->push_back(stopwatch.ElapsedMs());
  }
  return grid;
}

}  // namespace hslam::mapping
