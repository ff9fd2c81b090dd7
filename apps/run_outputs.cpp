#include "apps/run_outputs.h"

#include <algorithm>
#include <numeric>

#include "core/file_io.h"
#include "core/json_writer.h"
#include "mapping/map_image.h"
#include "mapping/map_io.h"

namespace hslam::apps {
namespace {

std::string FormatReport(const RunReport& report, const mapping::MapImage& map) {
  JsonWriter json;
  json.BeginObject();
  json.Key("hslam_version").Value("0.1.0");
  json.Key("log").Value(report.log_path);
  json.Key("method").Value(report.method);
  json.Key("motion").Value(report.motion);
  json.Key("seed").Value(static_cast<long long>(report.seed));
  if (!report.config_path.empty()) json.Key("config").Value(report.config_path);
  if (!report.config_overrides.empty()) {
    json.Key("config_overrides").BeginArray();
    for (const std::string& assignment : report.config_overrides) json.Value(assignment);
    json.EndArray();
  }
  json.Key("partial").Value(report.partial);
  json.Key("scans_read").Value(report.scans_read);
  json.Key("scans_processed").Value(report.scans_processed);
  json.Key("skipped_lines").Value(report.skipped_lines);
  json.Key("reordered_messages").Value(report.reordered_messages);
  json.Key("log_duration_s").Value(report.log_duration_s);
  json.Key("wall_time_s").Value(report.wall_time_s);
  json.Key("real_time_factor")
      .Value(report.wall_time_s > 0 ? report.log_duration_s / report.wall_time_s : 0.0);
  json.Key("ms_per_scan").BeginObject();
  json.Key("mean").Value(report.per_scan.mean_ms);
  json.Key("median").Value(report.per_scan.median_ms);
  json.Key("max").Value(report.per_scan.max_ms);
  json.Key("first_tenth_mean").Value(report.per_scan.first_tenth_mean_ms);
  json.Key("last_tenth_mean").Value(report.per_scan.last_tenth_mean_ms);
  json.EndObject();
  json.Key("peak_memory_mib").Value(PeakRssMiB());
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

  return WriteFileAtomically(dir + "/report.json", FormatReport(report, map));
}

}  // namespace hslam::apps
