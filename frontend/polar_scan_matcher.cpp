// Polar Scan Matching: Diosi & Kleeman, "Fast laser scan matching using polar
// coordinates", IJRR 26(10), 2007. Section numbers below refer to that paper.
#include "frontend/polar_scan_matcher.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

namespace hslam::frontend {
namespace {

constexpr float kNone = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
// The orientation search's largest window (bearings) and the shifts it evaluates at once.
constexpr int kMaxWindow = 256;
constexpr int kLanes = 8;
// Bearings meeting their surface at more than ~80 degrees carry no usable line constraint.
constexpr double kMinIncidenceCosine = 0.17;

// atan2 to ~1e-5 rad from a minimax polynomial of atan on [0, 1]: the projection needs one
// per point and iteration, and std::atan2 would be most of the matcher's time. Selects
// instead of branches (0/0 at the origin is computed, then replaced) let the loop vectorise.
inline float FastAtan2(float y, float x) {
  const float ax = std::abs(x);
  const float ay = std::abs(y);
  const float big = std::max(ax, ay);
  const float t = std::min(ax, ay) / big;
  const float t2 = t * t;
  const float a =
      t *
      (0.99997726f +
       t2 * (-0.33262347f +
             t2 * (0.19354346f + t2 * (-0.11643287f + t2 * (0.05265332f + t2 * -0.01172120f)))));
  const float a_octant = ay > ax ? 1.57079632679f - a : a;
  const float a_half = x < 0.0f ? 3.14159265359f - a_octant : a_octant;
  const float angle = y < 0.0f ? -a_half : a_half;
  return big == 0.0f ? 0.0f : angle;
}

// Sums, for kLanes consecutive bearing shifts at once, the capped range differences of
// every stride-th bearing i < n: lane l pairs reference[i + kReferenceStep l] with
// projected[i + kProjectedStep l]. A pair with a side missing (NaN reference, inf
// projection) has a non-finite difference and adds 0, which leaves the sum unchanged. Each
// lane sums in the order one shift at a time would, so the sums are the same, but the
// lanes vectorise.
template <int kReferenceStep, int kProjectedStep>
void SumShiftedDifferences(const float* reference, const float* projected, int n, int stride,
                           float cap, float* sum_out, int* count_out) {
  float sum[kLanes] = {};
  int count[kLanes] = {};
  for (int i = 0; i < n; i += stride) {
    // Kept a loop: unrolled, GCC no longer vectorises it across the lanes.
#pragma GCC unroll 1
    for (int l = 0; l < kLanes; ++l) {
      const float d =
          std::abs(reference[i + kReferenceStep * l] - projected[i + kProjectedStep * l]);
      const bool paired = d < kNone;
      sum[l] += paired ? std::min(d, cap) : 0.0f;
      count[l] += paired;
    }
  }
  std::copy(sum, sum + kLanes, sum_out);
  std::copy(count, count + kLanes, count_out);
}

// PSM works in laser frames; callers speak robot frames. T_laser = T_rl^-1 T_robot T_rl.
Pose2 RobotToLaser(const Pose2& T_robot, const Pose2& T_rl) {
  return T_rl.Inverse() * T_robot * T_rl;
}
Pose2 LaserToRobot(const Pose2& T_laser, const Pose2& T_rl) {
  return T_rl * T_laser * T_rl.Inverse();
}

}  // namespace

const char* ToString(PsmStatus status) {
  switch (status) {
    case PsmStatus::kConverged:
      return "converged";
    case PsmStatus::kNotConverged:
      return "not converged";
    case PsmStatus::kTooFewPoints:
      return "too few points";
    case PsmStatus::kDegenerate:
      return "degenerate";
    case PsmStatus::kMismatchedScans:
      return "mismatched scans";
  }
  return "unknown";
}

PolarScanMatcher::PolarScanMatcher(const PsmOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "PolarScanMatcher: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

void PolarScanMatcher::UpdateBearingTables(const PolarScan& scan) {
  if (static_cast<int>(cos_.size()) == scan.size() && table_angle_min_ == scan.angle_min_rad &&
      table_increment_ == scan.angle_increment_rad)
    return;
  const int n = scan.size();
  cos_.resize(n);
  sin_.resize(n);
  for (int j = 0; j < n; ++j) {
    const double bearing = scan.angle_min_rad + j * scan.angle_increment_rad;
    cos_[j] = static_cast<float>(std::cos(bearing));
    sin_[j] = static_cast<float>(std::sin(bearing));
  }
  table_angle_min_ = scan.angle_min_rad;
  table_increment_ = scan.angle_increment_rad;
  padded_projected_.assign(n + 2 * kPadding, kNone);
  padded_reference_.assign(n + 2 * kPadding, kNaN);
  projected_u_.resize(n);
  projected_r_.resize(n);
}

// §3.1 "scan projection": each current point is moved into the reference frame and its
// polar coordinates computed; ranges at the reference bearings are interpolated between
// neighbouring points of one segment. Where several surfaces cover a bearing the nearest
// wins (occlusion); a segment whose points run backwards in bearing is seen from behind
// from the reference pose and is not used.
void PolarScanMatcher::Project(const PolarScan& current, const Pose2& T) {
  const int n = current.size();
  float* const projected = padded_projected_.data() + kPadding;
  std::fill(projected, projected + n, kNone);
  const float c = static_cast<float>(std::cos(T.yaw));
  const float s = static_cast<float>(std::sin(T.yaw));
  const float tx = static_cast<float>(T.x);
  const float ty = static_cast<float>(T.y);
  const float angle_min = static_cast<float>(current.angle_min_rad);
  const float inverse_increment = static_cast<float>(1.0 / current.angle_increment_rad);
  const float* const x = current.x_m.data();
  const float* const y = current.y_m.data();
  float* const r = projected_r_.data();
  float* const u = projected_u_.data();
  // All points, usable or not (the others are never read): without a branch it vectorises.
  for (int i = 0; i < n; ++i) {
    const float px = c * x[i] - s * y[i] + tx;
    const float py = s * x[i] + c * y[i] + ty;
    r[i] = std::sqrt(px * px + py * py);
    u[i] = (FastAtan2(py, px) - angle_min) * inverse_increment;
  }
  const float half_turn = 0.5f * n;  // a jump this large in bearing index is a wrap-around
  for (int i = 1; i < n; ++i) {
    if (!current.IsValid(i) || current.segment[i] != current.segment[i - 1]) continue;
    const float u0 = u[i - 1];
    const float u1 = u[i];
    if (!(u1 > u0) || u1 - u0 > half_turn) continue;  // seen from behind, or wrapped
    const int first = std::max(0, static_cast<int>(std::ceil(u0)));
    const int last = std::min(n - 1, static_cast<int>(std::floor(u1)));
    if (first > last) continue;  // no reference bearing between the two: skip the division
    const float r0 = r[i - 1];
    const float slope = (r[i] - r0) / (u1 - u0);
    for (int j = first; j <= last; ++j) {
      const float range = r0 + slope * (static_cast<float>(j) - u0);
      if (range < projected[j]) projected[j] = range;
    }
  }
}

// §3.2: e(k) = mean_j |r_ref(j) - r_cur(j + k)| over bearings where both exist; the best k
// is refined by a parabola through its neighbours. A current scan rotated by +k bearings
// too far shows its features k bearings higher, hence the minus sign.
double PolarScanMatcher::OrientationStep(const PolarScan& reference, int window,
                                         double max_error) const {
  static_assert(kPadding >= kMaxWindow + kLanes, "shifted reads must stay in the padding");
  const int n = reference.size();
  const float cap = static_cast<float>(max_error);
  const int min_pairs = std::max(3, options_.min_associated / 2);
  // e(k) for k in [-window, window], kept for the parabola; window is small (<= ~100).
  double errors[2 * kMaxWindow + 1];
  window = std::min(window, kMaxWindow);
  // A wide search on a dense scan samples every stride-th bearing (about 180 of them):
  // the coarse minimum only has to fall in the fine search's basin, and it costs
  // (2 window + 1) x bearings otherwise.
  const int stride = window > 16 ? std::max(1, n / 180) : 1;
  const int min_sampled_pairs = std::max(3, min_pairs / stride);
  // Shift k pairs reference bearing j with projected bearing j + k, for j = j0, j0 + stride,
  // ... where j0 = max(0, -k). The padding stands in for the bearings outside the scan.
  // For k >= 0 the sampled j do not depend on k; for k < 0 the sampled j + k do not.
  const float* const reference_range = padded_reference_.data() + kPadding;
  const float* const projected_range = projected();
  const auto shift_block = [&](int k_first, int k_last) {
    float sum[kLanes] = {};
    int count[kLanes] = {};
    if (k_first < 0) {
      SumShiftedDifferences<-1, 0>(reference_range - k_first, projected_range, n, stride, cap, sum,
                                   count);
    } else {
      SumShiftedDifferences<0, 1>(reference_range, projected_range + k_first, n, stride, cap, sum,
                                  count);
    }
    for (int k = k_first; k <= std::min(k_last, k_first + kLanes - 1); ++k) {
      const int l = k - k_first;
      errors[k + window] = count[l] >= min_sampled_pairs ? sum[l] / count[l]
                                                         : std::numeric_limits<double>::infinity();
    }
  };
  for (int k = -window; k < 0; k += kLanes) shift_block(k, -1);
  for (int k = 0; k <= window; k += kLanes) shift_block(k, window);

  double best_error = std::numeric_limits<double>::infinity();
  int best_k = 0;
  for (int k = -window; k <= window; ++k) {
    if (errors[k + window] < best_error) {
      best_error = errors[k + window];
      best_k = k;
    }
  }
  if (!std::isfinite(best_error)) return 0.0;
  double refined = best_k;
  if (best_k > -window && best_k < window) {
    const double e_minus = errors[best_k - 1 + window];
    const double e_plus = errors[best_k + 1 + window];
    const double curvature = e_minus - 2.0 * best_error + e_plus;
    if (std::isfinite(curvature) && curvature > 0.0)
      refined += 0.5 * (e_minus - e_plus) / curvature;
  }
  return -refined * reference.angle_increment_rad;
}

// §3.3: the projected range at bearing phi changes by cos(phi) dx + sin(phi) dy when the
// current scan moves by (dx, dy); solve sum_j w_j (dr_j - H_j d)^2 -> min with
// w_j = C / (dr_j^2 + C), residuals above max_error left out.
bool PolarScanMatcher::TranslationStep(const PolarScan& reference, double max_error,
                                       double weight_c, Eigen::Vector2d* delta) const {
  const int n = reference.size();
  const float* const projected_range = projected();
  double a00 = 0.0, a01 = 0.0, a11 = 0.0, b0 = 0.0, b1 = 0.0;
  int count = 0;
  for (int j = 0; j < n; ++j) {
    if (projected_range[j] == kNone || !reference.IsValid(j)) continue;
    const double dr = reference.range_m[j] - projected_range[j];
    if (std::abs(dr) > max_error) continue;
    const double w = weight_c / (dr * dr + weight_c);
    const double h0 = cos_[j];
    const double h1 = sin_[j];
    a00 += w * h0 * h0;
    a01 += w * h0 * h1;
    a11 += w * h1 * h1;
    b0 += w * h0 * dr;
    b1 += w * h1 * dr;
    ++count;
  }
  if (count < 3) return false;
  // A small Levenberg term keeps an unobservable direction (a corridor) at the guess
  // instead of letting it run off on noise.
  const double damping = 1e-6 * (a00 + a11);
  a00 += damping;
  a11 += damping;
  const double det = a00 * a11 - a01 * a01;
  if (!(det > 0.0)) return false;
  *delta = Eigen::Vector2d(a11 * b0 - a01 * b1, a00 * b1 - a01 * b0) / det;
  return true;
}

// The point-to-line system on the polar association at pose T: for each associated
// bearing j the residual is the range difference measured along the reference surface's
// normal n (from the neighbouring reference points), e = (r_ref - r_cur)(n . u), and
// moving the current scan by (dx, dy, dyaw) about its own origin t changes it by
// -(n_x dx + n_y dy + n . perp(p - t) dyaw). Unlike PSM's range-only rows, this knows
// that sliding along a wall changes nothing, so a corridor shows up as a weak direction.
PolarScanMatcher::LineSystem PolarScanMatcher::AccumulateLineSystem(const PolarScan& reference,
                                                                    const Pose2& T,
                                                                    double max_error,
                                                                    double weight_c) const {
  LineSystem system;
  const int n = reference.size();
  const float* const projected_range = projected();
  for (int j = 0; j < n; ++j) {
    if (projected_range[j] == kNone || !reference.IsValid(j)) continue;
    const double dr = reference.range_m[j] - projected_range[j];
    if (std::abs(dr) > max_error) continue;
    system.sum_abs_m += std::abs(dr);
    ++system.associated;
    const double nx = reference.normal_x[j], ny = reference.normal_y[j];
    if (std::isnan(nx)) continue;
    const double incidence = nx * cos_[j] + ny * sin_[j];
    if (std::abs(incidence) < kMinIncidenceCosine) continue;  // grazing: no line to lean on
    const double e = dr * incidence;
    const double w = weight_c / (e * e + weight_c);
    const double px = reference.x_m[j] - T.x, py = reference.y_m[j] - T.y;
    const Eigen::Vector3d J(nx, ny, nx * -py + ny * px);
    system.JtWJ.noalias() += w * J * J.transpose();
    system.JtWe.noalias() += w * e * J;
    system.sum_w += w;
    system.sum_w_e2 += w * e * e;
    ++system.rows;
  }
  return system;
}

// Association statistics and the information at the solution.
void PolarScanMatcher::Finish(const PolarScan& reference, const Pose2& T, double max_error,
                              double weight_c, PsmResult* result) const {
  const LineSystem system = AccumulateLineSystem(reference, T, max_error, weight_c);
  result->associated = system.associated;
  result->error_m = system.associated > 0 ? system.sum_abs_m / system.associated : 0.0;
  if (system.sum_w <= 0.0) return;
  const double floor = options_.range_sigma_floor_m * options_.range_sigma_floor_m;
  const Eigen::Matrix3d information_laser =
      system.JtWJ / std::max(floor, system.sum_w_e2 / system.sum_w);

  // Robot-frame information: J_l^T I_l J_l with J_l = d(laser pose)/d(robot pose),
  // taken by central differences of the frame change (exact enough, three compositions).
  const Pose2& T_rl = reference.T_robot_laser;
  const Pose2 T_robot = LaserToRobot(T, T_rl);
  Eigen::Matrix3d J_l;
  constexpr double kStep = 1e-6;
  for (int k = 0; k < 3; ++k) {
    Pose2 plus = T_robot, minus = T_robot;
    (k == 0 ? plus.x : k == 1 ? plus.y : plus.yaw) += kStep;
    (k == 0 ? minus.x : k == 1 ? minus.y : minus.yaw) -= kStep;
    const Pose2 a = RobotToLaser(plus, T_rl), b = RobotToLaser(minus, T_rl);
    J_l.col(k) << (a.x - b.x) / (2 * kStep), (a.y - b.y) / (2 * kStep),
        WrapAngle(a.yaw - b.yaw) / (2 * kStep);
  }
  result->information = J_l.transpose() * information_laser * J_l;

  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(
      result->information.topLeftCorner<2, 2>());
  const double weak = eigen.eigenvalues()(0), strong = eigen.eigenvalues()(1);
  if (strong > 0.0 && weak < options_.corridor_information_ratio * strong) {
    result->corridor = true;
    const Eigen::Vector2d along = eigen.eigenvectors().col(0);
    double direction = std::atan2(along.y(), along.x());
    if (direction > M_PI / 2) direction -= M_PI;
    if (direction <= -M_PI / 2) direction += M_PI;
    result->corridor_direction_rad = direction;
  }
}

double PolarScanMatcher::FitError(const PolarScan& reference, const PolarScan& current,
                                  const Pose2& T_ref_cur) {
  const double cap = options_.final_max_error_m;
  if (!reference.SameGeometry(current) || reference.size() < 3) return cap;
  UpdateBearingTables(reference);
  Project(current, RobotToLaser(T_ref_cur, reference.T_robot_laser));
  const float* const projected_range = projected();
  double sum = 0.0;
  int count = 0;
  for (int j = 0; j < reference.size(); ++j) {
    if (projected_range[j] == kNone || !reference.IsValid(j)) continue;
    sum += std::min<double>(std::abs(reference.range_m[j] - projected_range[j]), cap);
    ++count;
  }
  return count > 0 ? sum / count : cap;
}

PsmResult PolarScanMatcher::Match(const PolarScan& reference, const PolarScan& current,
                                  const Pose2& guess) {
  PsmResult result;
  result.T_ref_cur = guess;
  if (!reference.SameGeometry(current) || reference.size() < 3) {
    result.status = PsmStatus::kMismatchedScans;
    return result;
  }
  if (reference.valid_count < options_.min_associated ||
      current.valid_count < options_.min_associated) {
    result.status = PsmStatus::kTooFewPoints;
    return result;
  }
  UpdateBearingTables(reference);
  float* const reference_range = padded_reference_.data() + kPadding;
  for (int j = 0; j < reference.size(); ++j)
    reference_range[j] = reference.IsValid(j) ? reference.range_m[j] : kNaN;

  const Pose2& T_rl = reference.T_robot_laser;
  Pose2 T = RobotToLaser(guess, T_rl);
  const double increment = reference.angle_increment_rad;
  const int wide_window = static_cast<int>(std::ceil(options_.search_window_rad / increment));
  const int fine_window =
      std::max(2, static_cast<int>(std::ceil(options_.fine_search_window_rad / increment)));
  bool first_orientation = true;
  int quiet_steps = 0;  // consecutive iterations with a change below the thresholds
  bool converged = false;
  double max_error = options_.max_error_m;
  double weight_c = options_.weight_c_m2;
  int iteration = 0;
  for (; iteration < options_.max_iterations; ++iteration) {
    if (iteration >= options_.reduce_after_iterations) {
      max_error = options_.final_max_error_m;
      weight_c = options_.final_weight_c_m2;
    }
    Project(current, T);
    bool small_change = false;
    if (iteration % 2 == 0) {  // orientation and translation steps alternate (§3.4)
      const double rotation =
          OrientationStep(reference, first_orientation ? wide_window : fine_window, max_error);
      first_orientation = false;
      // The shift rotates the projection about the reference origin.
      T = Pose2(0.0, 0.0, rotation) * T;
      small_change = std::abs(rotation) < options_.converged_rotation_rad;
    } else {
      Eigen::Vector2d delta;
      if (!TranslationStep(reference, max_error, weight_c, &delta)) {
        result.status = PsmStatus::kDegenerate;
        result.iterations = iteration + 1;
        return result;
      }
      T = Pose2(T.x + delta.x(), T.y + delta.y(), T.yaw);
      small_change = delta.norm() < options_.converged_translation_m;
    }
    quiet_steps = small_change ? quiet_steps + 1 : 0;
    if (quiet_steps >= options_.converged_steps && iteration >= 1) {
      converged = true;
      ++iteration;
      break;
    }
  }
  // Gauss-Newton on the point-to-line system from the PSM solution: PSM's range-only
  // rows leave a bias where surfaces are oblique, and its orientation is quantised by the
  // parabolic fit on a V-shaped error; a few steps here remove both.
  max_error = options_.final_max_error_m;
  weight_c = options_.final_weight_c_m2;
  bool refined_converged = options_.refine_iterations == 0 && converged;
  for (int step = 0; step < options_.refine_iterations; ++step, ++iteration) {
    Project(current, T);
    const LineSystem system = AccumulateLineSystem(reference, T, max_error, weight_c);
    if (system.rows < 3) break;
    const Eigen::Matrix3d H =
        system.JtWJ + 1e-6 * system.JtWJ.trace() * Eigen::Matrix3d::Identity();
    const Eigen::Vector3d delta = H.ldlt().solve(system.JtWe);
    if (!delta.allFinite()) break;
    T = Pose2(T.x + delta.x(), T.y + delta.y(), T.yaw + delta.z());
    refined_converged = delta.head<2>().norm() < options_.converged_translation_m &&
                        std::abs(delta.z()) < options_.converged_rotation_rad;
    if (refined_converged) {
      ++iteration;
      break;
    }
  }
  result.iterations = iteration;
  Project(current, T);
  Finish(reference, T, max_error, weight_c, &result);
  const double needed = std::max<double>(options_.min_associated,
                                         options_.min_associated_fraction * current.valid_count);
  if (result.associated < needed) {
    result.status = PsmStatus::kTooFewPoints;
    result.information.setZero();
    result.corridor = false;
    return result;
  }
  if (!result.information.allFinite() || result.information.trace() <= 0.0) {
    result.status = PsmStatus::kDegenerate;
    result.information.setZero();
    return result;
  }
  result.T_ref_cur = LaserToRobot(T, T_rl);
  result.status = refined_converged ? PsmStatus::kConverged : PsmStatus::kNotConverged;
  return result;
}

}  // namespace hslam::frontend
