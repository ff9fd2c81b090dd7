// The relation-based SLAM metric of R. Kümmerle, B. Steder, C. Dornhege, M. Ruhnke,
// G. Grisetti, C. Stachniss and A. Kleiner, "On measuring the accuracy of SLAM algorithms",
// Autonomous Robots 27(4):387–407, 2009. For each reference relation δ*_ij the error is
// δ_ij ⊖ δ*_ij with δ_ij = P_i⁻¹·P_j taken from the evaluated trajectory (their ε(δ)); as
// in their tables, its translational and rotational parts are reported separately, as
// absolute and as squared values.
#include "evaluation/relations.h"

#include <cmath>
#include <limits>
#include <memory>

#include "core/numeric_table_reader.h"
#include "evaluation/trajectory_metrics.h"

namespace hslam::evaluation {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDegPerRad = 180.0 / M_PI;

// Per-relation errors, kept so the statistics are two-pass (a one-pass variance loses
// digits on the squared errors of a bad trajectory).
struct ErrorSamples {
  std::vector<double> translation_m;
  std::vector<double> rotation_deg;

  void Add(double translation_error_m, double rotation_error_deg) {
    translation_m.push_back(translation_error_m);
    rotation_deg.push_back(rotation_error_deg);
  }
};

MeanStd ComputeMeanStd(const std::vector<double>& values) {
  MeanStd result{kNaN, kNaN};
  const size_t n = values.size();
  if (n == 0) return result;
  double sum = 0.0;
  for (const double v : values) sum += v;
  result.mean = sum / static_cast<double>(n);
  if (n < 2) return result;
  double sum_sq_diff = 0.0;
  for (const double v : values) sum_sq_diff += (v - result.mean) * (v - result.mean);
  // Sample deviation (n − 1), as Hess et al. 2016 computed the numbers we compare with.
  result.std = std::sqrt(sum_sq_diff / static_cast<double>(n - 1));
  return result;
}

std::vector<double> Squared(const std::vector<double>& values) {
  std::vector<double> squared;
  squared.reserve(values.size());
  for (const double v : values) squared.push_back(v * v);
  return squared;
}

RelationErrorStatistics Summarize(const ErrorSamples& samples) {
  RelationErrorStatistics stats;
  stats.count = static_cast<int>(samples.translation_m.size());
  stats.translation_m = ComputeMeanStd(samples.translation_m);
  stats.rotation_deg = ComputeMeanStd(samples.rotation_deg);
  stats.translation_sq_m2 = ComputeMeanStd(Squared(samples.translation_m));
  stats.rotation_sq_deg2 = ComputeMeanStd(Squared(samples.rotation_deg));
  return stats;
}

}  // namespace

Status ReadRelations(const std::string& path, std::vector<Relation>* relations) {
  relations->clear();
  return ReadNumericTable(path, 8, "t1 t2 x y z roll pitch yaw", "relations",
                          [&](const double* v, const std::string&) {
                            relations->push_back({v[0], v[1], Pose2(v[2], v[3], v[7])});
                            return Status::Ok();
                          });
}

bool RelationMetricOptions::IsValid(std::string* why) const {
  if (!(max_time_difference_s >= 0.0) || !std::isfinite(max_time_difference_s)) {
    *why = "max_time_difference_s must be finite and >= 0";
    return false;
  }
  if (!(local_max_span_s >= 0.0)) {
    *why = "local_max_span_s must be >= 0";
    return false;
  }
  return true;
}

RelationMetricResult EvaluateRelations(const Trajectory& trajectory,
                                       const std::vector<Relation>& relations,
                                       const RelationMetricOptions& options) {
  const TimeSortedTrajectory poses(trajectory);
  RelationMetricResult result;
  result.relations = static_cast<int>(relations.size());
  ErrorSamples all;
  ErrorSamples local;
  for (const Relation& relation : relations) {
    const StampedPose* p1 = poses.Nearest(relation.t1_s, options.max_time_difference_s);
    const StampedPose* p2 = poses.Nearest(relation.t2_s, options.max_time_difference_s);
    if (p1 == nullptr || p2 == nullptr) {
      ++result.unmatched;
      continue;
    }
    // δ = P1⁻¹·P2. |δ.xy − r.xy| is the norm of the translation of r⁻¹·δ (rotating a
    // vector keeps its norm), so this is the translational part of δ ⊖ δ* of Kümmerle et al.
    const Pose2 delta = Between(p1->pose, p2->pose);
    const double translation_error_m =
        std::hypot(delta.x - relation.T_1_2.x, delta.y - relation.T_1_2.y);
    const double rotation_error_deg =
        std::abs(WrapAngle(delta.yaw - relation.T_1_2.yaw)) * kDegPerRad;
    all.Add(translation_error_m, rotation_error_deg);
    if (std::abs(relation.t2_s - relation.t1_s) <= options.local_max_span_s) {
      local.Add(translation_error_m, rotation_error_deg);
    }
  }
  result.all = Summarize(all);
  result.local = Summarize(local);
  return result;
}

}  // namespace hslam::evaluation
