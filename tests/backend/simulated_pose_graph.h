#ifndef HSLAM_TESTS_BACKEND_SIMULATED_POSE_GRAPH_H_
#define HSLAM_TESTS_BACKEND_SIMULATED_POSE_GRAPH_H_

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <random>
#include <utility>
#include <vector>

#include "backend/pose_graph_2d.h"
#include "backend/types.h"
#include "core/pose2.h"

namespace hslam::backend::testing {

// A Manhattan-world pose graph in the manner of Olson's M3500 data set, for tests and
// benchmarks (no standard 2D pose-graph data set ships with the project): a random walk of
// unit steps on a square grid, turning by ±90° at random, with noisy odometry between
// consecutive nodes and loop edges between nodes that are near each other.
struct SimulatedPoseGraphOptions {
  // Nodes (ids 0 .. num_nodes - 1) and loop edges (at most the pairs that qualify).
  int num_nodes = 5000;
  int num_loop_edges = 15000;
  // Side of the square the walk stays in, in steps (the walk revisits it many times).
  int box_steps = 56;
  // Chance of a ±90° turn before each step.
  double turn_probability = 0.3;
  // Loop edges join nodes at most this far apart (metres, true poses), at least two
  // steps apart in the walk.
  double loop_radius_m = 1.5;
  // Measurement noise of every edge (standard deviations); the information is its inverse.
  double sigma_xy_m = 0.05;
  double sigma_yaw_rad = 0.01;
  // The noise drawn is noise_scale times those sigmas (the information stays): below 1,
  // the optimum's residual is small and two optimisations can be compared to rounding.
  double noise_scale = 1.0;
  std::uint32_t seed = 1;
};

struct SimulatedPoseGraph {
  std::vector<Pose2> truth;    // T_map_node of node i
  std::vector<Pose2> initial;  // the noisy odometry composed from truth[0]
  // Sequential edges i -> i + 1 first (num_nodes - 1), then loop edges older -> newer,
  // ordered by their newer node.
  std::vector<PoseGraphEdge> edges;
};

inline SimulatedPoseGraph MakeSimulatedPoseGraph(const SimulatedPoseGraphOptions& options) {
  std::mt19937 rng(options.seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::normal_distribution<double> normal(0.0, 1.0);
  const int kDx[4] = {1, 0, -1, 0};
  const int kDy[4] = {0, 1, 0, -1};
  const int n = std::max(options.num_nodes, 1);
  const int box = std::max(options.box_steps, 2);

  SimulatedPoseGraph graph;
  std::vector<std::pair<int, int>> cells(n);
  int cx = box / 2, cy = box / 2, heading = 0;
  for (int i = 0; i < n; ++i) {
    if (i > 0) {
      if (uniform(rng) < options.turn_probability)
        heading = (heading + (uniform(rng) < 0.5 ? 1 : 3)) % 4;
      // At the border, turn until the step stays inside (left first, then right, back).
      for (const int turn : {0, 1, 3, 2}) {
        const int h = (heading + turn) % 4;
        if (cx + kDx[h] >= 0 && cx + kDx[h] < box && cy + kDy[h] >= 0 && cy + kDy[h] < box) {
          heading = h;
          break;
        }
      }
      cx += kDx[heading];
      cy += kDy[heading];
    }
    cells[i] = {cx, cy};
    graph.truth.push_back(Pose2(cx - box / 2, cy - box / 2, heading * M_PI / 2.0));
  }

  Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
  information(0, 0) = information(1, 1) = 1.0 / (options.sigma_xy_m * options.sigma_xy_m);
  information(2, 2) = 1.0 / (options.sigma_yaw_rad * options.sigma_yaw_rad);
  const auto measure = [&](int from, int to, PoseGraphEdge::Kind kind) {
    const double xy = options.noise_scale * options.sigma_xy_m;
    const Pose2 noise(xy * normal(rng), xy * normal(rng),
                      options.noise_scale * options.sigma_yaw_rad * normal(rng));
    PoseGraphEdge edge;
    edge.from = from;
    edge.to = to;
    edge.T_from_to = Between(graph.truth[from], graph.truth[to]) * noise;
    edge.information = information;
    edge.kind = kind;
    return edge;
  };
  graph.initial.push_back(graph.truth[0]);
  for (int i = 0; i + 1 < n; ++i) {
    graph.edges.push_back(measure(i, i + 1, PoseGraphEdge::kSequential));
    graph.initial.push_back(graph.initial.back() * graph.edges.back().T_from_to);
  }

  // Every qualifying pair (older, newer), then a seeded random subset of them.
  std::map<std::pair<int, int>, std::vector<int>> visits;
  for (int i = 0; i < n; ++i) visits[cells[i]].push_back(i);
  const int reach = static_cast<int>(std::ceil(options.loop_radius_m));
  std::vector<std::pair<int, int>> candidates;
  for (int i = 0; i < n; ++i)
    for (int ox = -reach; ox <= reach; ++ox)
      for (int oy = -reach; oy <= reach; ++oy) {
        const auto it = visits.find({cells[i].first + ox, cells[i].second + oy});
        if (it == visits.end()) continue;
        for (const int j : it->second)
          if (j < i - 1 && (graph.truth[i].translation() - graph.truth[j].translation()).norm() <=
                               options.loop_radius_m)
            candidates.push_back({i, j});
      }
  std::shuffle(candidates.begin(), candidates.end(), rng);
  candidates.resize(std::min<size_t>(candidates.size(), std::max(options.num_loop_edges, 0)));
  std::sort(candidates.begin(), candidates.end());
  for (const auto& [newer, older] : candidates)
    graph.edges.push_back(measure(older, newer, PoseGraphEdge::kLoop));
  return graph;
}

// Adds the simulated nodes [first, last) with their initial guesses, and then every edge
// whose nodes are both below `last` and at least one at or above `first`, to `graph`.
inline Status AddSimulatedPoseGraph(const SimulatedPoseGraph& simulated, int first, int last,
                                    PoseGraph2D* graph) {
  for (int i = first; i < last; ++i) {
    const Status status = graph->AddNode({i, simulated.initial[i], false});
    if (!status.ok()) return status;
  }
  for (const PoseGraphEdge& edge : simulated.edges) {
    const int newer = std::max(edge.from, edge.to);
    if (newer < first || newer >= last) continue;
    const Status status = graph->AddEdge(edge);
    if (!status.ok()) return status;
  }
  return Status::Ok();
}

}  // namespace hslam::backend::testing

#endif  // HSLAM_TESTS_BACKEND_SIMULATED_POSE_GRAPH_H_
