#include "backend/point_line_icp.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace hslam::backend {

bool PointLineIcpOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (!(max_range_m > 0.0 && normal_span_m > 0.0 && walls.gap_m > 0.0 && walls.gap_beams >= 0.0 &&
        walls.max_gap_m > 0.0))
    return fail("max_range_m, normal_span_m, the wall gaps must be > 0, gap_beams >= 0");
  if (!(max_line_ratio > 0.0 && max_line_ratio < 1.0)) return fail("max_line_ratio in (0, 1)");
  if (!(hash_cell_m > 0.0)) return fail("hash_cell_m must be > 0");
  if (!(min_distance_m > 0.0 && max_distance_m >= min_distance_m))
    return fail("0 < min_distance_m <= max_distance_m");
  if (!(max_normal_angle_rad > 0.0 && huber_m > 0.0 && min_sigma_m > 0.0))
    return fail("max_normal_angle_rad, huber_m and min_sigma_m must be > 0");
  if (!(max_iterations >= 1 && min_step_m > 0.0 && min_step_rad > 0.0))
    return fail("max_iterations >= 1, min steps > 0");
  return true;
}

PointLineIcp::PointLineIcp(const PointLineIcpOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "PointLineIcp: invalid options: %s\n", why.c_str());
    std::abort();
  }
}

void PointLineIcp::Extract(const LaserScan& scan, const Pose2& T_frame_robot,
                           OrientedPoints* out) const {
  out->clear();
  const Pose2 T_frame_laser = T_frame_robot * scan.T_robot_laser;
  // The hits in scan order, with the range, each segment broken at a gap.
  struct Hit {
    Eigen::Vector2d p;
    double range;
    int segment;
  };
  std::vector<Hit> hits;
  hits.reserve(scan.size());
  int segment = 0;
  bool previous_hit = false;
  const double step = std::abs(scan.angle_increment_rad);
  for (int i = 0; i < scan.size(); ++i) {
    if (!scan.IsHit(i) || scan.ranges_m[i] > options_.max_range_m) {
      previous_hit = false;
      continue;
    }
    const double r = scan.ranges_m[i], b = scan.Bearing(i);
    const Eigen::Vector2d p = T_frame_laser * Eigen::Vector2d(r * std::cos(b), r * std::sin(b));
    if (previous_hit) {
      const Hit& last = hits.back();
      if ((p - last.p).norm() > options_.walls.Limit(std::min(r, last.range), step)) ++segment;
    } else {
      ++segment;
    }
    hits.push_back({p, r, segment});
    previous_hit = true;
  }
  const int n = static_cast<int>(hits.size());
  out->points.reserve(n);
  out->normals.reserve(n);
  for (int i = 0; i < n; ++i) {
    // The neighbours of one segment within normal_span_m, at least one a side.
    Eigen::Vector2d mean = hits[i].p;
    int count = 1;
    int lo = i, hi = i;
    while (lo - 1 >= 0 && hits[lo - 1].segment == hits[i].segment &&
           ((hits[lo - 1].p - hits[i].p).norm() <= options_.normal_span_m || lo == i))
      mean += hits[--lo].p, ++count;
    while (hi + 1 < n && hits[hi + 1].segment == hits[i].segment &&
           ((hits[hi + 1].p - hits[i].p).norm() <= options_.normal_span_m || hi == i))
      mean += hits[++hi].p, ++count;
    Eigen::Vector2d normal = Eigen::Vector2d::Zero();
    if (count >= 3) {
      mean /= count;
      Eigen::Matrix2d scatter = Eigen::Matrix2d::Zero();
      for (int j = lo; j <= hi; ++j) {
        const Eigen::Vector2d d = hits[j].p - mean;
        scatter += d * d.transpose();
      }
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eigen(scatter);
      if (eigen.eigenvalues()(0) <= options_.max_line_ratio * eigen.eigenvalues()(1))
        normal = eigen.eigenvectors().col(0).normalized();
    }
    out->points.push_back(hits[i].p);
    out->normals.push_back(normal);
  }
}

void PointLineIcp::ClearReference() {
  points_.clear();
  normals_.clear();
  width_ = height_ = 0;
}

void PointLineIcp::AddReference(const OrientedPoints& points, const Pose2& T_reference_points) {
  const double c = std::cos(T_reference_points.yaw), s = std::sin(T_reference_points.yaw);
  for (int i = 0; i < points.size(); ++i) {
    const Eigen::Vector2d& n = points.normals[i];
    if (n.isZero()) continue;
    const Eigen::Vector2d& p = points.points[i];
    points_.emplace_back(c * p.x() - s * p.y() + T_reference_points.x,
                         s * p.x() + c * p.y() + T_reference_points.y);
    normals_.emplace_back(c * n.x() - s * n.y(), s * n.x() + c * n.y());
  }
}

void PointLineIcp::BuildIndex() {
  width_ = height_ = 0;
  if (points_.empty()) return;
  const double inv = 1.0 / options_.hash_cell_m;
  double lo_x = points_[0].x(), lo_y = points_[0].y(), hi_x = lo_x, hi_y = lo_y;
  for (const Eigen::Vector2d& p : points_) {
    lo_x = std::min(lo_x, p.x());
    lo_y = std::min(lo_y, p.y());
    hi_x = std::max(hi_x, p.x());
    hi_y = std::max(hi_y, p.y());
  }
  min_x_ = static_cast<int>(std::floor(lo_x * inv));
  min_y_ = static_cast<int>(std::floor(lo_y * inv));
  width_ = static_cast<int>(std::floor(hi_x * inv)) - min_x_ + 1;
  height_ = static_cast<int>(std::floor(hi_y * inv)) - min_y_ + 1;
  // Counting sort of the points by cell.
  start_.assign(static_cast<std::size_t>(width_) * height_ + 1, 0);
  cell_of_.resize(points_.size());
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const int cx = static_cast<int>(std::floor(points_[i].x() * inv)) - min_x_;
    const int cy = static_cast<int>(std::floor(points_[i].y() * inv)) - min_y_;
    cell_of_[i] = cy * width_ + cx;
    ++start_[cell_of_[i] + 1];
  }
  for (std::size_t c = 1; c < start_.size(); ++c) start_[c] += start_[c - 1];
  order_.resize(points_.size());
  std::vector<int>& fill = cell_of_;  // reused: each point's slot, then discarded
  std::vector<int> next(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < points_.size(); ++i) order_[next[fill[i]]++] = static_cast<int>(i);
}

int PointLineIcp::Nearest(const Eigen::Vector2d& p, const Eigen::Vector2d& normal,
                          double max_distance) const {
  if (width_ == 0) return -1;
  const double cos_limit = std::cos(options_.max_normal_angle_rad);
  const double inv = 1.0 / options_.hash_cell_m;
  const int x0 = std::max(0, static_cast<int>(std::floor((p.x() - max_distance) * inv)) - min_x_);
  const int x1 =
      std::min(width_ - 1, static_cast<int>(std::floor((p.x() + max_distance) * inv)) - min_x_);
  const int y0 = std::max(0, static_cast<int>(std::floor((p.y() - max_distance) * inv)) - min_y_);
  const int y1 =
      std::min(height_ - 1, static_cast<int>(std::floor((p.y() + max_distance) * inv)) - min_y_);
  int best = -1;
  double best_d2 = max_distance * max_distance;
  for (int y = y0; y <= y1; ++y) {
    for (int x = x0; x <= x1; ++x) {
      const int cell = y * width_ + x;
      for (int k = start_[cell]; k < start_[cell + 1]; ++k) {
        const int j = order_[k];
        const double d2 = (points_[j] - p).squaredNorm();
        if (d2 >= best_d2) continue;
        if (std::abs(normals_[j].dot(normal)) < cos_limit) continue;
        best_d2 = d2;
        best = j;
      }
    }
  }
  return best;
}

PointLineIcpResult PointLineIcp::Align(const OrientedPoints& scan, const Pose2& initial,
                                       const Pose2& prior,
                                       const Eigen::Matrix3d& prior_information) const {
  PointLineIcpResult result;
  result.pose = initial;
  if (scan.size() == 0 || points_.empty()) return result;
  const bool has_prior = prior_information.trace() > 0.0;
  Pose2 pose = initial;
  Eigen::Matrix3d H_points = Eigen::Matrix3d::Zero();
  int used = 0;
  double sum_w_r2 = 0.0, sum_w = 0.0;
  for (int iteration = 0; iteration < options_.max_iterations; ++iteration) {
    // The correspondence radius shrinks from max to min over the first iterations.
    const double f = std::min(1.0, iteration / 5.0);
    const double radius =
        options_.max_distance_m + f * (options_.min_distance_m - options_.max_distance_m);
    const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    Eigen::Vector3d g = Eigen::Vector3d::Zero();
    used = 0;
    sum_w_r2 = sum_w = 0.0;
    for (int i = 0; i < scan.size(); ++i) {
      if (scan.normals[i].isZero()) continue;
      const Eigen::Vector2d& p = scan.points[i];
      const Eigen::Vector2d q(c * p.x() - s * p.y() + pose.x, s * p.x() + c * p.y() + pose.y);
      const Eigen::Vector2d n_scan(c * scan.normals[i].x() - s * scan.normals[i].y(),
                                   s * scan.normals[i].x() + c * scan.normals[i].y());
      const int j = Nearest(q, n_scan, radius);
      if (j < 0) continue;
      const Eigen::Vector2d& n = normals_[j];
      const double r = n.dot(q - points_[j]);
      const Eigen::Vector3d J(n.x(), n.y(),
                              n.x() * (-s * p.x() - c * p.y()) + n.y() * (c * p.x() - s * p.y()));
      const double w = std::abs(r) <= options_.huber_m ? 1.0 : options_.huber_m / std::abs(r);
      H.noalias() += w * J * J.transpose();
      g.noalias() += w * r * J;
      sum_w_r2 += w * r * r;
      sum_w += w;
      ++used;
    }
    result.iterations = iteration + 1;
    if (used < 10) return result;
    const double sigma = std::max(options_.min_sigma_m, std::sqrt(sum_w_r2 / sum_w));
    const double inv_variance = 1.0 / (sigma * sigma);
    H_points = H * inv_variance;
    Eigen::Matrix3d system = H_points;
    Eigen::Vector3d gradient = g * inv_variance;
    if (has_prior) {
      const Eigen::Vector3d offset(pose.x - prior.x, pose.y - prior.y,
                                   WrapAngle(pose.yaw - prior.yaw));
      system += prior_information;
      gradient.noalias() += prior_information * offset;
    }
    system.diagonal().array() += 1e-9 * system.trace() + 1e-12;
    const Eigen::Vector3d delta = -system.ldlt().solve(gradient);
    if (!delta.allFinite()) return result;
    pose = Pose2(pose.x + delta.x(), pose.y + delta.y(), pose.yaw + delta.z());
    if (iteration >= 5 && delta.head<2>().norm() < options_.min_step_m &&
        std::abs(delta.z()) < options_.min_step_rad) {
      result.converged = true;
      break;
    }
  }
  result.pose = pose;
  result.information = H_points;
  result.correspondences = used;
  result.inlier_share = static_cast<double>(used) / scan.size();
  result.rms_m = sum_w > 0.0 ? std::sqrt(sum_w_r2 / sum_w) : 0.0;
  return result;
}

PointLineFit PointLineIcp::Evaluate(const OrientedPoints& scan, const Pose2& pose) const {
  PointLineFit fit;
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  int oriented = 0;
  double sum_r2 = 0.0;
  for (int i = 0; i < scan.size(); ++i) {
    if (scan.normals[i].isZero()) continue;
    ++oriented;
    const Eigen::Vector2d& p = scan.points[i];
    const Eigen::Vector2d q(c * p.x() - s * p.y() + pose.x, s * p.x() + c * p.y() + pose.y);
    const Eigen::Vector2d n_scan(c * scan.normals[i].x() - s * scan.normals[i].y(),
                                 s * scan.normals[i].x() + c * scan.normals[i].y());
    const int j = Nearest(q, n_scan, options_.min_distance_m);
    if (j < 0) continue;
    const double r = normals_[j].dot(q - points_[j]);
    sum_r2 += r * r;
    fit.fit_share += std::max(0.0, 1.0 - (r * r) / (options_.huber_m * options_.huber_m));
    ++fit.correspondences;
  }
  fit.fit_share = oriented > 0 ? fit.fit_share / oriented : 0.0;
  fit.inlier_share = oriented > 0 ? static_cast<double>(fit.correspondences) / oriented : 0.0;
  fit.rms_m = fit.correspondences > 0 ? std::sqrt(sum_r2 / fit.correspondences) : 0.0;
  return fit;
}

}  // namespace hslam::backend
