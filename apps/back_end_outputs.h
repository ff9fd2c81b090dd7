#ifndef HSLAM_APPS_BACK_END_OUTPUTS_H_
#define HSLAM_APPS_BACK_END_OUTPUTS_H_

#include <string>
#include <vector>

#include "apps/run_outputs.h"
#include "backend/back_end.h"
#include "backend/types.h"
#include "core/status.h"
#include "core/trajectory_io.h"

// The back end's files of a hybrid run (design §9: save the graph, reload it for offline
// refinement): DIR/graph.g2o and DIR/keyframes.tum, written by hslam map --method hybrid
// and hslam refine, read back by hslam refine.

namespace hslam::apps {

// Writes DIR/graph.g2o (the optimised graph, rejected loop edges left out) and
// DIR/keyframes.tum (each keyframe's scan time and corrected pose, in node-id order), each
// atomically. The folder must exist.
Status WriteBackEndOutputs(const std::string& dir, const backend::BackEnd& back_end);

// The back end's keyframes, loop-closure counts and counters in a run's report, as map
// --method hybrid and refine write them (accepted: loop edges left in the graph; rejected:
// the other candidates).
void FillBackEndReport(const backend::BackEndStats& stats, RunReport* report);

// An earlier run's back end as those two files hold it.
struct BackEndRecord {
  // Keyframe i's scan time and corrected pose (keyframes.tum, line order = node id).
  Trajectory keyframes;
  // sequential[i - 1] is the edge from keyframe i - 1 to keyframe i (kSequential).
  std::vector<backend::PoseGraphEdge> sequential;
  // Every other edge of the graph (kLoop): the loop closures the run kept.
  std::vector<backend::PoseGraphEdge> loops;
};

// Reads DIR/keyframes.tum and DIR/graph.g2o and checks that they describe one graph: at
// least one keyframe, times strictly increasing, vertex ids exactly 0..n-1 for n
// keyframes, one sequential edge i-1 → i for every i > 0 (an edge between consecutive ids
// is sequential, as g2o has no edge kinds; any other edge a loop edge), every information
// matrix positive definite. InvalidInput with a one-line reason naming the file
// otherwise; *record is then unspecified.
Status ReadBackEndOutputs(const std::string& dir, BackEndRecord* record);

}  // namespace hslam::apps

#endif  // HSLAM_APPS_BACK_END_OUTPUTS_H_
