#ifndef HSLAM_APPS_COMPARE_RUNS_H_
#define HSLAM_APPS_COMPARE_RUNS_H_

#include <limits>
#include <string>
#include <vector>

#include "apps/interrupt.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "evaluation/relations.h"
#include "evaluation/trajectory_metrics.h"

// hslam compare's runs: the --methods list, one `hslam map` child process per method (a
// few at a time), and what each run wrote.
namespace hslam::apps::compare {

constexpr const char* kPrefix = "hslam compare: ";
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One entry of --methods: `psm:laser` runs `hslam map --method psm --motion laser`.
struct MethodSpec {
  std::string name;      // as given
  std::string method;    // --method
  std::string motion;    // --motion; empty: the map command's default
  std::string dir;       // DIR/runs/<name with ':' as '-'>: where table.json says it is
  std::string work_dir;  // the same folder in DIR's staging folder, where the run writes
};

// One run: the child's outcome, what its report.json says and its scores.
struct RunResult {
  MethodSpec spec;
  std::string error;     // empty when the run succeeded and was scored
  bool partial = false;  // stopped by a signal: outputs of part of the log, or none
  double process_wall_s = kNaN;
  Trajectory trajectory;
  std::string motion;  // from report.json (the default resolved)
  double wall_time_s = kNaN, ms_mean = kNaN, ms_median = kNaN, ms_max = kNaN, peak_mib = kNaN;
  int scans_processed = 0, keyframes = 0, loop_closures_accepted = 0, loop_closures_rejected = 0;
  evaluation::RelationMetricResult relations;
  evaluation::AteResult ate;
  evaluation::RpeResult rpe;
  double primary_error = kNaN;  // all-relations translational mean, or ATE rmse
};

// Parses LIST (METHOD or METHOD:MOTION, comma separated) into specs whose run folders are
// OUT/runs/NAME, written as STAGING/runs/NAME; InvalidInput on a malformed or repeated
// entry.
Status ParseMethods(const std::string& list, const std::string& out, const std::string& staging,
                    std::vector<MethodSpec>* specs);

// Offers the method (and the --config/--set `settings`) to the map command without
// running it; InvalidInput with the map command's reason when it is refused.
Status ProbeMethod(const MethodSpec& spec, const std::vector<std::string>& settings);

// Runs every method, at most `jobs` at once; fills error, partial and process_wall_s.
// A SIGINT or SIGTERM to compare reaches every running child (`interrupt` passes it on),
// starts no further run and waits for the children, which write their partial outputs.
void RunAll(const std::string& log, const std::vector<std::string>& settings, int jobs, bool quiet,
            InterruptFlag* interrupt, std::vector<RunResult>* runs);

// Reads RUN/trajectory.tum and RUN/report.json (JSON is YAML); sets error on failure.
void ReadRunOutputs(RunResult* run);

}  // namespace hslam::apps::compare

#endif  // HSLAM_APPS_COMPARE_RUNS_H_
