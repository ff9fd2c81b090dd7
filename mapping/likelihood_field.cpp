// Likelihood field: Thrun, Burgard & Fox, Probabilistic Robotics (2005), §6.4, Table 6.3.
#include "mapping/likelihood_field.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <opencv2/imgproc.hpp>

namespace hslam::mapping {
namespace {

constexpr std::uint8_t kFree = 255;  // distanceTransform measures to the nearest 0 pixel
constexpr std::uint8_t kObstacle = 0;

void CheckOptions(const LikelihoodFieldOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) {
    std::fprintf(stderr, "LikelihoodField: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

// Cells of margin around the obstacles' box, so that every cell within max_distance_m of
// an obstacle is stored.
int MarginCells(const LikelihoodFieldOptions& options, double resolution_m) {
  return static_cast<int>(std::ceil(options.max_distance_m / resolution_m)) + 1;
}

bool FitsField(std::int64_t width, std::int64_t height) {
  return width > 0 && height > 0 && width * height <= LikelihoodField::kMaxCells;
}

}  // namespace

bool LikelihoodFieldOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(sigma_hit_m > 0.0 && sigma_hit_m <= 10.0)) return fail("sigma_hit_m must be in (0, 10] m");
  if (!(z_hit > 0.0 && z_hit <= 1.0)) return fail("z_hit must be in (0, 1]");
  if (!(z_rand > 0.0 && z_rand <= 1.0)) return fail("z_rand must be in (0, 1]");
  if (!(z_hit + z_rand <= 1.0 + 1e-9)) return fail("z_hit + z_rand must be at most 1");
  if (!(max_distance_m > 0.0 && max_distance_m <= 10.0))
    return fail("max_distance_m must be in (0, 10] m");
  if (!(occupied_probability > 0.5 && occupied_probability < 1.0))
    return fail("occupied_probability must be in (0.5, 1)");
  if (!(beam_stride >= 1 && beam_stride <= (1 << 20)))
    return fail("beam_stride must be in [1, 2^20]");
  if (!(max_range_m > 0.0 && max_range_m <= 1e4)) return fail("max_range_m must be in (0, 1e4] m");
  return true;
}

LikelihoodField::LikelihoodField(const LikelihoodFieldOptions& options, double resolution_m,
                                 const Pose2& T_world_field)
    : options_(options),
      resolution_m_(resolution_m),
      inv_resolution_(1.0 / resolution_m),
      distance_step_m_(options.max_distance_m / kMaxCode),
      T_world_field_(T_world_field),
      T_field_world_(T_world_field.Inverse()) {
  // The one place that evaluates exp and log: scoring then only looks values up.
  for (int code = 0; code <= kMaxCode; ++code)
    log_likelihood_of_code_[code] =
        static_cast<float>(EndpointLogLikelihood(code * distance_step_m_));
}

double LikelihoodField::EndpointLogLikelihood(double distance_m) const {
  // Table 6.3: q = z_hit · prob(dist, σ_hit) + z_random / z_max, prob the zero-mean normal.
  const double d = std::min(distance_m, options_.max_distance_m);
  const double sigma = options_.sigma_hit_m;
  const double gaussian =
      std::exp(-0.5 * d * d / (sigma * sigma)) / (std::sqrt(2.0 * M_PI) * sigma);
  return std::log(options_.z_hit * gaussian + options_.z_rand / options_.max_range_m);
}

void LikelihoodField::BuildFromObstacles(const cv::Mat& obstacles) {
  width_ = obstacles.cols;
  height_ = obstacles.rows;
  // With DIST_MASK_PRECISE, DIST_L2 is the exact Euclidean transform (Felzenszwalb's
  // algorithm), in pixels between cell centres.
  cv::Mat distance_px;
  cv::distanceTransform(obstacles, distance_px, cv::DIST_L2, cv::DIST_MASK_PRECISE, CV_32F);
  codes_.resize(static_cast<std::size_t>(width_) * height_);
  const double codes_per_px = resolution_m_ / distance_step_m_;
  for (int j = 0; j < height_; ++j) {
    const float* in = distance_px.ptr<float>(j);
    std::uint8_t* out = codes_.data() + static_cast<std::size_t>(j) * width_;
    for (int i = 0; i < width_; ++i)
      out[i] =
          static_cast<std::uint8_t>(std::min<double>(kMaxCode, std::lround(in[i] * codes_per_px)));
  }
}

LikelihoodField LikelihoodField::FromGrid(const OccupancyGrid& grid,
                                          const LikelihoodFieldOptions& options) {
  CheckOptions(options);
  const double r = grid.resolution_m();
  const std::optional<CellBox>& known = grid.KnownBounds();
  if (!known) return LikelihoodField(options, r, Pose2());
  const int margin = MarginCells(options, r);
  const std::int64_t min_x = std::int64_t{known->min.x} - margin;
  const std::int64_t min_y = std::int64_t{known->min.y} - margin;
  const std::int64_t width = std::int64_t{known->max.x} + margin - min_x + 1;
  const std::int64_t height = std::int64_t{known->max.y} + margin - min_y + 1;
  if (!FitsField(width, height) || min_x < INT_MIN / 2 || min_y < INT_MIN / 2 ||
      min_x + width > INT_MAX / 2 || min_y + height > INT_MAX / 2)
    return LikelihoodField(options, r, Pose2());
  const int x0 = static_cast<int>(min_x), y0 = static_cast<int>(min_y);
  LikelihoodField field(
      options, r, Pose2(OccupancyGrid::CellEdgeM(x0, r), OccupancyGrid::CellEdgeM(y0, r), 0.0));

  // Raw-value threshold: unknown cells never pass it.
  using Value = OccupancyGrid::Value;
  const Value occupied = OccupancyGrid::ProbabilityThresholdValue(options.occupied_probability);
  constexpr int kTile = OccupancyGrid::kTileSize;
  cv::Mat obstacles(static_cast<int>(height), static_cast<int>(width), CV_8UC1, cv::Scalar(kFree));
  bool any_obstacle = false;
  for (int j = 0; j < obstacles.rows; ++j) {
    const int y = y0 + j;
    std::uint8_t* out = obstacles.ptr<std::uint8_t>(j);
    // One tile lookup per 64-cell span of the row.
    for (int x = x0; x < x0 + obstacles.cols;) {
      const int span_end = std::min(x0 + obstacles.cols, (OccupancyGrid::TileOf(x) + 1) * kTile);
      const Value* tile = grid.TileData(OccupancyGrid::TileOf(x), OccupancyGrid::TileOf(y));
      if (tile == nullptr) {
        x = span_end;
        continue;
      }
      const Value* row = tile + OccupancyGrid::OffsetInTile(y) * kTile;
      for (; x < span_end; ++x) {
        if (row[OccupancyGrid::OffsetInTile(x)] >= occupied) {
          out[x - x0] = kObstacle;
          any_obstacle = true;
        }
      }
    }
  }
  if (any_obstacle) field.BuildFromObstacles(obstacles);
  return field;
}

LikelihoodField LikelihoodField::FromMapImage(const MapImage& map,
                                              const LikelihoodFieldOptions& options) {
  CheckOptions(options);
  const double r = map.resolution_m;
  if (!(r > 0.0 && std::isfinite(r))) {
    std::fprintf(stderr, "LikelihoodField: invalid map resolution %g\n", r);
    std::abort();
  }
  if (map.image.empty() || map.image.type() != CV_8UC1) return LikelihoodField(options, r, Pose2());
  const int margin = MarginCells(options, r);
  const std::int64_t width = std::int64_t{map.image.cols} + 2 * margin;
  const std::int64_t height = std::int64_t{map.image.rows} + 2 * margin;
  if (!FitsField(width, height)) return LikelihoodField(options, r, Pose2());
  // Field cell (i, j) is pixel (col i − margin, row rows − 1 − (j − margin)).
  LikelihoodField field(options, r, map.origin * Pose2(-margin * r, -margin * r, 0.0));

  const cv::Mat trinary = TrinaryImage(map);
  cv::Mat obstacles(static_cast<int>(height), static_cast<int>(width), CV_8UC1, cv::Scalar(kFree));
  bool any_obstacle = false;
  for (int row = 0; row < trinary.rows; ++row) {
    const std::uint8_t* in = trinary.ptr<std::uint8_t>(row);
    std::uint8_t* out = obstacles.ptr<std::uint8_t>(margin + trinary.rows - 1 - row) + margin;
    for (int col = 0; col < trinary.cols; ++col) {
      if (in[col] == 0) {
        out[col] = kObstacle;
        any_obstacle = true;
      }
    }
  }
  if (any_obstacle) field.BuildFromObstacles(obstacles);
  return field;
}

double LikelihoodField::DistanceAt(const Eigen::Vector2d& p_world) const {
  const Eigen::Vector2d p = T_field_world_ * p_world;
  return CodeAt(p.x() * inv_resolution_, p.y() * inv_resolution_) * distance_step_m_;
}

double LikelihoodField::LogLikelihood(const LaserScan& scan, const Pose2& T_world_robot) const {
  const Pose2 T_field_laser = T_field_world_ * T_world_robot * scan.T_robot_laser;
  // Work in cell units: endpoint = (t + r·(cos θ_i, sin θ_i)) / resolution.
  const double tu = T_field_laser.x * inv_resolution_;
  const double tv = T_field_laser.y * inv_resolution_;
  // Beam directions by rotating the first one by the (strided) increment: two sin/cos per
  // call instead of per beam; the rounding drift after n steps is ~n·1e-16 rad.
  const double first = T_field_laser.yaw + scan.angle_min_rad;
  double c = std::cos(first), s = std::sin(first);
  const double step = scan.angle_increment_rad * options_.beam_stride;
  const double cos_step = std::cos(step), sin_step = std::sin(step);
  const float max_range_m = static_cast<float>(options_.max_range_m);

  double sum = 0.0;
  const int n = scan.size();
  for (int i = 0; i < n; i += options_.beam_stride) {
    if (scan.IsHit(i) && scan.ranges_m[i] <= max_range_m) {
      const double range_cells = scan.ranges_m[i] * inv_resolution_;
      const std::uint8_t code = CodeAt(tu + range_cells * c, tv + range_cells * s);
      sum += log_likelihood_of_code_[code];
    }
    const double next_c = c * cos_step - s * sin_step;
    s = s * cos_step + c * sin_step;
    c = next_c;
  }
  return sum;
}

}  // namespace hslam::mapping
