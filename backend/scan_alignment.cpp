#include "backend/scan_alignment.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/pose2.h"
#include "core/resource_usage.h"

namespace hslam::backend {

namespace {

// The side of the cell square never exceeds this (cells): 2048² cells of 48 bytes are
// 200 MB, and at 0.1 m cover a window spread over 200 m, far beyond what 2·window_scans
// scans of a walking robot see. A wider window would alias cells, never crash.
constexpr int kMaxSideLog2 = 11;

// Sums of the end points falling into cells, over a square of 2^k × 2^k cells addressed
// by cell index modulo the side: a sliding window of scans needs only the cells its
// points cover, whatever the size of the map. Points are added (+1) and removed (-1)
// exactly, so the window slides by adding the newest scan and removing the oldest.
class LineCells {
 public:
  struct Line {
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();
  };

  void Reset(double cell_m, int side_log2) {
    cell_m_ = cell_m;
    inv_cell_ = 1.0 / cell_m;
    mask_ = (1 << side_log2) - 1;
    side_log2_ = side_log2;
    sums_.assign(std::size_t{1} << (2 * side_log2), Sums{});
  }

  void Add(const Eigen::Vector2d& p, double weight) {
    const int cx = static_cast<int>(std::floor(p.x() * inv_cell_));
    const int cy = static_cast<int>(std::floor(p.y() * inv_cell_));
    Sums& c = sums_[Index(cx, cy)];
    // Offsets from the cell's corner keep the second moments well conditioned.
    const double x = p.x() - cx * cell_m_, y = p.y() - cy * cell_m_;
    c.n += weight;
    c.x += weight * x;
    c.y += weight * y;
    c.xx += weight * x * x;
    c.xy += weight * x * y;
    c.yy += weight * y * y;
  }

  // The line through the points of the 3×3 block around the cell holding p: mean μ and
  // covariance C of the points; the normal is C's eigenvector of the smaller eigenvalue.
  // False when the block has fewer than min_points or is not line-like
  // (λ_min > max_ratio · λ_max).
  bool Fit(const Eigen::Vector2d& p, int min_points, double max_ratio, Line* line) const {
    const int cx = static_cast<int>(std::floor(p.x() * inv_cell_));
    const int cy = static_cast<int>(std::floor(p.y() * inv_cell_));
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
    for (int dy = -1; dy <= 1; ++dy) {
      for (int dx = -1; dx <= 1; ++dx) {
        const Sums& c = sums_[Index(cx + dx, cy + dy)];
        if (c.n < 0.5) continue;  // empty (removals leave rounding dust)
        // The neighbour's moments, shifted to the centre cell's corner.
        const double ox = dx * cell_m_, oy = dy * cell_m_;
        n += c.n;
        sx += c.x + c.n * ox;
        sy += c.y + c.n * oy;
        sxx += c.xx + 2.0 * ox * c.x + c.n * ox * ox;
        sxy += c.xy + ox * c.y + oy * c.x + c.n * ox * oy;
        syy += c.yy + 2.0 * oy * c.y + c.n * oy * oy;
      }
    }
    if (n < min_points - 0.5) return false;
    const double mx = sx / n, my = sy / n;
    const double cxx = sxx / n - mx * mx, cxy = sxy / n - mx * my, cyy = syy / n - my * my;
    // Eigenvalues of the 2×2 covariance: (tr/2) ± sqrt(((cxx-cyy)/2)² + cxy²).
    const double half_trace = 0.5 * (cxx + cyy);
    const double root = std::sqrt(0.25 * (cxx - cyy) * (cxx - cyy) + cxy * cxy);
    const double l_max = half_trace + root, l_min = half_trace - root;
    if (!(l_max > 0.0) || l_min > max_ratio * l_max) return false;
    // (C - λ_min I) v = 0: v ∥ (cxy, λ_min - cxx) and ∥ (λ_min - cyy, cxy); the longer of
    // the two is the better conditioned (λ_min < λ_max here, so one is non-zero).
    const Eigen::Vector2d v1(cxy, l_min - cxx), v2(l_min - cyy, cxy);
    const Eigen::Vector2d& v = v1.squaredNorm() >= v2.squaredNorm() ? v1 : v2;
    const double norm = v.norm();
    if (!(norm > 0.0)) return false;
    line->mean = Eigen::Vector2d(cx * cell_m_ + mx, cy * cell_m_ + my);
    line->normal = v / norm;
    return true;
  }

 private:
  struct Sums {
    double n = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0;
  };
  // Two's complement makes the mask a modulo for negative cells too.
  std::size_t Index(int cx, int cy) const {
    return (static_cast<std::size_t>(cy & mask_) << side_log2_) |
           static_cast<std::size_t>(cx & mask_);
  }

  double cell_m_ = 0.1;
  double inv_cell_ = 10.0;
  int mask_ = 0;
  int side_log2_ = 0;
  std::vector<Sums> sums_;
};

// The end points of a scan in the robot frame: every hit within max_range_m.
void EndPoints(const LaserScan& scan, double max_range_m, std::vector<Eigen::Vector2d>* out) {
  out->clear();
  for (int i = 0; i < scan.size(); ++i) {
    if (!(scan.IsHit(i) && scan.ranges_m[i] <= max_range_m)) continue;
    const double r = scan.ranges_m[i];
    const double b = scan.Bearing(i);
    out->push_back(scan.T_robot_laser * Eigen::Vector2d(r * std::cos(b), r * std::sin(b)));
  }
}

struct LineMatch {
  Pose2 pose;
  bool converged = false;
  double inlier_share = 0.0;
};

// Gauss-Newton on the point-to-line residuals r_i = n_iᵀ(R(θ) p_i + t - μ_i), each point
// re-associated with the line of its cell's block every iteration, with the prior x₀:
//   (Σ w J Jᵀ / σ² + Λ) δ = -(Σ w r J / σ² + Λ (x - x₀)),  J_i = [n_x, n_y, n_iᵀ R'(θ) p_i],
// Huber weights w, Λ = diag(1/σ_xy², 1/σ_xy², 1/σ_θ²): the directions the neighbours
// leave open (a corridor's axis) keep the placed pose.
LineMatch MatchToLines(const std::vector<Eigen::Vector2d>& points, const LineCells& cells,
                       const Pose2& prior, const ScanAlignmentOptions& o) {
  LineMatch match;
  match.pose = prior;
  if (points.size() < 10) return match;
  const double inv_variance = 1.0 / (o.point_sigma_m * o.point_sigma_m);
  const Eigen::Vector3d lambda(1.0 / (o.prior_sigma_m * o.prior_sigma_m),
                               1.0 / (o.prior_sigma_m * o.prior_sigma_m),
                               1.0 / (o.prior_sigma_rad * o.prior_sigma_rad));
  Pose2 pose = prior;
  int inliers = 0;
  LineCells::Line line;
  for (int iteration = 0; iteration < o.max_iterations; ++iteration) {
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    inliers = 0;
    for (const Eigen::Vector2d& p : points) {
      const Eigen::Vector2d rp(c * p.x() - s * p.y(), s * p.x() + c * p.y());
      const Eigen::Vector2d q(rp.x() + pose.x, rp.y() + pose.y);
      if (!cells.Fit(q, o.min_line_points, o.max_line_ratio, &line)) continue;
      const double r = line.normal.dot(q - line.mean);
      if (std::abs(r) > o.max_residual_m) continue;
      ++inliers;
      // R'(θ) p = (-(R p)_y, (R p)_x).
      const Eigen::Vector3d J(line.normal.x(), line.normal.y(),
                              line.normal.y() * rp.x() - line.normal.x() * rp.y());
      const double w = std::abs(r) <= o.huber_m ? 1.0 : o.huber_m / std::abs(r);
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
    }
    if (inliers < 10) return match;
    H *= inv_variance;
    g *= inv_variance;
    const Eigen::Vector3d offset(pose.x - prior.x, pose.y - prior.y,
                                 WrapAngle(pose.yaw - prior.yaw));
    H.diagonal() += lambda;
    g += lambda.cwiseProduct(offset);
    const Eigen::Vector3d delta = -H.ldlt().solve(g);
    if (!delta.allFinite()) return match;
    pose = Pose2(pose.x + delta.x(), pose.y + delta.y(), pose.yaw + delta.z());
    if (delta.head<2>().norm() < o.min_step_m && std::abs(delta.z()) < o.min_step_rad) {
      match.converged = true;
      break;
    }
  }
  match.pose = pose;
  match.inlier_share = static_cast<double>(inliers) / points.size();
  return match;
}

// The smallest k with 2^k cells spanning every window's points: the farthest a pose of
// a window lies from its centre scan, plus the laser's reach, on both sides.
int SideLog2(const Trajectory& trajectory, int n, const ScanAlignmentOptions& o) {
  double spread_m = 0.0;
  for (int i = 0; i < n; ++i)
    for (int j = std::max(0, i - o.window_scans); j <= std::min(n - 1, i + o.window_scans); ++j)
      spread_m = std::max(
          spread_m, (trajectory[j].pose.translation() - trajectory[i].pose.translation()).norm());
  const double side_cells = 2.0 * (spread_m + o.max_range_m + o.max_correction_m) / o.cell_m + 4;
  int k = 4;
  while (k < kMaxSideLog2 && (1 << k) < side_cells) ++k;
  return k;
}

}  // namespace

bool ScanAlignmentOptions::IsValid(std::string* why) const {
  const auto fail = [why](const std::string& reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(passes >= 0 && passes <= 10)) return fail("passes must be in [0, 10]");
  if (!(window_scans >= 1)) return fail("window_scans must be >= 1");
  if (!(max_range_m > 0.0)) return fail("max_range_m must be positive");
  if (!(cell_m >= 0.01 && cell_m <= 1.0)) return fail("cell_m must be in [0.01, 1] m");
  if (!(min_line_points >= 2)) return fail("min_line_points must be >= 2");
  if (!(max_line_ratio > 0.0 && max_line_ratio <= 1.0))
    return fail("max_line_ratio must be in (0, 1]");
  if (!(max_iterations >= 1 && max_iterations <= 100))
    return fail("max_iterations must be in [1, 100]");
  if (!(min_step_m > 0.0 && min_step_rad > 0.0)) return fail("min_step_* must be positive");
  if (!(huber_m > 0.0 && point_sigma_m > 0.0 && max_residual_m > 0.0))
    return fail("huber_m, point_sigma_m and max_residual_m must be positive");
  if (!(prior_sigma_m > 0.0 && prior_sigma_rad > 0.0)) return fail("prior sigmas must be positive");
  if (!(max_correction_m > 0.0 && max_correction_rad > 0.0))
    return fail("max corrections must be positive");
  if (!(min_inlier_share >= 0.0 && min_inlier_share <= 1.0))
    return fail("min_inlier_share must be in [0, 1]");
  return true;
}

Status AlignScansToNeighbours(const LogSource& log, const ScanAlignmentOptions& options,
                              Trajectory* trajectory, ScanAlignmentStats* stats) {
  const Stopwatch stopwatch;
  ScanAlignmentStats counts;
  const int n = std::min(log.counts().front_scans, static_cast<int>(trajectory->size()));
  if (n == 0 || !options.enabled) return Status::Ok();
  const int k = options.window_scans;
  LineCells cells;
  std::vector<Pose2> aligned(n);
  // The end points of the scans a step needs, [i - k - 1, i + k], at index j % size.
  std::vector<std::vector<Eigen::Vector2d>> window(2 * k + 2);
  const auto points_of = [&window](int j) -> std::vector<Eigen::Vector2d>& {
    return window[j % window.size()];
  };
  // Adds (+1) or removes (-1) end points at a pose, or scan j's at its current pose.
  const auto add_points = [&cells](const std::vector<Eigen::Vector2d>& robot_points,
                                   const Pose2& pose, double weight) {
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);  // once, not per point
    for (const Eigen::Vector2d& p : robot_points)
      cells.Add(Eigen::Vector2d(pose.x + c * p.x() - s * p.y(), pose.y + s * p.x() + c * p.y()),
                weight);
  };
  const auto add = [&](int j, double weight) {
    add_points(points_of(j), (*trajectory)[j].pose, weight);
  };
  // Scan i against its neighbours at their placed poses (the window [i - k, i + k]
  // without i itself), once scan i + k is in; the corrections wait for the pass's end.
  const auto step = [&](int i) {
    if (i > 0 && i + k < n) add(i + k, 1.0);
    if (i - k - 1 >= 0) add(i - k - 1, -1.0);
    // A scan is not matched against itself.
    const Pose2& pose = (*trajectory)[i].pose;
    const std::vector<Eigen::Vector2d>& own_points = points_of(i);
    add_points(own_points, pose, -1.0);
    const LineMatch match = MatchToLines(own_points, cells, pose, options);
    add_points(own_points, pose, 1.0);
    const Pose2 delta = pose.Inverse() * match.pose;
    const bool ok = match.converged && delta.Norm() < options.max_correction_m &&
                    std::abs(delta.yaw) < options.max_correction_rad &&
                    match.inlier_share >= options.min_inlier_share;
    aligned[i] = ok ? match.pose : pose;
    ++(ok ? counts.aligned : counts.rejected);
  };
  for (int pass = 0; pass < options.passes; ++pass) {
    cells.Reset(options.cell_m, SideLog2(*trajectory, n, options));
    int next = 0;  // the next scan to match
    const Status status = ForEachScan(log, [&](int j, const LaserScan& scan) {
      if (j >= n) return false;
      EndPoints(scan, options.max_range_m, &points_of(j));
      if (j <= k) add(j, 1.0);
      if (j - k >= 0) step(next++);
      return true;
    });
    if (!status.ok()) return status;
    while (next < n) step(next++);
    for (int i = 0; i < n; ++i) (*trajectory)[i].pose = aligned[i];
  }
  counts.seconds = stopwatch.ElapsedSeconds();
  if (stats != nullptr) *stats = counts;
  return Status::Ok();
}

}  // namespace hslam::backend
