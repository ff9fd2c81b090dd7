#ifndef HSLAM_MAPPING_RAY_CASTING_H_
#define HSLAM_MAPPING_RAY_CASTING_H_

#include <Eigen/Core>
#include <cstdint>
#include <cstdlib>
#include <type_traits>
#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "mapping/occupancy_grid.h"

namespace hslam::mapping {

namespace internal {

// The fixed-point walk relies on >> flooring negative numbers (guaranteed from C++20).
static_assert((std::int64_t{-1} >> 1) == -1, "arithmetic right shift required");

// visit(x, y) as a bool: false when a bool-returning visitor asks to stop.
template <typename Visit>
inline bool VisitCell(Visit& visit, int x, int y) {
  if constexpr (std::is_same_v<decltype(visit(x, y)), bool>) {
    return visit(x, y);
  } else {
    visit(x, y);
    return true;
  }
}

// Integer Bresenham with its error term, for lines too long for the fixed-point walk.
template <typename Visit>
void TraceLongLine(int x0, int y0, int x1, int y1, Visit& visit) {
  const int dx = std::abs(x1 - x0);
  const int dy = -std::abs(y1 - y0);
  const int step_x = x0 < x1 ? 1 : -1;
  const int step_y = y0 < y1 ? 1 : -1;
  int error = dx + dy;
  for (int x = x0, y = y0;;) {
    if (!VisitCell(visit, x, y) || (x == x1 && y == y1)) return;
    const int twice_error = 2 * error;
    if (twice_error >= dy) {
      error += dy;
      x += step_x;
    }
    if (twice_error <= dx) {
      error += dx;
      y += step_y;
    }
  }
}

}  // namespace internal

// Bresenham's line (1965): calls visit(x, y) for the 8-connected cells from (x0, y0) to
// (x1, y1), both endpoints included, in order from the start: one cell per step along the
// major axis, the one nearest to the true line (a tie — the line exactly between two
// cells — may go either way). `visit` returns void, or bool where false stops the walk. A
// template so that the per-cell call inlines (no std::function on the hot path).
//
// The minor coordinate is computed as a fixed-point DDA, minor = round(i · d_minor / n)
// with 40 fractional bits, rather than with Bresenham's error term: the error term's
// compare-and-correct is a loop-carried chain of ~5 dependent instructions per cell,
// while the fixed-point sum is a single add, so the update of the visited cell overlaps
// with the walk. Exact: for n < 2^19 steps the accumulated truncation, below n · 2^-40,
// is smaller than the distance 1/(2n) from any non-tie value to a rounding boundary.
// Longer lines use the integer error term. |x1 − x0| and |y1 − y0| must stay below 2^30.
template <typename Visit>
void TraceLine(int x0, int y0, int x1, int y1, Visit&& visit) {
  constexpr int kFractionBits = 40;
  const int dx = x1 - x0;
  const int dy = y1 - y0;
  const bool x_major = std::abs(dx) >= std::abs(dy);
  const int steps = x_major ? std::abs(dx) : std::abs(dy);
  if (steps >= (1 << 19)) {
    internal::TraceLongLine(x0, y0, x1, y1, visit);
    return;
  }
  if (steps == 0) {
    internal::VisitCell(visit, x0, y0);
    return;
  }
  const int minor_delta = x_major ? dy : dx;
  const std::int64_t slope = minor_delta * (std::int64_t{1} << kFractionBits) / steps;
  std::int64_t minor = std::int64_t{1} << (kFractionBits - 1);  // + 0.5: round to nearest
  if (x_major) {
    const int step = dx > 0 ? 1 : -1;
    for (int x = x0;; x += step, minor += slope) {
      if (!internal::VisitCell(visit, x, y0 + static_cast<int>(minor >> kFractionBits))) return;
      if (x == x1) return;
    }
  } else {
    const int step = dy > 0 ? 1 : -1;
    for (int y = y0;; y += step, minor += slope) {
      if (!internal::VisitCell(visit, x0 + static_cast<int>(minor >> kFractionBits), y)) return;
      if (y == y1) return;
    }
  }
}

// The cells of TraceLine in order (tests and tools; the hot path uses TraceLine).
std::vector<CellIndex> LineCells(const CellIndex& from, const CellIndex& to);

struct RayCastResult {
  bool hit = false;      // an occupied cell lies within max_range
  double range_m = 0.0;  // distance to it (see CastRay); max_range when !hit
  CellIndex cell;        // the occupied cell (when hit)
};

// Virtual range measurement: walks the cells the ray from `origin_world` at world angle
// `angle_rad` crosses (Amanatides & Woo 1987 voxel traversal: every crossed cell, so a ray
// cannot slip diagonally through an 8-connected wall as a Bresenham ray can) until a cell
// with occupancy probability >= occupied_probability. Its range is the middle of the ray's
// chord through that cell: the surface lies somewhere in the cell, the middle is unbiased.
// Unknown cells count as free. A ray starting inside an occupied cell hits at range 0.
RayCastResult CastRay(const OccupancyGrid& grid, const Eigen::Vector2d& origin_world,
                      double angle_rad, double max_range_m, double occupied_probability = 0.65);

// A virtual scan with the geometry of `scan` (bearings, range_max) from the laser pose
// T_world_laser: ranges_m gets one CastRay per beam, up to min(range_max_m, max_range_m);
// beams that hit nothing get scan.range_max_m (a no-return, as in LaserScan). `ranges_m`
// is resized, so passing the same vector each time avoids allocation.
void CastScan(const OccupancyGrid& grid, const Pose2& T_world_laser, const LaserScan& scan,
              double max_range_m, std::vector<float>* ranges_m, double occupied_probability = 0.65);

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_RAY_CASTING_H_
