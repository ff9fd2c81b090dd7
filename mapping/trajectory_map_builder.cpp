#include "mapping/trajectory_map_builder.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "core/resource_usage.h"

namespace hslam::mapping {

Status BuildMapFromTrajectory(const LogSource& log, const Trajectory& poses,
                              const OccupancyGridOptions& options, OccupancyGrid* grid,
                              std::vector<double>* insert_ms) {
  *grid = OccupancyGrid(options);
  const int n = std::min(log.counts().front_scans, static_cast<int>(poses.size()));
  if (insert_ms != nullptr) insert_ms->reserve(n);
  return ForEachScan(log, [&](int i, const LaserScan& scan) {
    if (i >= n) return false;
    const Stopwatch stopwatch;
    grid->InsertScan(scan, poses[i].pose);
    if (insert_ms != nullptr) insert_ms->push_back(stopwatch.ElapsedMs());
    return true;
  });
}

Status CheckMapExtent(const Trajectory& poses, const OccupancyGridOptions& options) {
  Eigen::Vector2d low = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector2d high = -low;
  const double limit = options.max_extent_m - 2.0 * options.max_range_m;
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const Eigen::Vector2d p = poses[i].pose.translation();
    low = low.cwiseMin(p);
    high = high.cwiseMax(p);
    const double side = (high - low).maxCoeff();
    if (!(side <= limit)) {
      char where[96];
      std::snprintf(where, sizeof(where), "scan %zu (t = %.3f s)", i, poses[i].time_s);
      return Status::InvalidInput(
          std::string(where) + " takes the map beyond grid.max_extent_m (" +
          std::to_string(static_cast<long long>(options.max_extent_m)) +
          " m a side): its trajectory spans " +
          std::to_string(static_cast<long long>(std::ceil(side + 2.0 * options.max_range_m))) +
          " m");
    }
  }
  return Status::Ok();
}

}  // namespace hslam::mapping
