#ifndef HSLAM_MAPPING_TRAJECTORY_MAP_BUILDER_H_
#define HSLAM_MAPPING_TRAJECTORY_MAP_BUILDER_H_

#include <vector>

#include "core/log_source.h"
#include "core/sensor_data.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "mapping/occupancy_grid.h"

namespace hslam::mapping {

// Builds a grid by inserting every front-laser scan of `log` (replayed) at its robot pose,
// the i-th at poses[i].pose, as far as both go (a run stopped early placed fewer scans than
// the log holds): the map of the odometry and laser-odometry methods, and the map rebuilt
// from corrected poses. Fills `insert_ms` with the time per scan if given. Errors are the
// log reader's.
Status BuildMapFromTrajectory(const LogSource& log, const Trajectory& poses,
                              const OccupancyGridOptions& options, OccupancyGrid* grid,
                              std::vector<double>* insert_ms = nullptr);

// Ok when the map of `poses` (their box, max_range_m around) fits options.max_extent_m a
// side; else InvalidInput naming the first pose beyond (its index and time).
Status CheckMapExtent(const Trajectory& poses, const OccupancyGridOptions& options);

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_TRAJECTORY_MAP_BUILDER_H_
