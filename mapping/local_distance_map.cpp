#include "mapping/local_distance_map.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

namespace hslam::mapping {

bool LocalDistanceMapOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(half_size_m > 0.0 && half_size_m <= 200.0)) return fail("half_size_m must be in (0, 200]");
  if (!(occupied_probability > 0.5 && occupied_probability < 1.0))
    return fail("occupied_probability must be in (0.5, 1)");
  if (!(max_distance_m > 0.0 && max_distance_m <= 10.0))
    return fail("max_distance_m must be in (0, 10] m");
  return true;
}

LocalDistanceMap::LocalDistanceMap(const LocalDistanceMapOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "LocalDistanceMap: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

int LocalDistanceMap::Build(const OccupancyGrid& grid, const Eigen::Vector2d& center_world) {
  const Eigen::Vector2d half(options_.half_size_m, options_.half_size_m);
  return Build(grid, center_world - half, center_world + half);
}

int LocalDistanceMap::Build(const OccupancyGrid& grid, const Eigen::Vector2d& min_world,
                            const Eigen::Vector2d& max_world) {
  using Value = OccupancyGrid::Value;
  constexpr int kTile = OccupancyGrid::kTileSize;
  resolution_m_ = grid.resolution_m();
  inv_resolution_ = 1.0 / resolution_m_;
  const Eigen::Vector2d center = 0.5 * (min_world + max_world);
  const Eigen::Vector2d half(options_.half_size_m, options_.half_size_m);
  const CellIndex min_cell = grid.WorldToCell(min_world.cwiseMax(center - half));
  const CellIndex max_cell = grid.WorldToCell(max_world.cwiseMin(center + half));
  min_cell_x_ = min_cell.x;
  min_cell_y_ = min_cell.y;
  // At least 2 × 2 cells, so interpolation always has four neighbours.
  width_ = std::max(max_cell.x - min_cell.x + 1, 2);
  height_ = std::max(max_cell.y - min_cell.y + 1, 2);
  obstacles_.create(height_, width_, CV_8UC1);  // reallocates only when it must grow

  const Value occupied = OccupancyGrid::ProbabilityThresholdValue(options_.occupied_probability);
  obstacle_count_ = 0;
  for (int row = 0; row < height_; ++row) {
    const int y = min_cell_y_ + row;
    std::uint8_t* out = obstacles_.ptr<std::uint8_t>(row);
    // One tile lookup per run of up to kTile cells of the row.
    for (int col = 0; col < width_;) {
      const int x = min_cell_x_ + col;
      const int span = std::min(width_ - col, kTile - OccupancyGrid::OffsetInTile(x));
      const Value* tile = grid.TileData(OccupancyGrid::TileOf(x), OccupancyGrid::TileOf(y));
      if (tile == nullptr) {
        std::fill(out + col, out + col + span, std::uint8_t{255});
      } else {
        const Value* cells =
            tile + OccupancyGrid::OffsetInTile(y) * kTile + OccupancyGrid::OffsetInTile(x);
        for (int k = 0; k < span; ++k) {
          const bool is_obstacle = cells[k] >= occupied;
          out[col + k] = is_obstacle ? 0 : 255;
          obstacle_count_ += is_obstacle;
        }
      }
      col += span;
    }
  }
  if (obstacle_count_ == 0) {
    distance_.create(height_, width_, CV_32FC1);
    distance_.setTo(static_cast<float>(options_.max_distance_m));
    return 0;
  }
  // The 3×3 chamfer mask is within a few per cent of the Euclidean distance, which is
  // all a residual clipped at max_distance_m needs, at a fraction of the 5×5 mask's cost.
  cv::distanceTransform(obstacles_, distance_, cv::DIST_L2, cv::DIST_MASK_3, CV_32F);
  distance_ *= resolution_m_;
  cv::min(distance_, options_.max_distance_m, distance_);
  return obstacle_count_;
}

bool LocalDistanceMap::Contains(const Eigen::Vector2d& p_world) const {
  const double u = p_world.x() * inv_resolution_ - min_cell_x_ - 0.5;
  const double v = p_world.y() * inv_resolution_ - min_cell_y_ - 0.5;
  return u >= 0.0 && v >= 0.0 && u < width_ - 1 && v < height_ - 1;
}

double LocalDistanceMap::Distance(const Eigen::Vector2d& p_world) const {
  Eigen::Vector2d unused;
  return DistanceAndGradient(p_world, &unused);
}

// Bilinear interpolation between the four surrounding cell centres:
//   d(u, v) = (1-fy)((1-fx) d00 + fx d10) + fy((1-fx) d01 + fx d11),
//   dd/du = (1-fy)(d10 - d00) + fy(d11 - d01),  dd/dv = (1-fx)(d01 - d00) + fx(d11 - d10),
// with (u, v) in cells, so the world gradient is (dd/du, dd/dv) / resolution.
double LocalDistanceMap::DistanceAndGradient(const Eigen::Vector2d& p_world,
                                             Eigen::Vector2d* gradient) const {
  const double u = p_world.x() * inv_resolution_ - min_cell_x_ - 0.5;
  const double v = p_world.y() * inv_resolution_ - min_cell_y_ - 0.5;
  // The negated test also rejects NaN.
  if (!(u >= 0.0 && v >= 0.0 && u < width_ - 1 && v < height_ - 1) || distance_.empty()) {
    gradient->setZero();
    return options_.max_distance_m;
  }
  const int i = static_cast<int>(u);
  const int j = static_cast<int>(v);
  const double fx = u - i;
  const double fy = v - j;
  const float* row0 = distance_.ptr<float>(j) + i;
  const float* row1 = distance_.ptr<float>(j + 1) + i;
  const double d00 = row0[0], d10 = row0[1], d01 = row1[0], d11 = row1[1];
  gradient->x() = ((1.0 - fy) * (d10 - d00) + fy * (d11 - d01)) * inv_resolution_;
  gradient->y() = ((1.0 - fx) * (d01 - d00) + fx * (d11 - d10)) * inv_resolution_;
  return (1.0 - fy) * ((1.0 - fx) * d00 + fx * d10) + fy * ((1.0 - fx) * d01 + fx * d11);
}

}  // namespace hslam::mapping
