#ifndef HSLAM_BACKEND_POSE_GRAPH_2D_H_
#define HSLAM_BACKEND_POSE_GRAPH_2D_H_

#include <ceres/problem.h>
#include <ceres/types.h>

#include <deque>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "backend/types.h"
#include "core/g2o_io.h"
#include "core/pose2.h"
#include "core/status.h"

namespace hslam::backend {

// Parameters of the SE(2) pose-graph optimiser (design §9). The defaults suit keyframe
// graphs of a few thousand nodes whose edges carry PSM-derived information.
struct PoseGraphOptions {
  enum class Loss { kNone, kHuber, kCauchy };

  // Levenberg-Marquardt iteration limit per Optimize() call.
  int max_iterations = 50;
  // Stop when the relative cost decrease of a step falls below this (Ceres). Ceres' 1e-6
  // stops early on large graphs, whose long-wavelength corrections lower the cost slowly:
  // started near its optimum (as when optimising again), a 5000-node graph stopped 1.2 cm
  // from it; 1e-7 stops within 0.4 mm for one more iteration.
  double function_tolerance = 1e-7;
  // Stop when a step is smaller than this relative to the parameters (Ceres).
  double parameter_tolerance = 1e-8;
  // Stop when the max-norm of the gradient falls below this (Ceres).
  double gradient_tolerance = 1e-10;
  // Levenberg-Marquardt's first trust region (its first damping is about 1 / this).
  // Ceres' 1e4 damps the first, good Gauss-Newton steps of a pose graph: 1e6 took a
  // 5000-node graph from its odometry to the optimum in two iterations fewer (10, not 12).
  double initial_trust_region_radius = 1e6;
  // Robust loss on loop edges (sequential edges never get one). Cauchy, because its
  // influence falls off for large residuals while Huber's stays constant: a wrong loop
  // closure pulls ever less the further it is from the rest of the graph (in the tests, a
  // 3 m outlier moves a square 3.6 mm with Cauchy, 8.7 cm with Huber, 1.02 m with none).
  Loss loop_loss = Loss::kCauchy;
  // Scale of the loop loss, in units of the whitened residual norm |sqrt_information * e|
  // (standard deviations): Cauchy gives a loop edge at this many sigmas half its weight,
  // Huber starts to down-weight beyond it. 3 ~ sqrt of the 97.5 % chi-square quantile for
  // 3 degrees of freedom (9.35), so that the inliers keep most of their weight.
  double loop_loss_scale = 3.0;
  // Linear solver and its sparse library; SPARSE_NORMAL_CHOLESKY with SuiteSparse
  // (CHOLMOD) is the right one for pose graphs (design §9).
  ceres::LinearSolverType linear_solver_type = ceres::SPARSE_NORMAL_CHOLESKY;
  ceres::SparseLinearAlgebraLibraryType sparse_library = ceres::SUITE_SPARSE;
  // Threads for the Jacobian evaluation; 1 keeps results bit-identical run to run, and
  // also keeps CHOLMOD's factorisation on the calling thread (pose_graph_2d.cpp).
  int num_threads = 1;
  // The first Optimize() of a graph of at least this many nodes starts from LAGO's linear
  // estimate of the headings and then the positions (backend/internal/linear_initial_guess.h)
  // when that has a lower cost than the poses given: from a 5000-node graph's odometry,
  // Levenberg-Marquardt then takes 5 iterations, not 10. Smaller graphs optimise in tens of
  // milliseconds anyway, and the online back end's first optimisation, at its first loop
  // closure, keeps starting from the poses given. Later calls start near an optimum. A
  // count above the graph's turns it off.
  int linear_initial_guess_min_nodes = 1000;
  // Hold the first node added constant (the gauge freedom of the graph); nodes with
  // PoseGraphNode::fixed are held constant as well.
  bool fix_first_node = true;

  // True when the options are usable; otherwise false with the reason in *why.
  bool IsValid(std::string* why) const;
};

// "none", "huber", "cauchy" (false on anything else), and back.
bool ParseLoopLoss(const std::string& name, PoseGraphOptions::Loss* out);
const char* LoopLossName(PoseGraphOptions::Loss loss);

// What one Optimize() call did.
struct PoseGraphSummary {
  // Levenberg-Marquardt steps tried (successful and unsuccessful).
  int iterations = 0;
  // Ceres' cost, 1/2 sum rho(|r|^2) over the enabled edges, before and after.
  double initial_cost = 0.0;
  double final_cost = 0.0;
  // Wall time of the call, initial guess included (seconds).
  double time_s = 0.0;
  // True when a tolerance was met; false when the iteration limit stopped it.
  bool converged = false;
  // True when the call started from the linear initial guess (initial_cost is its cost).
  bool linear_initial_guess = false;
  // Ceres' one-line termination message.
  std::string message;
};

// A 2D pose graph optimised with Ceres: nodes are (x, y, yaw) parameter blocks (the yaw
// on a wrap-around manifold), edges relative-pose residuals whitened by the Cholesky
// factor of their information. The Ceres problem lives as long as the graph and grows
// with it, so that optimising again after new keyframes or loop closures does not
// rebuild it. Not copyable.
class PoseGraph2D {
 public:
  // The options must be valid (PoseGraphOptions::IsValid); invalid options abort.
  explicit PoseGraph2D(const PoseGraphOptions& options = {});
  ~PoseGraph2D();
  PoseGraph2D(const PoseGraph2D&) = delete;
  PoseGraph2D& operator=(const PoseGraph2D&) = delete;

  const PoseGraphOptions& options() const { return options_; }

  // Adds a node; InvalidInput when its id is already used or its pose is not finite.
  Status AddNode(const PoseGraphNode& node);
  // Adds an edge between two existing nodes and returns its index (0, 1, ... in the
  // order added) in *index when not null. InvalidInput, and nothing added, when a node
  // id is unknown, from == to, the measurement is not finite, or the information is not
  // finite, not symmetric or not positive definite.
  Status AddEdge(const PoseGraphEdge& edge, int* index = nullptr);

  // Optimises all node poses over the enabled edges, starting from the current poses (on
  // a big graph's first call, from the linear initial guess when it costs less: see
  // linear_initial_guess_min_nodes), and keeps the result as the current poses. With no
  // enabled edge it does nothing (converged, 0 iterations). Internal when Ceres fails
  // (e.g. the linear solver); the iteration limit is not a failure (summary->converged is
  // false). `summary` may be null. max_iterations > 0 overrides the options' iteration
  // limit for this call.
  Status Optimize(PoseGraphSummary* summary = nullptr, int max_iterations = 0);

  // Takes an edge out of (or back into) the optimisation, e.g. a loop closure rejected
  // after an optimisation by its EdgeResidualChi2. The edge keeps its index. Aborts on an
  // index out of range.
  void SetEdgeEnabled(int index, bool enabled);
  // e^T * information * e for the edge's error e at the current poses, without the
  // robust loss: chi-square with 3 degrees of freedom for an edge that fits the graph
  // (95 %: 7.81). Works for disabled edges too. Aborts on an index out of range.
  double EdgeResidualChi2(int index) const;

  int num_nodes() const { return static_cast<int>(nodes_.size()); }
  int num_edges() const { return static_cast<int>(edges_.size()); }
  bool HasNode(int id) const { return index_of_id_.count(id) > 0; }
  // The current (after Optimize: optimised) pose of a node; aborts on an unknown id.
  Pose2 NodePose(int id) const;
  // True when the optimiser holds the node constant (PoseGraphNode::fixed, or the first
  // node under fix_first_node); aborts on an unknown id.
  bool IsNodeFixed(int id) const;
  // All nodes in the order added, with their current poses.
  std::vector<PoseGraphNode> Nodes() const;
  const PoseGraphEdge& edge(int index) const;
  bool edge_enabled(int index) const;

 private:
  // Ceres optimises these in place: they live in a deque, whose elements never move.
  struct NodeState {
    int id = 0;
    double pose[3] = {0.0, 0.0, 0.0};  // x, y, yaw
    bool fixed = false;
  };
  struct EdgeState {
    PoseGraphEdge edge;
    // Upper-triangular U with U^T U = information, so |U e|^2 = e^T information e.
    Eigen::Matrix3d sqrt_information;
    NodeState* from = nullptr;
    NodeState* to = nullptr;
    ceres::ResidualBlockId residual = nullptr;
  };

  const NodeState& NodeById(int id) const;
  void CheckEdgeIndex(int index) const;
  void AddResidual(EdgeState* edge);
  // Ceres' cost at the current poses: 1/2 sum rho(|r|^2) over the enabled edges
  // (infinite when the problem cannot be evaluated there).
  double Cost() const;
  // Moves the nodes to the linear initial guess when it lowers Cost(); true if it did.
  bool TryLinearInitialGuess();

  const PoseGraphOptions options_;
  // Shared by all loop edges and all node blocks; owned here, not by the problem, and
  // declared before it so that they outlive it.
  std::unique_ptr<ceres::LossFunction> loop_loss_;
  std::unique_ptr<ceres::Manifold> pose_manifold_;
  std::unique_ptr<ceres::Problem> problem_;
  std::deque<NodeState> nodes_;
  std::unordered_map<int, int> index_of_id_;
  std::vector<EdgeState> edges_;
  // Whether Optimize() has run (on at least one enabled edge).
  bool optimized_ = false;
};

// Adds a g2o graph's vertices (FIX: fixed nodes) and edges to `graph` (normally empty).
// g2o has no edge kinds: an edge between consecutive ids (|to - from| = 1) is sequential,
// any other a loop edge. InvalidInput, naming the vertex or edge, when the graph refuses
// one (a semi-definite information, which g2o files allow, is refused); `graph` then
// holds the elements before it and should be discarded.
Status PoseGraphFromG2o(const G2oGraph& g2o, PoseGraph2D* graph);

// The graph with its current (optimised) poses, its enabled edges and its constant
// nodes as FIX, for WriteG2o. Disabled (rejected) edges are left out.
G2oGraph PoseGraphToG2o(const PoseGraph2D& graph);

}  // namespace hslam::backend

#endif  // HSLAM_BACKEND_POSE_GRAPH_2D_H_
