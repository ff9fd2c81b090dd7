// hslam compare's table (markdown + JSON) and plots.
#include "apps/compare_outputs.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

#include "core/json_writer.h"
#include "evaluation/metrics_json.h"
#include "evaluation/plots.h"
#include "evaluation/trajectory_metrics.h"
#include "mapping/map_io.h"

namespace hslam::apps::compare {
namespace {

std::string Format(const char* format, double value) {
  if (!std::isfinite(value)) return "—";
  char text[64];
  std::snprintf(text, sizeof(text), format, value);
  return text;
}

// Four significant digits or so, without exponents: 0.01312, 0.2240, 1.871, 11.33, 142.7.
std::string Short(double value) {
  const double a = std::abs(value);
  return Format(a >= 100 ? "%.1f" : a >= 10 ? "%.2f" : a >= 1 ? "%.3f" : "%.4f", value);
}

std::string MeanStdCell(const evaluation::MeanStd& value) {
  return Short(value.mean) + " ± " + Short(value.std);
}

// Whether the run's report counts keyframes or loop closures (hybrid, refine).
bool HasBackEnd(const RunResult& run) {
  return run.keyframes + run.loop_closures_accepted + run.loop_closures_rejected > 0;
}

// The pose of `trajectory` nearest in time to `time_s` (any distance), or nullptr if empty.
const StampedPose* NearestPose(const Trajectory& trajectory, double time_s) {
  const StampedPose* best = nullptr;
  for (const StampedPose& p : trajectory)
    if (best == nullptr || std::abs(p.time_s - time_s) < std::abs(best->time_s - time_s)) best = &p;
  return best;
}

// Each trajectory moved rigidly so that its first pose lies on the reference's pose at that
// time: runs that start in different frames (laser-only methods start at the origin) share
// the reference map's frame and all start together.
evaluation::PlotTrajectory Anchored(const std::string& label, const cv::Scalar& colour,
                                    const Trajectory& trajectory, const Trajectory& reference) {
  evaluation::PlotTrajectory plot{label, colour, {}};
  if (trajectory.empty()) return plot;
  const StampedPose* first = &*std::min_element(
      trajectory.begin(), trajectory.end(),
      [](const StampedPose& a, const StampedPose& b) { return a.time_s < b.time_s; });
  const StampedPose* anchor = NearestPose(reference, first->time_s);
  const Pose2 T = anchor != nullptr ? anchor->pose * first->pose.Inverse() : Pose2();
  plot.poses.reserve(trajectory.size());
  for (const StampedPose& p : trajectory) plot.poses.push_back(T * p.pose);
  return plot;
}

}  // namespace

bool BetterReference(const RunResult& a, const RunResult& b) {
  const auto rank = [](const std::string& method) {
    if (method == "hybrid") return 0;
    if (method == "frontend") return 1;
    if (method == "psm") return 2;
    return method == "odometry" ? 4 : 3;
  };
  if (rank(a.spec.method) != rank(b.spec.method)) return rank(a.spec.method) < rank(b.spec.method);
  return a.primary_error < b.primary_error;
}

std::string TableJson(const std::string& log, const std::string& reference_key,
                      const std::string& reference, const std::vector<std::string>& settings,
                      const std::vector<RunResult>& runs, const std::string& map_from, int jobs,
                      bool partial) {
  const bool relations = reference_key == "relations";
  const evaluation::RelationMetricOptions relation_options;
  const evaluation::TrajectoryMetricOptions trajectory_options;
  JsonWriter json;
  json.BeginObject();
  json.Key("log").Value(log);
  json.Key("partial").Value(partial);
  json.Key(reference_key).Value(reference);
  json.Key("jobs").Value(jobs);
  json.Key("map_arguments").BeginArray();
  for (const std::string& argument : settings) json.Value(argument);
  json.EndArray();
  json.Key("map_from").Value(map_from);
  json.Key("runs").BeginArray();
  for (const RunResult& run : runs) {
    json.BeginObject();
    json.Key("name").Value(run.spec.name);
    json.Key("method").Value(run.spec.method);
    json.Key("motion").Value(run.motion.empty() ? run.spec.motion : run.motion);
    json.Key("run_dir").Value(run.spec.dir);
    json.Key("ok").Value(run.error.empty());
    json.Key("partial").Value(run.partial);
    if (!run.error.empty()) json.Key("error").Value(run.error);
    json.Key("process_wall_s").Value(run.process_wall_s);
    json.Key("wall_time_s").Value(run.wall_time_s);
    json.Key("ms_per_scan").BeginObject().Key("mean").Value(run.ms_mean);
    json.Key("median").Value(run.ms_median).Key("max").Value(run.ms_max).EndObject();
    json.Key("peak_memory_mib").Value(run.peak_mib);
    json.Key("scans_processed").Value(run.scans_processed);
    json.Key("keyframes").Value(run.keyframes);
    json.Key("loop_closures").BeginObject().Key("accepted").Value(run.loop_closures_accepted);
    json.Key("rejected").Value(run.loop_closures_rejected).EndObject();
    if (run.error.empty() && relations) {
      json.Key("relations").BeginObject().Key("total").Value(run.relations.relations);
      json.Key("used").Value(run.relations.all.count);
      json.Key("unmatched").Value(run.relations.unmatched).EndObject();
      json.Key("all").BeginObject();
      evaluation::WriteRelationStatistics(run.relations.all, &json);
      json.EndObject();
      json.Key("local").BeginObject().Key("max_span_s").Value(relation_options.local_max_span_s);
      evaluation::WriteRelationStatistics(run.relations.local, &json);
      json.EndObject();
    } else if (run.error.empty()) {
      json.Key("poses").BeginObject().Key("total").Value(run.ate.estimated_poses);
      json.Key("matched").Value(run.ate.estimated_poses - run.ate.unmatched);
      json.Key("unmatched").Value(run.ate.unmatched).EndObject();
      json.Key("ate").BeginObject();
      evaluation::WriteErrorSummary("position_m", run.ate.position_error_m, &json);
      evaluation::WriteErrorSummary("heading_deg", run.ate.heading_error_deg, &json);
      json.EndObject();
      json.Key("rpe").BeginObject().Key("delta_m").Value(trajectory_options.rpe_delta_m);
      evaluation::WriteErrorSummary("translation_m", run.rpe.translation_error_m, &json);
      evaluation::WriteErrorSummary("rotation_deg", run.rpe.rotation_error_deg, &json);
      json.EndObject();
    }
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
  return json.str();
}

std::string TableMarkdown(const std::string& log, const std::string& reference_key,
                          const std::string& reference, const std::vector<std::string>& settings,
                          const std::vector<RunResult>& runs, const std::string& map_from, int jobs,
                          bool partial) {
  const bool relations = reference_key == "relations";
  // The back end's columns, when a run has one.
  const bool back_end_columns = std::any_of(runs.begin(), runs.end(), HasBackEnd);
  std::string md = "# hslam compare\n\nLog `" + log + "`, " + reference_key + " `" + reference +
                   "`. " + std::to_string(jobs) +
                   " run(s) at a time: with more than one, times include contention.";
  if (!settings.empty()) {
    std::string joined;
    for (const std::string& argument : settings) joined += (joined.empty() ? "" : " ") + argument;
    md += " Every run: `" + joined + "`.";
  }
  md += "\n\n";
  if (partial)
    md +=
        "**Partial**: compare was interrupted. A run marked (partial) stopped before the end "
        "of the log; a run listed as not run or interrupted wrote nothing.\n\n";
  std::vector<std::string> header = {"method", "motion"};
  if (relations) {
    header.insert(header.end(), {"all: trans m", "all: rot deg", "local ≤ 5 s: trans m",
                                 "local: rot deg", "relations"});
  } else {
    header.insert(header.end(), {"ATE rmse m", "ATE max m", "ATE heading rmse deg",
                                 "RPE 1 m: trans rmse m", "RPE: rot rmse deg"});
  }
  header.insert(header.end(), {"wall s", "ms/scan", "peak MiB"});
  if (back_end_columns) header.insert(header.end(), {"keyframes", "loop closures acc/rej"});
  std::string rule;
  for (const std::string& column : header) {
    md += "| " + column + " ";
    rule += "|---";
  }
  md += "|\n" + rule + "|\n";
  std::string failures;
  for (const RunResult& run : runs) {
    std::vector<std::string> cells = {
        run.spec.name + (run.partial && run.error.empty() ? " (partial)" : ""),
        run.motion.empty() ? "—" : run.motion};
    if (!run.error.empty()) {
      cells.push_back("failed");
      cells.resize(header.size(), "—");
      failures += "- `" + run.spec.name + "`: " + run.error + "\n";
    } else {
      if (relations) {
        cells.push_back(MeanStdCell(run.relations.all.translation_m));
        cells.push_back(MeanStdCell(run.relations.all.rotation_deg));
        cells.push_back(MeanStdCell(run.relations.local.translation_m));
        cells.push_back(MeanStdCell(run.relations.local.rotation_deg));
        cells.push_back(std::to_string(run.relations.all.count) + " / " +
                        std::to_string(run.relations.relations));
      } else {
        cells.push_back(Short(run.ate.position_error_m.rmse));
        cells.push_back(Short(run.ate.position_error_m.max));
        cells.push_back(Short(run.ate.heading_error_deg.rmse));
        cells.push_back(Short(run.rpe.translation_error_m.rmse));
        cells.push_back(Short(run.rpe.rotation_error_deg.rmse));
      }
      cells.push_back(Format("%.2f", run.wall_time_s));
      cells.push_back(Format("%.3f", run.ms_mean));
      cells.push_back(Format("%.0f", run.peak_mib));
      if (back_end_columns && !HasBackEnd(run)) cells.insert(cells.end(), {"—", "—"});
      if (back_end_columns && HasBackEnd(run)) {
        cells.push_back(std::to_string(run.keyframes));
        cells.push_back(std::to_string(run.loop_closures_accepted) + " / " +
                        std::to_string(run.loop_closures_rejected));
      }
    }
    for (const std::string& cell : cells) md += "| " + cell + " ";
    md += "|\n";
  }
  if (!failures.empty()) md += "\nFailed runs:\n\n" + failures;
  if (!map_from.empty()) md += "\n`trajectories.png`: over the map of `" + map_from + "`.\n";
  return md;
}

Status WritePlots(const std::string& out, const std::string& log, const Trajectory* groundtruth,
                  const std::vector<evaluation::Relation>& relations,
                  const std::vector<RunResult>& runs, const RunResult* reference) {
  evaluation::PlotMap map;
  if (reference != nullptr) {
    mapping::MapImage image;
    if (mapping::ReadMapFiles(reference->spec.work_dir + "/map.yaml", &image).ok()) {
      map.image = image.image;
      map.resolution_m = image.resolution_m;
      map.origin = image.origin;
    }
  }
  const Trajectory empty;
  const Trajectory& frame = reference != nullptr ? reference->trajectory : empty;
  double start_time_s = std::numeric_limits<double>::infinity();
  for (const RunResult& run : runs)
    for (const StampedPose& p : run.trajectory) start_time_s = std::min(start_time_s, p.time_s);

  std::vector<evaluation::PlotTrajectory> trajectories;
  std::vector<evaluation::PlotSeries> series;
  if (groundtruth != nullptr)
    trajectories.push_back(Anchored("ground truth", cv::Scalar(60, 60, 60), *groundtruth, frame));
  const evaluation::TrajectoryMetricOptions trajectory_options;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunResult& run = runs[i];
    if (!run.error.empty()) continue;
    const cv::Scalar colour = evaluation::SeriesColour(static_cast<int>(i));
    trajectories.push_back(Anchored(run.spec.name, colour, run.trajectory, frame));
    if (groundtruth != nullptr) {
      series.push_back(
          {run.spec.name + "  (ATE rmse " + Short(run.ate.position_error_m.rmse) + " m)", colour,
           evaluation::PositionErrorsOverTime(run.trajectory, *groundtruth,
                                              run.ate.T_groundtruth_estimate, start_time_s,
                                              trajectory_options.max_time_difference_s)});
    } else {
      series.push_back(
          {run.spec.name + "  (mean " + Short(run.relations.all.translation_m.mean) + " m)", colour,
           evaluation::RelationErrorsOverTime(run.trajectory, relations, start_time_s)});
    }
  }
  // The log's file name and its folder's: "radish/intel.clf.bz2", "office/log.clf".
  const std::filesystem::path log_path(log);
  const std::string folder = log_path.parent_path().filename().string();
  const std::string log_name = (folder.empty() ? "" : folder + "/") + log_path.filename().string();
  evaluation::TrajectoryPlotOptions trajectory_plot;
  trajectory_plot.title = "Trajectories on " + log_name +
                          (map.image.empty() ? "" : ", over the map of " + reference->spec.name);
  Status status =
      evaluation::WritePng(out + "/trajectories.png",
                           evaluation::RenderTrajectoryPlot(trajectories, map, trajectory_plot));
  if (!status.ok()) return status;
  evaluation::SeriesPlotOptions error_plot;
  error_plot.x_label = groundtruth != nullptr ? "time since the first scan (s)"
                                              : "relation start t1, since the first scan (s)";
  if (groundtruth != nullptr) {
    error_plot.title = "ATE position error over time on " + log_name;
    error_plot.y_label = "position error after SE(2) alignment (m)";
    error_plot.connect_points = true;
  } else {
    error_plot.title = "Translational error per relation on " + log_name;
    error_plot.y_label = "translational error (m)";
  }
  return evaluation::WritePng(out + "/errors.png",
                              evaluation::RenderSeriesPlot(series, error_plot));
}

}  // namespace hslam::apps::compare
