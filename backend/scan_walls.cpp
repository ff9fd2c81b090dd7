#include "backend/scan_walls.h"

#include <algorithm>
#include <cmath>

#include "mapping/ray_casting.h"

namespace hslam::backend {

double WallGapOptions::Limit(double range_m, double beam_spacing_rad) const {
  return std::min(max_gap_m, gap_m + gap_beams * range_m * std::abs(beam_spacing_rad));
}

void InsertScanWalls(const LaserScan& scan, const Pose2& T_frame_robot, double max_range_m,
                     const WallGapOptions& gaps, mapping::OccupancyGrid* grid) {
  const Pose2 T_frame_laser = T_frame_robot * scan.T_robot_laser;
  const double hit = grid->options().hit_log_odds;
  bool have_last = false;
  mapping::CellIndex last_cell;
  double last_range = 0.0;
  Eigen::Vector2d last_point;
  for (int i = 0; i < scan.size(); ++i) {
    if (!scan.IsHit(i) || scan.ranges_m[i] > max_range_m) {
      have_last = false;
      continue;
    }
    const double r = scan.ranges_m[i], b = scan.Bearing(i);
    const Eigen::Vector2d point = T_frame_laser * Eigen::Vector2d(r * std::cos(b), r * std::sin(b));
    const mapping::CellIndex cell = grid->WorldToCell(point);
    if (have_last && (point - last_point).norm() <=
                         gaps.Limit(std::min(r, last_range), scan.angle_increment_rad)) {
      mapping::TraceLine(last_cell.x, last_cell.y, cell.x, cell.y, [&](int x, int y) {
        grid->Update({x, y}, hit);
      });
    } else {
      grid->Update(cell, hit);
    }
    have_last = true;
    last_cell = cell;
    last_range = r;
    last_point = point;
  }
}

}  // namespace hslam::backend
