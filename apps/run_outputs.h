#ifndef HSLAM_APPS_RUN_OUTPUTS_H_
#define HSLAM_APPS_RUN_OUTPUTS_H_

#include <string>
#include <vector>

#include "core/resource_usage.h"
#include "core/sensor_data.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "mapping/occupancy_grid.h"

namespace hslam::apps {

// count, mean, median, min and max of a series (e.g. N_eff per filter update).
struct ValueSummary {
  int count = 0;
  double mean = 0.0;
  double median = 0.0;
  double min = 0.0;
  double max = 0.0;
};
ValueSummary SummarizeValues(std::vector<double> values);

// What a mapping run reports in report.json (the README's Commands), whatever the method.
struct RunReport {
  std::string log_path;
  std::string method;
  std::string motion;
  unsigned long long seed = 0;
  // The --config file ("" without one) and the --set assignments, in order.
  std::string config_path;
  std::vector<std::string> config_overrides;
  int scans_read = 0;
  int scans_processed = 0;
  int skipped_lines = 0;
  int odometry_jumps = 0;  // taken as no motion (reader.max_odometry_speed_mps)
  int reordered_messages = 0;
  double log_duration_s = 0.0;
  double wall_time_s = 0.0;
  TimingSummary per_scan;  // the method's time per processed scan
  int particles = 0;
  int keyframes = 0;
  int loop_closures_accepted = 0;
  int loop_closures_rejected = 0;
  int resamplings = 0;
  // Particle filter runs: the map mode and measurement model, N_eff after each update.
  std::string map_mode;
  std::string measurement;
  ValueSummary effective_sample_size;
  bool partial = false;
  // Method-specific counters (e.g. psm: matched, failed, corridor scans), in order.
  std::vector<std::pair<std::string, double>> method_counters;
};

// Every file map and refine write into their output folder (those of any method: a run
// replaces all of them, see OutputTransaction).
std::vector<std::string> RunOutputNames();

// Writes DIR/trajectory.tum, DIR/map.pgm + map.yaml, DIR/map.png (the trajectory drawn on
// the map), DIR/report.html (the headline numbers, the method's counters and map.png in
// one self-contained page) and DIR/report.json, each atomically, report.json last.
// `report` gets the peak memory at the moment of writing.
Status WriteRunOutputs(const std::string& dir, const Trajectory& trajectory,
                       const mapping::OccupancyGrid& grid, const RunReport& report);

}  // namespace hslam::apps

#endif  // HSLAM_APPS_RUN_OUTPUTS_H_
