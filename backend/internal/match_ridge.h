#ifndef HSLAM_BACKEND_INTERNAL_MATCH_RIDGE_H_
#define HSLAM_BACKEND_INTERNAL_MATCH_RIDGE_H_

#include <array>

namespace hslam::backend::internal {

// Directions over a half turn along which LoopCloser's ridge test walks from a match's best
// pose (k · pi / kRidgeDirections, k = 0 .. kRidgeDirections - 1).
constexpr int kRidgeDirections = 16;

// reach[k]: how far (metres, either way) along direction k the poses keep scoring about as
// well as the best one, without a break.
using RidgeReach = std::array<double, kRidgeDirections>;

// The plateau around a best pose: a peak (no reach of min_m), a corridor (reach of min_m
// along one direction, or neighbouring ones, only: a corridor between two of them), or
// ambiguous (reach in directions more than two steps apart).
struct Ridge {
  enum class Shape { kPeak, kCorridor, kAmbiguous };
  Shape shape = Shape::kPeak;
  // kCorridor: the direction of the longest reach, in [0, pi).
  double direction_rad = 0.0;
};

Ridge ClassifyRidge(const RidgeReach& reach, double min_m);

}  // namespace hslam::backend::internal

#endif  // HSLAM_BACKEND_INTERNAL_MATCH_RIDGE_H_
