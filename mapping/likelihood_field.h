// Likelihood-field measurement model: Thrun, Burgard & Fox, Probabilistic Robotics (2005),
// §6.4, Table 6.3 (likelihood_field_range_finder_model), used as p(z_t | x_t) by the
// particle filter of the "generic SLAM, IMU + laser, no kinematic model" paper (design §6).
#ifndef HSLAM_MAPPING_LIKELIHOOD_FIELD_H_
#define HSLAM_MAPPING_LIKELIHOOD_FIELD_H_

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/sensor_data.h"
#include "mapping/map_io.h"
#include "mapping/occupancy_grid.h"

namespace hslam::mapping {

struct LikelihoodFieldOptions {
  // Standard deviation of the hit term's Gaussian around the nearest obstacle, metres.
  double sigma_hit_m = 0.05;
  // Weight of the hit term (Table 6.3's z_hit).
  double z_hit = 0.9;
  // Weight of the uniform random term z_random / z_max; > 0 keeps every score finite.
  double z_rand = 0.1;
  // Distances to the nearest obstacle are clipped here; endpoints off the field get it.
  double max_distance_m = 1.0;
  // Grid cells that are known with p >= this are obstacles (FromGrid only).
  double occupied_probability = 0.65;
  // Only every beam_stride-th beam (0, k, 2k, ...) is scored.
  int beam_stride = 1;
  // Hits farther than this are skipped; also the z_max of the random term, metres.
  double max_range_m = 30.0;

  // True when every field is usable; otherwise false with the reason in `why`.
  bool IsValid(std::string* why) const;
};

// A precomputed field of the per-endpoint log-likelihood log(z_hit·N(d; σ_hit) +
// z_rand / max_range) over a 2D map, d being the distance to the nearest obstacle cell:
// scoring a scan is one table lookup per beam. Immutable once built, so it may be read
// from many threads; move-only because a building-sized field is tens of MB.
class LikelihoodField {
 public:
  // Distances are stored as codes 0..kMaxCode in steps of max_distance_m / kMaxCode.
  static constexpr int kMaxCode = 255;
  // Fields with more cells than this are not built (a 580 m square at 5 cm); see empty().
  static constexpr std::int64_t kMaxCells = std::int64_t{1} << 27;

  // The field of the grid's cells that are known with p >= options.occupied_probability,
  // over KnownBounds() plus a max_distance_m margin. An empty grid, a grid without
  // obstacles or one larger than kMaxCells gives an empty field. Invalid options abort
  // with the reason (a programming or configuration error).
  static LikelihoodField FromGrid(const OccupancyGrid& grid, const LikelihoodFieldOptions& options);
  // The field of a saved map, for localization: obstacles are the pixels TrinaryImage()
  // classifies as occupied (the map's own thresholds, mode and negate; the option
  // occupied_probability is not used), the origin's yaw is honoured. An empty image, one
  // without obstacles or one larger than kMaxCells gives an empty field. Invalid options
  // or a non-positive resolution abort.
  static LikelihoodField FromMapImage(const MapImage& map, const LikelihoodFieldOptions& options);

  LikelihoodField(LikelihoodField&&) noexcept = default;
  LikelihoodField& operator=(LikelihoodField&&) noexcept = default;
  LikelihoodField(const LikelihoodField&) = delete;
  LikelihoodField& operator=(const LikelihoodField&) = delete;

  // Σ over the scored beams of the log-likelihood of the beam's endpoint, laser mounted
  // at scan.T_robot_laser on the robot at T_world_robot (Table 6.3 in log space). Scored
  // beams: every beam_stride-th one that IsHit with range <= max_range_m; endpoints off
  // the field (or a non-finite pose) score as max_distance_m. 0 for a scan without
  // scored beams. Allocates nothing.
  double LogLikelihood(const LaserScan& scan, const Pose2& T_world_robot) const;

  // Distance from the cell holding p_world to the nearest obstacle cell (centre to
  // centre), quantised to max_distance_m / kMaxCode and clipped to max_distance_m; off
  // the field, max_distance_m.
  double DistanceAt(const Eigen::Vector2d& p_world) const;
  // The model's per-endpoint log-likelihood at distance d (evaluated, not looked up).
  double EndpointLogLikelihood(double distance_m) const;

  const LikelihoodFieldOptions& options() const { return options_; }
  double resolution_m() const { return resolution_m_; }
  int width() const { return width_; }
  int height() const { return height_; }
  // No obstacle cells are stored: every endpoint scores as max_distance_m.
  bool empty() const { return codes_.empty(); }
  // World pose of the lower-left corner of field cell (0, 0).
  const Pose2& T_world_field() const { return T_world_field_; }

 private:
  LikelihoodField(const LikelihoodFieldOptions& options, double resolution_m,
                  const Pose2& T_world_field);
  // Fills codes_ from `obstacles` (CV_8UC1, 0 on obstacles, row j = field cell row j).
  void BuildFromObstacles(const cv::Mat& obstacles);
  // Code of the cell holding field-frame point (u, v) in cells; kMaxCode off the field.
  std::uint8_t CodeAt(double u_cells, double v_cells) const {
    // The negated test also sends NaN off the field; the casts then truncate values
    // known to be in [0, width) × [0, height), which is floor.
    if (!(u_cells >= 0.0 && v_cells >= 0.0 && u_cells < width_ && v_cells < height_))
      return kMaxCode;
    return codes_[static_cast<std::size_t>(static_cast<int>(v_cells)) * width_ +
                  static_cast<int>(u_cells)];
  }

  LikelihoodFieldOptions options_;
  double resolution_m_ = 0.05;
  double inv_resolution_ = 20.0;
  double distance_step_m_ = 0.0;  // max_distance_m / kMaxCode
  Pose2 T_world_field_;
  Pose2 T_field_world_;
  int width_ = 0;
  int height_ = 0;
  // One byte per cell, row-major (row j = field y in [j, j+1)·r): a quarter of a float
  // field's cache footprint; the 1 KB code → log-likelihood table stays in L1.
  std::vector<std::uint8_t> codes_;
  std::array<float, kMaxCode + 1> log_likelihood_of_code_{};
};

}  // namespace hslam::mapping

#endif  // HSLAM_MAPPING_LIKELIHOOD_FIELD_H_
