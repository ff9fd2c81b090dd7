#ifndef HSLAM_BACKEND_SCAN_WALLS_H_
#define HSLAM_BACKEND_SCAN_WALLS_H_

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "mapping/occupancy_grid.h"

namespace hslam::backend {

// Which neighbouring hits of a scan lie on one wall: closer than gap_m + gap_beams · range ·
// beam spacing (the nearer range), and no farther apart than max_gap_m.
struct WallGapOptions {
  double gap_m = 0.2;
  double gap_beams = 3.0;
  double max_gap_m = 1.0;

  double Limit(double range_m, double beam_spacing_rad) const;
};

// Marks the hits of `scan` within max_range_m as obstacles of `grid` (hit_log_odds each),
// and the cells between neighbouring hits of one wall: a scan a metre from the next sees a
// wall as dots 10-50 cm apart, and a matcher against the dots alone finds bumps between
// every two of them. No free space is traced: for matching, not for a map to look at.
void InsertScanWalls(const LaserScan& scan, const Pose2& T_frame_robot, double max_range_m,
                     const WallGapOptions& gaps, mapping::OccupancyGrid* grid);

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_SCAN_WALLS_H_
