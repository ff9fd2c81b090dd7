#include "frontend/psm_options.h"

namespace hslam::frontend {

bool PsmOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(max_range_m > min_range_m) || !(min_range_m >= 0.0))
    return fail("psm: need 0 <= min_range_m < max_range_m");
  if (median_window < 1 || median_window % 2 == 0 || median_window > 15)
    return fail("psm: median_window must be odd, 1..15");
  if (!(segment_break_m > 0.0)) return fail("psm: segment_break_m must be positive");
  if (!(dense_increment_rad >= 0.0 && dense_increment_rad <= 0.1))
    return fail("psm: dense_increment_rad must be in [0, 0.1]");
  if (!(normal_span_m > 0.0 && normal_span_m <= 1.0))
    return fail("psm: normal_span_m must be in (0, 1]");
  if (!(search_window_rad > 0.0) || search_window_rad > 3.2 || !(fine_search_window_rad > 0.0))
    return fail("psm: search windows must be in (0, pi]");
  if (!(max_error_m > 0.0) || !(final_max_error_m > 0.0))
    return fail("psm: max errors must be positive");
  if (!(weight_c_m2 > 0.0) || !(final_weight_c_m2 > 0.0))
    return fail("psm: weighting constants must be positive");
  if (max_iterations < 1 || max_iterations > 1000) return fail("psm: max_iterations 1..1000");
  if (converged_steps < 1) return fail("psm: converged_steps must be >= 1");
  if (refine_iterations < 0 || refine_iterations > 100)
    return fail("psm: refine_iterations 0..100");
  if (min_associated < 3) return fail("psm: min_associated must be >= 3");
  if (!(min_associated_fraction >= 0.0 && min_associated_fraction <= 1.0))
    return fail("psm: min_associated_fraction must be in [0, 1]");
  if (!(range_sigma_floor_m > 0.0)) return fail("psm: range_sigma_floor_m must be positive");
  if (!(corridor_information_ratio > 0.0 && corridor_information_ratio < 1.0))
    return fail("psm: corridor_information_ratio must be in (0, 1)");
  return true;
}

}  // namespace hslam::frontend
