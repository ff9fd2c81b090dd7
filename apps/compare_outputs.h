#ifndef HSLAM_APPS_COMPARE_OUTPUTS_H_
#define HSLAM_APPS_COMPARE_OUTPUTS_H_

#include <string>
#include <vector>

#include "apps/compare_runs.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "evaluation/relations.h"

// What hslam compare writes from its scored runs: the table (markdown and JSON) and the
// two plots.
namespace hslam::apps::compare {

// Higher is better for the map under trajectories.png: hybrid, frontend, psm, any other
// method, odometry; then the lower primary error.
bool BetterReference(const RunResult& a, const RunResult& b);

// The table as JSON; the metric objects have the layout of `hslam evaluate --json`.
// `partial`: compare was interrupted (top-level "partial", and each run's).
std::string TableJson(const std::string& log, const std::string& reference_key,
                      const std::string& reference, const std::vector<std::string>& settings,
                      const std::vector<RunResult>& runs, const std::string& map_from, int jobs,
                      bool partial);

// The table as markdown, with the failed runs and where the plot's map comes from; an
// interrupted compare's table says so first and marks each partial run.
std::string TableMarkdown(const std::string& log, const std::string& reference_key,
                          const std::string& reference, const std::vector<std::string>& settings,
                          const std::vector<RunResult>& runs, const std::string& map_from, int jobs,
                          bool partial);

// OUT/trajectories.png (every run over the reference run's map) and OUT/errors.png (error
// over time against the ground truth, or per relation when groundtruth is null).
Status WritePlots(const std::string& out, const std::string& log, const Trajectory* groundtruth,
                  const std::vector<evaluation::Relation>& relations,
                  const std::vector<RunResult>& runs, const RunResult* reference);

}  // namespace hslam::apps::compare

#endif  // HSLAM_APPS_COMPARE_OUTPUTS_H_
