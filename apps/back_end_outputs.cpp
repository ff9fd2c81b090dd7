#include "apps/back_end_outputs.h"

#include <Eigen/Cholesky>
#include <cstdio>

#include "backend/pose_graph_2d.h"
#include "core/g2o_io.h"

namespace hslam::apps {
namespace {

std::string EdgeName(const G2oGraph::Edge& edge) {
  return "edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to);
}

// "%.6f" of a time stamp, as keyframes.tum writes it.
std::string Time(double time_s) {
  char text[32];
  std::snprintf(text, sizeof(text), "%.6f", time_s);
  return text;
}

}  // namespace

Status WriteBackEndOutputs(const std::string& dir, const backend::BackEnd& back_end) {
  if (Status s = WriteG2o(dir + "/graph.g2o", backend::PoseGraphToG2o(back_end.graph())); !s.ok())
    return s;
  Trajectory keyframes;
  for (std::size_t i = 0; i < back_end.keyframes().size(); ++i)
    keyframes.push_back({back_end.keyframes()[i].time_s, back_end.poses()[i]});
  return WriteTumTrajectory(dir + "/keyframes.tum", keyframes);
}

Status ReadBackEndOutputs(const std::string& dir, BackEndRecord* record) {
  *record = BackEndRecord();
  const std::string keyframes_path = dir + "/keyframes.tum";
  const std::string graph_path = dir + "/graph.g2o";
  if (Status s = ReadTumTrajectory(keyframes_path, &record->keyframes); !s.ok()) return s;
  const Trajectory& keyframes = record->keyframes;
  for (std::size_t i = 1; i < keyframes.size(); ++i)
    if (!(keyframes[i].time_s > keyframes[i - 1].time_s))
      return Status::InvalidInput(keyframes_path + ": keyframe " + std::to_string(i) + " (t " +
                                  Time(keyframes[i].time_s) + ") is not after keyframe " +
                                  std::to_string(i - 1) + " (t " + Time(keyframes[i - 1].time_s) +
                                  ")");
  G2oGraph graph;
  if (Status s = ReadG2o(graph_path, &graph); !s.ok()) return s;
  const int count = static_cast<int>(keyframes.size());
  if (static_cast<int>(graph.vertices.size()) != count)
    return Status::InvalidInput(graph_path + ": " + std::to_string(graph.vertices.size()) +
                                " vertices, but " + keyframes_path + " has " +
                                std::to_string(count) + " keyframes");
  // Distinct ids (ReadG2o) and as many as keyframes: all in range means exactly 0..n-1.
  for (const G2oGraph::Vertex& vertex : graph.vertices)
    if (vertex.id < 0 || vertex.id >= count)
      return Status::InvalidInput(graph_path + ": vertex " + std::to_string(vertex.id) +
                                  " is not a keyframe id (0.." + std::to_string(count - 1) + ")");
  record->sequential.assign(count > 0 ? count - 1 : 0, backend::PoseGraphEdge());
  std::vector<bool> have_sequential(record->sequential.size(), false);
  for (const G2oGraph::Edge& edge : graph.edges) {
    if (edge.from == edge.to)
      return Status::InvalidInput(graph_path + ": " + EdgeName(edge) + " joins a node to itself");
    if (edge.information.llt().info() != Eigen::Success)
      return Status::InvalidInput(graph_path + ": " + EdgeName(edge) +
                                  ": information matrix is not positive definite");
    backend::PoseGraphEdge converted;
    converted.from = edge.from;
    converted.to = edge.to;
    converted.T_from_to = edge.measurement;
    converted.information = edge.information;
    if (edge.to == edge.from + 1) {
      if (have_sequential[edge.from])
        return Status::InvalidInput(graph_path + ": two sequential edges " +
                                    std::to_string(edge.from) + " -> " + std::to_string(edge.to));
      have_sequential[edge.from] = true;
      converted.kind = backend::PoseGraphEdge::kSequential;
      record->sequential[edge.from] = converted;
    } else if (edge.from == edge.to + 1) {
      return Status::InvalidInput(graph_path + ": " + EdgeName(edge) +
                                  " runs backwards (sequential edges go from keyframe i-1 to i)");
    } else {
      converted.kind = backend::PoseGraphEdge::kLoop;
      record->loops.push_back(converted);
    }
  }
  for (std::size_t i = 0; i < have_sequential.size(); ++i)
    if (!have_sequential[i])
      return Status::InvalidInput(graph_path + ": no sequential edge " + std::to_string(i) +
                                  " -> " + std::to_string(i + 1));
  return Status::Ok();
}

void FillBackEndReport(const backend::BackEndStats& stats, RunReport* report) {
  const int accepted = stats.loops_added - stats.loops_rejected;
  report->keyframes = stats.keyframes;
  report->loop_closures_accepted = accepted;
  report->loop_closures_rejected =
      static_cast<int>(stats.search.candidates + stats.drift.searches) - accepted;
  const auto count = [report](const char* name, double value) {
    report->method_counters.emplace_back(name, value);
  };
  count("keyframes", stats.keyframes);
  count("sequential_local_matches", stats.sequential_local_matches);
  count("sequential_local_refused", stats.sequential_local_refused);
  count("sequential_fused", stats.sequential_fused);
  count("sequential_disagreements", stats.sequential_disagreements);
  count("loop_candidates", static_cast<double>(stats.search.candidates));
  count("loops_little_overlap", static_cast<double>(stats.search.little_overlap));
  count("loops_at_window_edge", static_cast<double>(stats.search.at_window_edge));
  count("loops_ambiguous", static_cast<double>(stats.search.ambiguous));
  count("loops_matched", static_cast<double>(stats.search.matched));
  count("loops_refused_refinement",
        static_cast<double>(stats.search.moved + stats.search.few_inliers));
  count("loops_checked_two_way", static_cast<double>(stats.search.two_way_checks));
  count("loops_refused_two_way", static_cast<double>(stats.search.refused_two_way));
  count("loops_verified", static_cast<double>(stats.search.found));
  count("loops_corridor", static_cast<double>(stats.search.corridor));
  count("loop_submaps_built", static_cast<double>(stats.search.submaps_built));
  count("drift_searches", static_cast<double>(stats.drift.searches));
  count("drift_below_score", static_cast<double>(stats.drift.below_score));
  count("drift_ambiguous", static_cast<double>(stats.drift.ambiguous));
  count("drift_refused_refinement", static_cast<double>(stats.drift.refused_refinement));
  count("drift_found", static_cast<double>(stats.drift.found));
  count("drift_corridor", static_cast<double>(stats.drift.corridor));
  count("drift_s", stats.drift.time_s);
  count("loops_inconsistent", stats.loops_inconsistent);
  count("loops_lone", stats.loops_lone);
  count("loops_added", stats.loops_added);
  count("loops_drift", stats.loops_drift);
  count("loops_rejected_chi2", stats.loops_rejected);
  count("optimizations", stats.optimizations);
  count("optimization_s", stats.optimization_time_s);
}

}  // namespace hslam::apps
