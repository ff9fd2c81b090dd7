#include "backend/internal/match_ridge.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace hslam::backend::internal {

Ridge ClassifyRidge(const RidgeReach& reach, double min_m) {
  Ridge ridge;
  const int widest = static_cast<int>(std::max_element(reach.begin(), reach.end()) - reach.begin());
  if (!(reach[widest] >= min_m)) return ridge;
  for (int k = 0; k < kRidgeDirections; ++k) {
    // Steps apart over the half turn: directions k and k + n are the same line.
    const int steps = std::abs(k - widest);
    const int apart = std::min(steps, kRidgeDirections - steps);
    if (apart > 2 && reach[k] >= min_m) {
      ridge.shape = Ridge::Shape::kAmbiguous;
      return ridge;
    }
  }
  ridge.shape = Ridge::Shape::kCorridor;
  ridge.direction_rad = M_PI * widest / kRidgeDirections;
  return ridge;
}

}  // namespace hslam::backend::internal
