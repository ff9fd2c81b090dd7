#ifndef HSLAM_MAPPING_TRAJECTORY_MAP_BUILDER_H_
#define HSLAM_MAPPING_TRAJECTORY_MAP_BUILDER_H_

#include <vector>

#include "core/log_source.h"
#include "core/sensor_data.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "mapping/occupancy_grid.h"

namespace hslam::mapping {

// Builds a grid by inserting every scan at its robot pose: scans[i] at poses[i].pose (the
// two must have equal sizes). Used for the odometry and laser-odometry methods and for
// rebuilding a map from corrected poses. Fills `insert_ms` with the time per scan if given.
OccupancyGrid BuildMapFromTrajectory(const std::vector<const LaserScan*>& scans,
                                     const Trajectory& poses, const OccupancyGridOptions& options,
                                     std::vector<double>* insert_ms = nullptr);
// The same over a log's front-laser scans, replayed: the i-th at poses[i].pose, as far as
// both go (a run stopped early placed fewer scans than the log holds). Errors are the log
// reader's.
Status BuildMapFromTrajectory(const LogSource& log, const Trajectory& poses,
                              const OccupancyGridOptions& options, OccupancyGrid* grid,
                              std::vector<double>* insert_ms = nullptr);

// Ok when the map of `poses` (their box, max_range_m around) fits options.max_extent_m a
// side; else InvalidInput naming the first pose beyond (its index and time).
Status CheckMapExtent(const Trajectory& poses, const OccupancyGridOptions& options);

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_TRAJECTORY_MAP_BUILDER_H_
