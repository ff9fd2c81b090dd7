#include "mapping/ray_casting.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>

namespace hslam::mapping {
namespace {

constexpr int kMaxRayCells = 1 << 24;

}  // namespace

std::vector<CellIndex> LineCells(const CellIndex& from, const CellIndex& to) {
  std::vector<CellIndex> cells;
  cells.reserve(
      static_cast<std::size_t>(std::max(std::abs(to.x - from.x), std::abs(to.y - from.y))) + 1);
  TraceLine(from.x, from.y, to.x, to.y, [&cells](int x, int y) { cells.push_back({x, y}); });
  return cells;
}

RayCastResult CastRay(const OccupancyGrid& grid, const Eigen::Vector2d& origin_world,
                      double angle_rad, double max_range_m, double occupied_probability) {
  using Value = OccupancyGrid::Value;
  RayCastResult result;
  result.range_m = max_range_m;
  if (!(max_range_m > 0.0) || !origin_world.allFinite() || !std::isfinite(angle_rad)) return result;
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  const double resolution = grid.resolution_m();
  const Value threshold = OccupancyGrid::ProbabilityThresholdValue(occupied_probability);
  const double dir_x = std::cos(angle_rad);
  const double dir_y = std::sin(angle_rad);
  CellIndex cell = grid.WorldToCell(origin_world);
  const int step_x = dir_x >= 0.0 ? 1 : -1;
  const int step_y = dir_y >= 0.0 ? 1 : -1;
  // Ray length t (metres) at the next vertical / horizontal cell border, and between two.
  double next_x_t =
      dir_x == 0.0 ? kInfinity : ((cell.x + (step_x > 0)) * resolution - origin_world.x()) / dir_x;
  double next_y_t =
      dir_y == 0.0 ? kInfinity : ((cell.y + (step_y > 0)) * resolution - origin_world.y()) / dir_y;
  const double delta_x_t = dir_x == 0.0 ? kInfinity : resolution / std::abs(dir_x);
  const double delta_y_t = dir_y == 0.0 ? kInfinity : resolution / std::abs(dir_y);

  int tile_x = INT_MIN;
  int tile_y = INT_MIN;
  const Value* cells = nullptr;  // the tile of the current cell, looked up once per tile
  double enter_t = 0.0;
  bool origin_cell = true;
  // The step cap keeps cell indices far from overflow whatever max_range_m is.
  for (int step = 0; enter_t <= max_range_m && step < kMaxRayCells; ++step) {
    if (OccupancyGrid::TileOf(cell.x) != tile_x || OccupancyGrid::TileOf(cell.y) != tile_y) {
      tile_x = OccupancyGrid::TileOf(cell.x);
      tile_y = OccupancyGrid::TileOf(cell.y);
      cells = grid.TileData(tile_x, tile_y);
    }
    const double exit_t = std::min(next_x_t, next_y_t);
    if (cells != nullptr && cells[OccupancyGrid::OffsetInTile(cell.y) * OccupancyGrid::kTileSize +
                                  OccupancyGrid::OffsetInTile(cell.x)] >= threshold) {
      result.hit = true;
      result.cell = cell;
      result.range_m = origin_cell ? 0.0 : std::min(0.5 * (enter_t + exit_t), max_range_m);
      return result;
    }
    enter_t = std::max(0.0, exit_t);
    origin_cell = false;
    if (next_x_t < next_y_t) {
      cell.x += step_x;
      next_x_t += delta_x_t;
    } else {
      cell.y += step_y;
      next_y_t += delta_y_t;
    }
  }
  return result;
}

void CastScan(const OccupancyGrid& grid, const Pose2& T_world_laser, const LaserScan& scan,
              double max_range_m, std::vector<float>* ranges_m, double occupied_probability) {
  ranges_m->resize(scan.ranges_m.size());
  const double limit_m = std::min(scan.range_max_m, max_range_m);
  for (int i = 0; i < scan.size(); ++i) {
    const RayCastResult ray =
        CastRay(grid, T_world_laser.translation(), T_world_laser.yaw + scan.Bearing(i), limit_m,
                occupied_probability);
    (*ranges_m)[i] = static_cast<float>(ray.hit ? ray.range_m : scan.range_max_m);
  }
}

}  // namespace hslam::mapping
