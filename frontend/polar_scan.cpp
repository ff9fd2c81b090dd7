// Preprocessing of Polar Scan Matching: Diosi & Kleeman, "Fast laser scan matching using
// polar coordinates", IJRR 26(10), 2007, §3.1 (median filter, far points, segmentation).
#include "frontend/polar_scan.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace hslam::frontend {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr int kMaxMedianWindow = 15;
// Points on each side of a dense laser's point that its normal is fitted to, at most.
constexpr int kMaxNormalReach = 10;

}  // namespace

bool PolarScan::SameGeometry(const PolarScan& other) const {
  return size() == other.size() && std::abs(angle_min_rad - other.angle_min_rad) < 1e-6 &&
         std::abs(angle_increment_rad - other.angle_increment_rad) < 1e-9;
}

void PreparePolarScan(const LaserScan& scan, const PsmOptions& options, PolarScan* out) {
  const int n = scan.size();
  out->time_s = scan.time_s;
  out->angle_min_rad = scan.angle_min_rad;
  out->angle_increment_rad = scan.angle_increment_rad;
  out->T_robot_laser = scan.T_robot_laser;
  out->range_m.resize(n);
  out->segment.assign(n, 0);
  out->x_m.resize(n);
  out->y_m.resize(n);
  out->valid_count = 0;

  const float max_range = static_cast<float>(std::min(options.max_range_m, scan.range_max_m));
  const float min_range = static_cast<float>(std::max(options.min_range_m, scan.range_min_m));
  // Usable hits; no-returns and invalid beams count as "infinitely far" in the median so
  // that an isolated reading among no-returns is dropped, as a mixed pixel would be.
  const auto raw = [&](int i) {
    return scan.IsHit(i) ? scan.ranges_m[i] : std::numeric_limits<float>::infinity();
  };
  const int half = std::min(options.median_window, kMaxMedianWindow) / 2;
  float window[kMaxMedianWindow];
  for (int i = 0; i < n; ++i) {
    int count = 0;
    for (int k = std::max(0, i - half); k <= std::min(n - 1, i + half); ++k)
      window[count++] = raw(k);
    std::nth_element(window, window + count / 2, window + count);
    const float r = window[count / 2];
    out->range_m[i] = (std::isfinite(r) && r >= min_range && r <= max_range) ? r : kNaN;
  }

  // Segmentation (§3.1): neighbours belong together when the range jump is small or the
  // line through the two previous points predicts this one.
  const float threshold = static_cast<float>(options.segment_break_m);
  int segment_id = 0;
  int segment_start = -1;
  const auto close_segment = [&](int end_exclusive) {
    // A segment of a single point cannot be interpolated against: not usable.
    if (segment_start >= 0 && end_exclusive - segment_start == 1) out->segment[segment_start] = 0;
  };
  for (int i = 0; i < n; ++i) {
    const float r = out->range_m[i];
    if (std::isnan(r)) {
      close_segment(i);
      segment_start = -1;
      continue;
    }
    bool joins = false;
    if (segment_start >= 0) {
      const float previous = out->range_m[i - 1];
      joins = std::abs(r - previous) < threshold;
      if (!joins && i - 2 >= segment_start) {
        const float extrapolated = 2.0f * previous - out->range_m[i - 2];
        joins = std::abs(r - extrapolated) < threshold;
      }
    }
    if (!joins) {
      close_segment(i);
      ++segment_id;
      segment_start = i;
    }
    out->segment[i] = segment_id;
  }
  close_segment(n);

  for (int i = 0; i < n; ++i) {
    if (out->segment[i] == 0) continue;
    const double bearing = scan.angle_min_rad + i * scan.angle_increment_rad;
    out->x_m[i] = static_cast<float>(out->range_m[i] * std::cos(bearing));
    out->y_m[i] = static_cast<float>(out->range_m[i] * std::sin(bearing));
    ++out->valid_count;
  }
  out->normal_x.assign(n, kNaN);
  out->normal_y.assign(n, kNaN);
  const double increment = std::abs(scan.angle_increment_rad);
  const bool dense = increment > 0.0 && increment < options.dense_increment_rad;
  for (int i = 1; i + 1 < n; ++i) {
    const int id = out->segment[i];
    if (id == 0 || out->segment[i - 1] != id || out->segment[i + 1] != id) continue;
    if (!dense) {
      const float tx = out->x_m[i + 1] - out->x_m[i - 1];
      const float ty = out->y_m[i + 1] - out->y_m[i - 1];
      const float length = std::hypot(tx, ty);
      if (length < 1e-6f) continue;
      out->normal_x[i] = -ty / length;
      out->normal_y[i] = tx / length;
      continue;
    }
    // The total-least-squares line through the segment's points within the span.
    const double spacing = out->range_m[i] * increment;
    const int reach = std::clamp(static_cast<int>(std::ceil(0.5 * options.normal_span_m / spacing)),
                                 1, kMaxNormalReach);
    double sx = 0.0, sy = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
    int count = 0;
    for (int k = std::max(0, i - reach); k <= std::min(n - 1, i + reach); ++k) {
      if (out->segment[k] != id) continue;
      const double x = out->x_m[k], y = out->y_m[k];
      sx += x;
      sy += y;
      sxx += x * x;
      sxy += x * y;
      syy += y * y;
      ++count;
    }
    const double cxx = sxx - sx * sx / count, cxy = sxy - sx * sy / count,
                 cyy = syy - sy * sy / count;
    // The normal: the scatter's minor axis, the eigenvector of its smaller eigenvalue,
    // from whichever of the two equivalent forms is the better conditioned.
    const double minor =
        0.5 * (cxx + cyy) - std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
    const double ax = cxy, ay = minor - cxx;  // (C - minor I) (ax, ay) = 0
    const double bx = minor - cyy, by = cxy;
    const bool use_a = ax * ax + ay * ay >= bx * bx + by * by;
    const double nx = use_a ? ax : bx, ny = use_a ? ay : by;
    const double length = std::hypot(nx, ny);
    if (!(length > 1e-12)) continue;
    out->normal_x[i] = static_cast<float>(nx / length);
    out->normal_y[i] = static_cast<float>(ny / length);
  }
}

}  // namespace hslam::frontend
