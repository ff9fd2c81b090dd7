#include "core/world.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <utility>

#include "core/file_io.h"
#include "core/image_codec.h"

namespace hslam {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();
// Images above this many pixels per side are rejected as absurd (a 2 km world at 5 cm,
// the limit of the map files the world is written to).
constexpr int kMaxImageSidePixels = 40000;

bool HasImageExtension(const std::string& path) {
  const size_t dot = path.rfind('.');
  if (dot == std::string::npos) return false;
  std::string extension = path.substr(dot + 1);
  for (char& c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension == "pgm" || extension == "png";
}

}  // namespace

World::World(cv::Mat cells, double resolution_m, const Eigen::Vector2d& origin_xy_m) {
  if (cells.type() != CV_8UC1 || !(resolution_m > 0.0) || !std::isfinite(resolution_m)) return;
  cells_ = std::move(cells);
  resolution_m_ = resolution_m;
  origin_ = origin_xy_m;
}

Status World::FromImage(const std::string& path, double resolution_m, World* world) {
  if (!(resolution_m > 0.0) || !std::isfinite(resolution_m))
    return Status::InvalidInput(path + ": the resolution must be a positive number of metres");
  if (path.size() > 5 && path.compare(path.size() - 5, 5, ".yaml") == 0)
    return Status::InvalidInput(path + ": give the map's image and its resolution, not the YAML");
  if (!HasImageExtension(path))
    return Status::InvalidInput(path + ": a world image must be a .pgm or .png file");
  const Status readable = CheckReadableFile(path);
  if (!readable.ok()) return readable;
  cv::Mat image;
  if (Status s = ReadImageFile(path, cv::IMREAD_GRAYSCALE, &image); !s.ok()) return s;
  if (image.empty()) return Status::InvalidInput(path + ": cannot decode the image");
  if (image.cols > kMaxImageSidePixels || image.rows > kMaxImageSidePixels)
    return Status::InvalidInput(path + ": image too large");
  cv::Mat cells(image.size(), CV_8UC1);
  // Black (< 128) is a wall, as map_server reads an occupancy image with negate = 0.
  for (int row = 0; row < image.rows; ++row) {
    const std::uint8_t* in = image.ptr<std::uint8_t>(row);
    std::uint8_t* out = cells.ptr<std::uint8_t>(row);
    for (int col = 0; col < image.cols; ++col) out[col] = in[col] < 128 ? kWallCell : kFreeCell;
  }
  *world = World(std::move(cells), resolution_m, Eigen::Vector2d::Zero());
  return Status::Ok();
}

bool World::Contains(double x_m, double y_m) const {
  const double gx = (x_m - origin_.x()) / resolution_m_;
  const double gy = (y_m - origin_.y()) / resolution_m_;
  return gx >= 0.0 && gy >= 0.0 && gx < cells_.cols && gy < cells_.rows;
}

bool World::IsOccupied(double x_m, double y_m) const {
  if (!Contains(x_m, y_m)) return false;
  const int ix = static_cast<int>((x_m - origin_.x()) / resolution_m_);
  const int iy = static_cast<int>((y_m - origin_.y()) / resolution_m_);
  return IsWallCell(std::min(ix, cells_.cols - 1), std::min(iy, cells_.rows - 1));
}

double World::ClearanceM(double x_m, double y_m, double search_radius_m) const {
  if (empty()) return search_radius_m;
  const double gx = (x_m - origin_.x()) / resolution_m_;
  const double gy = (y_m - origin_.y()) / resolution_m_;
  const double radius_cells = search_radius_m / resolution_m_;
  const int ix_min = std::max(0, static_cast<int>(std::floor(gx - radius_cells)));
  const int iy_min = std::max(0, static_cast<int>(std::floor(gy - radius_cells)));
  const int ix_max = std::min(cells_.cols - 1, static_cast<int>(std::floor(gx + radius_cells)));
  const int iy_max = std::min(cells_.rows - 1, static_cast<int>(std::floor(gy + radius_cells)));
  double best_cells = radius_cells;
  for (int iy = iy_min; iy <= iy_max; ++iy) {
    for (int ix = ix_min; ix <= ix_max; ++ix) {
      if (!IsWallCell(ix, iy)) continue;
      // Distance from the point to the cell square [ix, ix+1] x [iy, iy+1].
      const double dx = std::max({ix - gx, 0.0, gx - (ix + 1)});
      const double dy = std::max({iy - gy, 0.0, gy - (iy + 1)});
      best_cells = std::min(best_cells, std::hypot(dx, dy));
    }
  }
  return std::min(search_radius_m, best_cells * resolution_m_);
}

double World::CastRay(const Eigen::Vector2d& origin_xy, double angle_rad,
                      double max_range_m) const {
  if (empty() || !(max_range_m >= 0.0)) return kInfinity;
  const double dx = std::cos(angle_rad);
  const double dy = std::sin(angle_rad);
  // Work in cell units: x to the right, y up, (0, 0) at the raster's lower-left corner.
  const double gx = (origin_xy.x() - origin_.x()) / resolution_m_;
  const double gy = (origin_xy.y() - origin_.y()) / resolution_m_;
  const double max_t = max_range_m / resolution_m_;
  const double width = cells_.cols;
  const double height = cells_.rows;

  // Clip the ray to the raster box (slab method) so that a ray from outside starts at its
  // entry point; a ray from inside has t_enter = 0. The raster is convex, so a ray that
  // leaves it never comes back.
  double t_enter = 0.0;
  double t_exit = kInfinity;
  const auto clip = [&](double g, double d, double size) {
    if (d == 0.0) {
      if (g < 0.0 || g >= size) t_exit = -1.0;
      return;
    }
    double t0 = (0.0 - g) / d;
    double t1 = (size - g) / d;
    if (t0 > t1) std::swap(t0, t1);
    t_enter = std::max(t_enter, t0);
    t_exit = std::min(t_exit, t1);
  };
  clip(gx, dx, width);
  clip(gy, dy, height);
  if (t_exit < t_enter || t_enter > max_t) return kInfinity;

  int ix = std::clamp(static_cast<int>(std::floor(gx + t_enter * dx)), 0, cells_.cols - 1);
  int iy = std::clamp(static_cast<int>(std::floor(gy + t_enter * dy)), 0, cells_.rows - 1);
  const int step_x = dx > 0.0 ? 1 : -1;
  const int step_y = dy > 0.0 ? 1 : -1;
  // Ray parameter (in cells) at which the ray crosses the next vertical / horizontal
  // cell boundary, and the parameter spacing between consecutive such boundaries.
  const double t_delta_x = dx != 0.0 ? 1.0 / std::abs(dx) : kInfinity;
  const double t_delta_y = dy != 0.0 ? 1.0 / std::abs(dy) : kInfinity;
  double t_max_x = dx > 0.0 ? (ix + 1 - gx) / dx : dx < 0.0 ? (ix - gx) / dx : kInfinity;
  double t_max_y = dy > 0.0 ? (iy + 1 - gy) / dy : dy < 0.0 ? (iy - gy) / dy : kInfinity;
  double t = t_enter;
  while (true) {
    if (IsWallCell(ix, iy)) return t * resolution_m_;
    if (t_max_x < t_max_y) {
      t = t_max_x;
      ix += step_x;
      t_max_x += t_delta_x;
      if (ix < 0 || ix >= cells_.cols) return kInfinity;
    } else {
      t = t_max_y;
      iy += step_y;
      t_max_y += t_delta_y;
      if (iy < 0 || iy >= cells_.rows) return kInfinity;
    }
    if (t > max_t) return kInfinity;
  }
}

cv::Mat World::ToMapServerImage() const {
  cv::Mat image(cells_.size(), CV_8UC1);
  for (int row = 0; row < cells_.rows; ++row) {
    const std::uint8_t* in = cells_.ptr<std::uint8_t>(row);
    std::uint8_t* out = image.ptr<std::uint8_t>(row);
    for (int col = 0; col < cells_.cols; ++col) out[col] = in[col] == kWallCell ? 0 : 254;
  }
  return image;
}

double Route::LengthM() const {
  double length_m = 0.0;
  Eigen::Vector2d previous = start_pose.translation();
  for (const Eigen::Vector2d& waypoint : waypoints_m) {
    length_m += (waypoint - previous).norm();
    previous = waypoint;
  }
  return length_m;
}

}  // namespace hslam
