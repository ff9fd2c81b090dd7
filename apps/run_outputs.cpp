#include "apps/run_outputs.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <numeric>

#include "apps/commands.h"
#include "apps/html_report.h"
#include "core/file_io.h"
#include "core/json_writer.h"
#include "mapping/map_image.h"
#include "mapping/map_io.h"

namespace hslam::apps {
namespace {

std::string FormatReport(const RunReport& report, const mapping::MapImage& map,
                         double peak_memory_mib) {
  JsonWriter json;
  json.BeginObject();
  ReportHeader header;
  header.log_path = report.log_path;
  header.method = report.method;
  header.motion = report.motion;
  header.seed = report.seed;
  header.config_path = report.config_path;
  header.config_overrides = report.config_overrides;
  WriteReportHeader(header, &json);
  json.Key("partial").Value(report.partial);
  json.Key("scans_read").Value(report.scans_read);
  json.Key("scans_processed").Value(report.scans_processed);
  json.Key("skipped_lines").Value(report.skipped_lines);
  json.Key("odometry_jumps").Value(report.odometry_jumps);
  json.Key("reordered_messages").Value(report.reordered_messages);
  json.Key("log_duration_s").Value(report.log_duration_s);
  WriteRunTimes(report.wall_time_s, report.log_duration_s, report.per_scan, &json);
  json.Key("peak_memory_mib").Value(peak_memory_mib);
  json.Key("particles").Value(report.particles);
  json.Key("keyframes").Value(report.keyframes);
  json.Key("loop_closures").BeginObject();
  json.Key("accepted").Value(report.loop_closures_accepted);
  json.Key("rejected").Value(report.loop_closures_rejected);
  json.EndObject();
  json.Key("resamplings").Value(report.resamplings);
  if (!report.map_mode.empty()) json.Key("map_mode").Value(report.map_mode);
  if (!report.measurement.empty()) json.Key("measurement").Value(report.measurement);
  if (report.effective_sample_size.count > 0) {
    const ValueSummary& neff = report.effective_sample_size;
    json.Key("effective_sample_size").BeginObject();
    json.Key("updates").Value(neff.count);
    json.Key("mean").Value(neff.mean);
    json.Key("median").Value(neff.median);
    json.Key("min").Value(neff.min);
    json.Key("max").Value(neff.max);
    json.EndObject();
  }
  json.Key("method_counters").BeginObject();
  for (const auto& [name, value] : report.method_counters) json.Key(name).Value(value);
  json.EndObject();
  json.Key("map").BeginObject();
  json.Key("width_px").Value(map.image.cols);
  json.Key("height_px").Value(map.image.rows);
  json.Key("resolution_m").Value(map.resolution_m);
  json.Key("origin").BeginArray().Value(map.origin.x).Value(map.origin.y).Value(map.origin.yaw);
  json.EndArray();
  json.EndObject();
  json.EndObject();
  return json.str();
}

// printf-style formatting of up to three numbers.
std::string Printf(const char* format, double a, double b = 0.0, double c = 0.0) {
  char text[128];
  std::snprintf(text, sizeof(text), format, a, b, c);
  return text;
}

// The page a person opens first (report.html): the headline numbers of report.json, the
// method's counters and map.png, in one self-contained file.
HtmlReport RunPage(const RunReport& report, double peak_memory_mib, const std::string& map_png) {
  HtmlReport page;
  const std::string log_name = std::filesystem::path(report.log_path).filename().string();
  page.title = "hslam " + report.method + ": " + log_name;
  page.subtitle = report.log_path;
  const auto fact = [&page](const std::string& label, const std::string& value) {
    page.facts.emplace_back(label, value);
  };
  fact("method", report.method + (report.motion.empty() ? "" : ", motion " + report.motion));
  fact("scans", std::to_string(report.scans_processed) + " of " +
                    std::to_string(report.scans_read) + " processed");
  fact("log duration", Printf("%.1f s", report.log_duration_s));
  fact("wall time", Printf("%.2f s", report.wall_time_s) +
                        (report.wall_time_s > 0 ? Printf(" (%.1f× real time)",
                                                         report.log_duration_s / report.wall_time_s)
                                                : ""));
  fact("ms per scan", Printf("mean %.3f, median %.3f, max %.2f", report.per_scan.mean_ms,
                             report.per_scan.median_ms, report.per_scan.max_ms));
  fact("peak memory", Printf("%.1f MiB", peak_memory_mib));
  if (report.particles > 0) {
    fact("particles", std::to_string(report.particles) +
                          (report.map_mode.empty() ? "" : ", map " + report.map_mode) +
                          (report.measurement.empty() ? "" : ", " + report.measurement));
    fact("resamplings", std::to_string(report.resamplings));
  }
  fact("keyframes", std::to_string(report.keyframes));
  fact("loop closures", std::to_string(report.loop_closures_accepted) + " accepted, " +
                            std::to_string(report.loop_closures_rejected) + " rejected");
  fact("partial", report.partial ? "yes (interrupted)" : "no");
  if (report.particles > 0) fact("seed", std::to_string(report.seed));
  if (!report.config_path.empty() || !report.config_overrides.empty()) {
    std::string config = report.config_path.empty() ? "defaults" : report.config_path;
    for (const std::string& assignment : report.config_overrides) config += ", " + assignment;
    fact("configuration", config);
  }
  if (!report.method_counters.empty()) {
    HtmlReport::Table counters{report.method + " counters", {{"counter", "value"}}};
    for (const auto& [name, value] : report.method_counters)
      counters.rows.push_back({name, Printf("%g", value)});
    page.tables.push_back(std::move(counters));
  }
  page.images.push_back({"map.png: the occupancy grid and the trajectory", map_png});
  return page;
}

}  // namespace

ValueSummary SummarizeValues(std::vector<double> values) {
  ValueSummary summary;
  if (values.empty()) return summary;
  summary.count = static_cast<int>(values.size());
  summary.mean = std::accumulate(values.begin(), values.end(), 0.0) / summary.count;
  const auto [min_it, max_it] = std::minmax_element(values.begin(), values.end());
  summary.min = *min_it;
  summary.max = *max_it;
  std::nth_element(values.begin(), values.begin() + summary.count / 2, values.end());
  summary.median = values[summary.count / 2];
  return summary;
}

std::vector<std::string> RunOutputNames() {
  return {"trajectory.tum", "map.pgm",     "map.yaml",  "map.png",
          "report.json",    "report.html", "graph.g2o", "keyframes.tum"};
}

Status WriteRunOutputs(const std::string& dir, const Trajectory& trajectory,
                       const mapping::OccupancyGrid& grid, const RunReport& report) {
  Status status = EnsureDirectory(dir);
  if (!status.ok()) return status;
  status = WriteTumTrajectory(dir + "/trajectory.tum", trajectory);
  if (!status.ok()) return status;

  mapping::MapExportOptions export_options;
  export_options.margin_cells = 10;
  const mapping::MapImage map = grid.ToMapImage(export_options);
  status = mapping::WriteMapFiles(dir + "/map.yaml", map);
  if (!status.ok()) return status;

  mapping::TrajectoryOverlay overlay;
  overlay.label = report.method;
  overlay.colour_bgr = mapping::TrajectoryColour(0);
  overlay.poses.reserve(trajectory.size());
  for (const StampedPose& stamped : trajectory) overlay.poses.push_back(stamped.pose);
  mapping::MapPngOptions png_options;
  png_options.scale = map.image.cols < 600 ? 2 : 1;
  status = mapping::WriteMapPng(dir + "/map.png", map, {overlay}, png_options);
  if (!status.ok()) return status;

  const double peak_memory_mib = PeakRssMiB();
  status =
      WriteHtmlReport(dir + "/report.html", RunPage(report, peak_memory_mib, dir + "/map.png"));
  if (!status.ok()) return status;
  return WriteFileAtomically(dir + "/report.json", FormatReport(report, map, peak_memory_mib));
}

}  // namespace hslam::apps
