// hslam evaluate: scores a trajectory against relations (Kümmerle et al. 2009) or against a
// ground-truth trajectory (ATE and RPE), printing a short table or one JSON document.
#include <cstdarg>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "apps/commands.h"
#include "core/json_writer.h"
#include "core/trajectory_io.h"
#include "evaluation/metrics_json.h"
#include "evaluation/relations.h"
#include "evaluation/trajectory_metrics.h"

namespace hslam::apps {
namespace {

using evaluation::AteResult;
using evaluation::ErrorSummary;
using evaluation::MeanStd;
using evaluation::RelationErrorStatistics;
using evaluation::RelationMetricOptions;
using evaluation::RelationMetricResult;
using evaluation::RpeResult;
using evaluation::TrajectoryMetricOptions;

constexpr const char* kPrefix = "hslam evaluate: ";

std::string Format(const char* format, ...) __attribute__((format(printf, 1, 2)));
std::string Format(const char* format, ...) {
  char text[512];
  va_list args;
  va_start(args, format);
  std::vsnprintf(text, sizeof(text), format, args);
  va_end(args);
  return text;
}

void PrintRelationStatistics(const std::string& label, const RelationErrorStatistics& stats) {
  std::cout << Format("%-16s trans %.4f ± %.4f m   rot %.3f ± %.3f deg   (%d relations)\n",
                      label.c_str(), stats.translation_m.mean, stats.translation_m.std,
                      stats.rotation_deg.mean, stats.rotation_deg.std, stats.count);
  std::cout << Format("%-16s squared: trans %.6g ± %.6g m^2   rot %.6g ± %.6g deg^2\n", "",
                      stats.translation_sq_m2.mean, stats.translation_sq_m2.std,
                      stats.rotation_sq_deg2.mean, stats.rotation_sq_deg2.std);
}

int EvaluateRelationsFile(const std::string& trajectory_path, const Trajectory& trajectory,
                          const std::string& relations_path, bool as_json, bool allow_partial) {
  std::vector<evaluation::Relation> relations;
  const Status status = evaluation::ReadRelations(relations_path, &relations);
  if (!status.ok()) return ExitCodeFor(status);
  const RelationMetricOptions options;
  const RelationMetricResult result = evaluation::EvaluateRelations(trajectory, relations, options);
  if (result.all.count == 0) {
    return ExitCodeFor(Status::InvalidInput(
        Format("%s%s: matches none of the %d relations of %s (no pose within %g s of t1 and t2)",
               kPrefix, trajectory_path.c_str(), result.relations, relations_path.c_str(),
               options.max_time_difference_s)));
  }
  if (2 * result.all.count < result.relations && !allow_partial) {
    // A run that covers a small part of the log (an interrupted one, a slice) would be
    // scored on its easiest part: say so, unless asked for.
    return ExitCodeFor(Status::InvalidInput(
        Format("%s%s: matches only %d of the %d relations of %s; score it anyway with "
               "--allow-partial",
               kPrefix, trajectory_path.c_str(), result.all.count, result.relations,
               relations_path.c_str())));
  }
  if (as_json) {
    JsonWriter json;
    json.BeginObject();
    json.Key("trajectory").Value(trajectory_path);
    json.Key("relations_file").Value(relations_path);
    json.Key("max_time_difference_s").Value(options.max_time_difference_s);
    json.Key("relations").BeginObject();
    json.Key("total").Value(result.relations);
    json.Key("used").Value(result.all.count);
    json.Key("unmatched").Value(result.unmatched);
    json.EndObject();
    json.Key("all").BeginObject();
    evaluation::WriteRelationStatistics(result.all, &json);
    json.EndObject();
    json.Key("local").BeginObject();
    json.Key("max_span_s").Value(options.local_max_span_s);
    evaluation::WriteRelationStatistics(result.local, &json);
    json.EndObject();
    json.EndObject();
    std::cout << json.str();
    return 0;
  }
  std::cout << Format("relations: %d used, %d unmatched\n", result.all.count, result.unmatched);
  PrintRelationStatistics("all:", result.all);
  PrintRelationStatistics(Format("local (<= %g s):", options.local_max_span_s), result.local);
  return 0;
}

void PrintSummary(const std::string& label, const ErrorSummary& summary, const char* unit) {
  std::cout << Format("%-22s rmse %.4f  mean %.4f  median %.4f  max %.4f %s\n", label.c_str(),
                      summary.rmse, summary.mean, summary.median, summary.max, unit);
}

int EvaluateGroundTruth(const std::string& trajectory_path, const Trajectory& trajectory,
                        const std::string& groundtruth_path, bool as_json) {
  Trajectory groundtruth;
  const Status status = ReadTumTrajectory(groundtruth_path, &groundtruth);
  if (!status.ok()) return ExitCodeFor(status);
  const TrajectoryMetricOptions options;
  const AteResult ate = evaluation::ComputeAte(trajectory, groundtruth, options);
  const RpeResult rpe = evaluation::ComputeRpe(trajectory, groundtruth, options);
  const int matched = ate.estimated_poses - ate.unmatched;
  if (matched < 2) {
    return ExitCodeFor(Status::InvalidInput(
        Format("%s%s: only %d of %d poses have a pose of %s within %g s (need 2)", kPrefix,
               trajectory_path.c_str(), matched, ate.estimated_poses, groundtruth_path.c_str(),
               options.max_time_difference_s)));
  }
  if (as_json) {
    JsonWriter json;
    json.BeginObject();
    json.Key("trajectory").Value(trajectory_path);
    json.Key("groundtruth").Value(groundtruth_path);
    json.Key("max_time_difference_s").Value(options.max_time_difference_s);
    json.Key("poses").BeginObject();
    json.Key("total").Value(ate.estimated_poses);
    json.Key("matched").Value(matched);
    json.Key("unmatched").Value(ate.unmatched);
    json.EndObject();
    json.Key("ate").BeginObject();
    json.Key("alignment").BeginObject();
    json.Key("x_m").Value(ate.T_groundtruth_estimate.x);
    json.Key("y_m").Value(ate.T_groundtruth_estimate.y);
    json.Key("yaw_rad").Value(ate.T_groundtruth_estimate.yaw);
    json.EndObject();
    evaluation::WriteErrorSummary("position_m", ate.position_error_m, &json);
    evaluation::WriteErrorSummary("heading_deg", ate.heading_error_deg, &json);
    json.EndObject();
    json.Key("rpe").BeginObject();
    json.Key("delta_m").Value(options.rpe_delta_m);
    evaluation::WriteErrorSummary("translation_m", rpe.translation_error_m, &json);
    evaluation::WriteErrorSummary("rotation_deg", rpe.rotation_error_deg, &json);
    json.EndObject();
    json.EndObject();
    std::cout << json.str();
    return 0;
  }
  std::cout << Format("groundtruth: %d poses matched, %d unmatched\n", matched, ate.unmatched);
  PrintSummary("ATE position:", ate.position_error_m, "m");
  PrintSummary("ATE heading:", ate.heading_error_deg, "deg");
  PrintSummary(Format("RPE (%g m) trans:", options.rpe_delta_m), rpe.translation_error_m, "m");
  PrintSummary(Format("RPE (%g m) rot:", options.rpe_delta_m), rpe.rotation_error_deg, "deg");
  std::cout << Format("RPE pairs: %d\n", rpe.translation_error_m.count);
  return 0;
}

}  // namespace

int RunEvaluateCommand(int argc, char** argv) {
  ArgumentParser parser("evaluate",
                        "Scores a trajectory (TUM) with the relation metric of Kümmerle et al. "
                        "2009, or with ATE/RPE against a ground-truth trajectory.");
  parser.AddOption("--trajectory", "T.tum", "the trajectory to score (TUM format)", std::nullopt,
                   /*required=*/true);
  parser.AddOption("--relations", "R", "relations file (t1 t2 x y z roll pitch yaw per line)");
  parser.AddOption("--groundtruth", "G.tum", "ground-truth trajectory (TUM format)");
  parser.AddFlag("--json", "print one JSON document instead of the table");
  parser.AddFlag("--allow-partial",
                 "score a trajectory that matches under half of the relations (refused otherwise)");
  const int exit_code = ParseOrExit(parser, argc, argv);
  if (exit_code >= 0) return exit_code;
  if (parser.Has("--relations") == parser.Has("--groundtruth")) {
    return ExitCodeFor(Status::InvalidInput(std::string(kPrefix) +
                                            "give exactly one of --relations or --groundtruth"));
  }
  const std::string trajectory_path = parser.Get("--trajectory");
  Trajectory trajectory;
  const Status status = ReadTumTrajectory(trajectory_path, &trajectory);
  if (!status.ok()) return ExitCodeFor(status);
  const bool as_json = parser.Has("--json");
  if (parser.Has("--relations")) {
    return EvaluateRelationsFile(trajectory_path, trajectory, parser.Get("--relations"), as_json,
                                 parser.Has("--allow-partial"));
  }
  return EvaluateGroundTruth(trajectory_path, trajectory, parser.Get("--groundtruth"), as_json);
}

}  // namespace hslam::apps
