// SE(2) pose-graph optimisation with Ceres (design §9): each node is one (x, y, yaw) block
// whose yaw is on a wrap-around manifold, each edge one relative-pose residual.
// The least-squares pose graph of Lu & Milios ("Globally consistent range scan alignment
// for environment mapping", 1997), as in Grisetti et al., "A tutorial on graph-based
// SLAM" (2010), solved by Levenberg-Marquardt with a sparse Cholesky factorisation
// (SuiteSparse CHOLMOD).
#include "backend/pose_graph_2d.h"

#include <ceres/autodiff_cost_function.h>
#include <ceres/autodiff_manifold.h>
#include <ceres/loss_function.h>
#include <ceres/manifold.h>
#include <ceres/product_manifold.h>
#include <ceres/solver.h>
#ifdef HSLAM_HAVE_OPENMP
#include <omp.h>
#endif

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <optional>
#include <unordered_set>

#include "backend/internal/linear_initial_guess.h"
#include "core/resource_usage.h"

namespace hslam::backend {
namespace {

// An information matrix counts as positive definite when its smallest eigenvalue exceeds
// this fraction of its largest: below it the Cholesky factor is numerically rank deficient.
constexpr double kMinEigenvalueRatio = 1e-12;

// Wraps an angle to [-pi, pi). Written with floor so that it also works on Ceres' Jets;
// away from the wrap point it is the identity plus a constant, so its derivative is 1.
template <typename T>
T WrapToPi(const T& angle_rad) {
  using std::floor;
  constexpr double kTwoPi = 2.0 * M_PI;
  return angle_rad - T(kTwoPi) * floor((angle_rad + T(M_PI)) / T(kTwoPi));
}

// The yaw manifold: x ⊞ delta = wrap(x + delta), y ⊟ x = wrap(y - x). Keeping the yaw
// wrapped lets the optimiser turn a heading across ±pi without a 2 pi jump in the
// residuals.
struct AngleManifoldFunctor {
  template <typename T>
  bool Plus(const T* yaw, const T* delta, T* yaw_plus_delta) const {
    *yaw_plus_delta = WrapToPi(*yaw + *delta);
    return true;
  }
  template <typename T>
  bool Minus(const T* yaw_b, const T* yaw_a, T* b_minus_a) const {
    *b_minus_a = WrapToPi(*yaw_b - *yaw_a);
    return true;
  }
};

// A node's (x, y, yaw) block: Euclidean in x, y, the angle manifold on yaw. One 3-vector
// block per node rather than a position and a yaw block halves the blocks Ceres orders and
// multiplies per Jacobian and normal-equation product.
using PoseManifold = ceres::ProductManifold<ceres::EuclideanManifold<2>,
                                            ceres::AutoDiffManifold<AngleManifoldFunctor, 1, 1>>;

// The error of an edge a -> b measured as T_ab = (t_ab, theta_ab), in a's frame, for
// poses a = (p_a, theta_a) and b = (p_b, theta_b):
//   e = [ R(theta_a)^T (p_b - p_a) - t_ab ;  wrap(theta_b - theta_a - theta_ab) ].
template <typename T>
void EdgeError(const Pose2& T_ab, const T* a, const T* b, T* e) {
  using std::cos;
  using std::sin;
  const T c = cos(a[2]);
  const T s = sin(a[2]);
  const T dx = b[0] - a[0];
  const T dy = b[1] - a[1];
  e[0] = c * dx + s * dy - T(T_ab.x);
  e[1] = -s * dx + c * dy - T(T_ab.y);
  e[2] = WrapToPi(b[2] - a[2] - T(T_ab.yaw));
}

// Residual r = U e, with e the EdgeError above and U the upper-triangular Cholesky factor
// of the information (U^T U = information, Eigen LLT: U = L^T), so that
// |r|^2 = e^T information e, the edge's Mahalanobis distance.
// Jacobian (Ceres auto-differentiates it; written out for reference), with c = cos theta_a,
// s = sin theta_a, d = p_b - p_a:
//   de/dp_a = [ -R^T ; 0 0 ],   de/dtheta_a = [ -s d_x + c d_y ; -c d_x - s d_y ; -1 ],
//   de/dp_b = [  R^T ; 0 0 ],   de/dtheta_b = [ 0 ; 0 ; 1 ],
// and dr/d(.) = U de/d(.). The wrap is the identity plus a constant near the solution, so
// it adds nothing to the Jacobian; the yaw manifold's plus is wrap(x + delta), whose
// Jacobian is 1, so the tangent-space Jacobian equals the ambient one.
class PoseGraph2DCostFunctor {
 public:
  PoseGraph2DCostFunctor(const Pose2& T_a_b, const Eigen::Matrix3d& sqrt_information)
      : T_a_b_(T_a_b), sqrt_information_(sqrt_information) {}

  template <typename T>
  bool operator()(const T* a, const T* b, T* residual) const {
    T e[3];
    EdgeError(T_a_b_, a, b, e);
    // U is upper triangular: scalar * Jet products only, no Jet * Jet.
    const Eigen::Matrix3d& U = sqrt_information_;
    residual[0] = U(0, 0) * e[0] + U(0, 1) * e[1] + U(0, 2) * e[2];
    residual[1] = U(1, 1) * e[1] + U(1, 2) * e[2];
    residual[2] = U(2, 2) * e[2];
    return true;
  }

 private:
  const Pose2 T_a_b_;
  const Eigen::Matrix3d sqrt_information_;
};

// Parameter blocks: pose_a, pose_b as (x, y, yaw); 3 residuals.
std::unique_ptr<ceres::CostFunction> CreatePoseGraph2DCostFunction(
    const Pose2& T_a_b, const Eigen::Matrix3d& sqrt_information) {
  return std::make_unique<ceres::AutoDiffCostFunction<PoseGraph2DCostFunctor, 3, 3, 3>>(
      new PoseGraph2DCostFunctor(T_a_b, sqrt_information));
}

ceres::Solver::Options SolverOptions(const PoseGraphOptions& options) {
  ceres::Solver::Options solver;
  solver.minimizer_type = ceres::TRUST_REGION;
  solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  solver.linear_solver_type = options.linear_solver_type;
  solver.sparse_linear_algebra_library_type = options.sparse_library;
  solver.max_num_iterations = options.max_iterations;
  solver.function_tolerance = options.function_tolerance;
  solver.parameter_tolerance = options.parameter_tolerance;
  solver.gradient_tolerance = options.gradient_tolerance;
  solver.initial_trust_region_radius = options.initial_trust_region_radius;
  solver.num_threads = options.num_threads;
  solver.logging_type = ceres::SILENT;
  solver.minimizer_progress_to_stdout = false;
  return solver;
}

// Keeps OpenMP from forking while it lives, when `serial`. CHOLMOD (SuiteSparse 5) clears
// and fills each supernode in OpenMP loops with a built-in num_threads(4) clause that
// neither Ceres' num_threads nor OMP_NUM_THREADS bounds; for a pose graph's small
// supernodes the fork and join cost more than these memory-bound loops gain (5000 nodes on
// 2 cores: 41 ms per linear solve serial, 62 ms with the 4 threads; 70 against 150 ms when
// the other core is busy). Allowing no active parallel level runs every parallel region on
// the calling thread. The setting is process-wide; nothing else in hslam uses OpenMP.
// Without OpenMP found at build time it does nothing.
#ifdef HSLAM_HAVE_OPENMP
class SerialOpenMp {
 public:
  explicit SerialOpenMp(bool serial) : saved_levels_(serial ? omp_get_max_active_levels() : -1) {
    if (saved_levels_ >= 0) omp_set_max_active_levels(0);
  }
  ~SerialOpenMp() {
    if (saved_levels_ >= 0) omp_set_max_active_levels(saved_levels_);
  }
  SerialOpenMp(const SerialOpenMp&) = delete;
  SerialOpenMp& operator=(const SerialOpenMp&) = delete;

 private:
  const int saved_levels_;
};
#else
class SerialOpenMp {
 public:
  explicit SerialOpenMp(bool /*serial*/) {}
};
#endif

bool Finite(const Pose2& pose) {
  return std::isfinite(pose.x) && std::isfinite(pose.y) && std::isfinite(pose.yaw);
}

std::string EdgeName(const PoseGraphEdge& edge) {
  return "edge " + std::to_string(edge.from) + " -> " + std::to_string(edge.to);
}

// Why `information` cannot whiten a residual, or empty when it can; fills *sqrt_information.
std::string CheckInformation(const Eigen::Matrix3d& information,
                             Eigen::Matrix3d* sqrt_information) {
  if (!information.allFinite()) return "information matrix is not finite";
  const double scale = std::max(1.0, information.cwiseAbs().maxCoeff());
  if ((information - information.transpose()).cwiseAbs().maxCoeff() > 1e-9 * scale)
    return "information matrix is not symmetric";
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(information, Eigen::EigenvaluesOnly);
  const double max_eigenvalue = eigen.eigenvalues().maxCoeff();
  if (!(max_eigenvalue > 0.0) ||
      !(eigen.eigenvalues().minCoeff() > kMinEigenvalueRatio * max_eigenvalue))
    return "information matrix is not positive definite";
  const Eigen::LLT<Eigen::Matrix3d> llt(information);
  if (llt.info() != Eigen::Success) return "information matrix is not positive definite";
  *sqrt_information = llt.matrixU();
  return "";
}

}  // namespace

bool ParseLoopLoss(const std::string& name, PoseGraphOptions::Loss* out) {
  if (name == "none")
    *out = PoseGraphOptions::Loss::kNone;
  else if (name == "huber")
    *out = PoseGraphOptions::Loss::kHuber;
  else if (name == "cauchy")
    *out = PoseGraphOptions::Loss::kCauchy;
  else
    return false;
  return true;
}

const char* LoopLossName(PoseGraphOptions::Loss loss) {
  switch (loss) {
    case PoseGraphOptions::Loss::kNone:
      return "none";
    case PoseGraphOptions::Loss::kHuber:
      return "huber";
    case PoseGraphOptions::Loss::kCauchy:
      return "cauchy";
  }
  return "?";
}

bool PoseGraphOptions::IsValid(std::string* why) const {
  const auto fail = [why](const char* reason) {
    if (why != nullptr) *why = reason;
    return false;
  };
  if (max_iterations < 1) return fail("max_iterations must be at least 1");
  for (const double tolerance : {function_tolerance, parameter_tolerance, gradient_tolerance})
    if (!std::isfinite(tolerance) || tolerance < 0.0)
      return fail("tolerances must be finite and non-negative");
  if (loop_loss != Loss::kNone && loop_loss != Loss::kHuber && loop_loss != Loss::kCauchy)
    return fail("loop_loss must be none, huber or cauchy");
  if (!std::isfinite(initial_trust_region_radius) || initial_trust_region_radius <= 0.0)
    return fail("initial_trust_region_radius must be finite and positive");
  if (!std::isfinite(loop_loss_scale) || loop_loss_scale <= 0.0)
    return fail("loop_loss_scale must be finite and positive");
  if (num_threads < 1 || num_threads > 256) return fail("num_threads must be in [1, 256]");
  if (linear_initial_guess_min_nodes < 0)
    return fail("linear_initial_guess_min_nodes must be non-negative");
  std::string solver_error;
  if (!SolverOptions(*this).IsValid(&solver_error)) {
    if (why != nullptr) *why = "Ceres solver options: " + solver_error;
    return false;
  }
  return true;
}

PoseGraph2D::PoseGraph2D(const PoseGraphOptions& options) : options_(options) {
  std::string why;
  if (!options_.IsValid(&why)) {
    std::fprintf(stderr, "PoseGraph2D: invalid options: %s\n", why.c_str());
    std::abort();
  }
  if (options_.loop_loss == PoseGraphOptions::Loss::kHuber)
    loop_loss_ = std::make_unique<ceres::HuberLoss>(options_.loop_loss_scale);
  else if (options_.loop_loss == PoseGraphOptions::Loss::kCauchy)
    loop_loss_ = std::make_unique<ceres::CauchyLoss>(options_.loop_loss_scale);
  pose_manifold_ = std::make_unique<PoseManifold>();
  ceres::Problem::Options problem_options;
  problem_options.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  problem_options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  // SetEdgeEnabled(false) removes a residual block: keep that O(1), not O(edges).
  problem_options.enable_fast_removal = true;
  problem_ = std::make_unique<ceres::Problem>(problem_options);
}

PoseGraph2D::~PoseGraph2D() = default;

Status PoseGraph2D::AddNode(const PoseGraphNode& node) {
  const std::string name = "node " + std::to_string(node.id);
  if (!Finite(node.pose)) return Status::InvalidInput(name + ": pose is not finite");
  if (HasNode(node.id)) return Status::InvalidInput(name + ": id already in the graph");
  index_of_id_[node.id] = num_nodes();
  NodeState& state = nodes_.emplace_back();
  state.id = node.id;
  state.pose[0] = node.pose.x;
  state.pose[1] = node.pose.y;
  state.pose[2] = WrapToPi(node.pose.yaw);
  state.fixed = node.fixed || (options_.fix_first_node && nodes_.size() == 1);
  problem_->AddParameterBlock(state.pose, 3, pose_manifold_.get());
  if (state.fixed) problem_->SetParameterBlockConstant(state.pose);
  return Status::Ok();
}

Status PoseGraph2D::AddEdge(const PoseGraphEdge& edge, int* index) {
  const std::string name = EdgeName(edge);
  if (!HasNode(edge.from) || !HasNode(edge.to))
    return Status::InvalidInput(name + ": names a node not in the graph");
  if (edge.from == edge.to) return Status::InvalidInput(name + ": joins a node to itself");
  if (!Finite(edge.T_from_to)) return Status::InvalidInput(name + ": measurement is not finite");
  if (edge.kind != PoseGraphEdge::kSequential && edge.kind != PoseGraphEdge::kLoop)
    return Status::InvalidInput(name + ": unknown edge kind");
  EdgeState state;
  const std::string why = CheckInformation(edge.information, &state.sqrt_information);
  if (!why.empty()) return Status::InvalidInput(name + ": " + why);
  state.edge = edge;
  state.from = &nodes_[index_of_id_.at(edge.from)];
  state.to = &nodes_[index_of_id_.at(edge.to)];
  edges_.push_back(state);
  AddResidual(&edges_.back());
  if (index != nullptr) *index = num_edges() - 1;
  return Status::Ok();
}

void PoseGraph2D::AddResidual(EdgeState* edge) {
  ceres::LossFunction* loss =
      edge->edge.kind == PoseGraphEdge::kLoop && edge->edge.robust ? loop_loss_.get() : nullptr;
  edge->residual = problem_->AddResidualBlock(
      CreatePoseGraph2DCostFunction(edge->edge.T_from_to, edge->sqrt_information).release(), loss,
      edge->from->pose, edge->to->pose);
}

Status PoseGraph2D::Optimize(PoseGraphSummary* summary, int max_iterations) {
  PoseGraphSummary result;
  if (problem_->NumResidualBlocks() == 0) {
    result.converged = true;
    result.message = "no enabled edges: nothing to optimise";
    if (summary != nullptr) *summary = result;
    return Status::Ok();
  }
  const Stopwatch stopwatch;
  if (!optimized_ && num_nodes() >= options_.linear_initial_guess_min_nodes)
    result.linear_initial_guess = TryLinearInitialGuess();
  optimized_ = true;
  ceres::Solver::Summary ceres_summary;
  ceres::Solver::Options solver = SolverOptions(options_);
  if (max_iterations > 0) solver.max_num_iterations = max_iterations;
  {
    const SerialOpenMp serial(options_.num_threads == 1);
    ceres::Solve(solver, problem_.get(), &ceres_summary);
  }
  if (ceres_summary.termination_type == ceres::FAILURE || !ceres_summary.IsSolutionUsable())
    return Status::Internal("pose graph optimisation failed: " + ceres_summary.message);
  result.iterations = ceres_summary.num_successful_steps + ceres_summary.num_unsuccessful_steps;
  result.initial_cost = ceres_summary.initial_cost;
  result.final_cost = ceres_summary.final_cost;
  result.time_s = stopwatch.ElapsedSeconds();
  result.converged = ceres_summary.termination_type == ceres::CONVERGENCE;
  result.message = ceres_summary.message;
  if (summary != nullptr) *summary = result;
  return Status::Ok();
}

double PoseGraph2D::Cost() const {
  // Ceres' own evaluation of the problem (the disabled edges are out of it), on one thread.
  double cost = 0.0;
  if (!problem_->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr))
    return std::numeric_limits<double>::infinity();
  return cost;
}

bool PoseGraph2D::TryLinearInitialGuess() {
  std::vector<internal::IndexedEdge> edges;
  for (const EdgeState& edge : edges_)
    if (edge.residual != nullptr)
      edges.push_back({index_of_id_.at(edge.edge.from), index_of_id_.at(edge.edge.to),
                       edge.edge.T_from_to, edge.edge.information,
                       edge.edge.kind == PoseGraphEdge::kLoop && edge.edge.robust});
  const std::optional<std::vector<Pose2>> guess =
      internal::LinearInitialGuess(Nodes(), edges, loop_loss_.get());
  if (!guess) return false;
  const double cost = Cost();
  const std::deque<NodeState> saved = nodes_;
  for (size_t i = 0; i < guess->size(); ++i) {
    nodes_[i].pose[0] = (*guess)[i].x;
    nodes_[i].pose[1] = (*guess)[i].y;
    nodes_[i].pose[2] = WrapToPi((*guess)[i].yaw);
  }
  if (Cost() < cost) return true;
  for (size_t i = 0; i < saved.size(); ++i)
    std::copy(saved[i].pose, saved[i].pose + 3, nodes_[i].pose);
  return false;
}

void PoseGraph2D::CheckEdgeIndex(int index) const {
  if (index < 0 || index >= num_edges()) {
    std::fprintf(stderr, "PoseGraph2D: edge index %d out of [0, %d)\n", index, num_edges());
    std::abort();
  }
}

void PoseGraph2D::SetEdgeEnabled(int index, bool enabled) {
  CheckEdgeIndex(index);
  EdgeState& edge = edges_[index];
  if (enabled && edge.residual == nullptr) {
    AddResidual(&edge);
  } else if (!enabled && edge.residual != nullptr) {
    problem_->RemoveResidualBlock(edge.residual);
    edge.residual = nullptr;
  }
}

double PoseGraph2D::EdgeResidualChi2(int index) const {
  CheckEdgeIndex(index);
  const EdgeState& edge = edges_[index];
  Eigen::Vector3d e;
  EdgeError(edge.edge.T_from_to, edge.from->pose, edge.to->pose, e.data());
  return (edge.sqrt_information * e).squaredNorm();
}

const PoseGraph2D::NodeState& PoseGraph2D::NodeById(int id) const {
  const auto it = index_of_id_.find(id);
  if (it == index_of_id_.end()) {
    std::fprintf(stderr, "PoseGraph2D: no node with id %d\n", id);
    std::abort();
  }
  return nodes_[it->second];
}

Pose2 PoseGraph2D::NodePose(int id) const {
  const NodeState& node = NodeById(id);
  return Pose2(node.pose[0], node.pose[1], node.pose[2]);
}

bool PoseGraph2D::IsNodeFixed(int id) const { return NodeById(id).fixed; }

std::vector<PoseGraphNode> PoseGraph2D::Nodes() const {
  std::vector<PoseGraphNode> nodes;
  nodes.reserve(nodes_.size());
  for (const NodeState& node : nodes_)
    nodes.push_back({node.id, Pose2(node.pose[0], node.pose[1], node.pose[2]), node.fixed});
  return nodes;
}

const PoseGraphEdge& PoseGraph2D::edge(int index) const {
  CheckEdgeIndex(index);
  return edges_[index].edge;
}

bool PoseGraph2D::edge_enabled(int index) const {
  CheckEdgeIndex(index);
  return edges_[index].residual != nullptr;
}

Status PoseGraphFromG2o(const G2oGraph& g2o, PoseGraph2D* graph) {
  const std::unordered_set<int> fixed(g2o.fixed.begin(), g2o.fixed.end());
  for (const G2oGraph::Vertex& vertex : g2o.vertices) {
    const Status status = graph->AddNode({vertex.id, vertex.pose, fixed.count(vertex.id) > 0});
    if (!status.ok()) return Status::InvalidInput("g2o vertex: " + status.message());
  }
  for (const G2oGraph::Edge& e : g2o.edges) {
    PoseGraphEdge edge;
    edge.from = e.from;
    edge.to = e.to;
    edge.T_from_to = e.measurement;
    edge.information = e.information;
    edge.kind = std::llabs(static_cast<long long>(e.to) - e.from) == 1 ? PoseGraphEdge::kSequential
                                                                       : PoseGraphEdge::kLoop;
    const Status status = graph->AddEdge(edge);
    if (!status.ok()) return Status::InvalidInput("g2o edge: " + status.message());
  }
  return Status::Ok();
}

G2oGraph PoseGraphToG2o(const PoseGraph2D& graph) {
  G2oGraph g2o;
  for (const PoseGraphNode& node : graph.Nodes()) {
    g2o.vertices.push_back({node.id, node.pose});
    if (node.fixed) g2o.fixed.push_back(node.id);
  }
  for (int i = 0; i < graph.num_edges(); ++i) {
    if (!graph.edge_enabled(i)) continue;
    const PoseGraphEdge& edge = graph.edge(i);
    G2oGraph::Edge e;
    e.from = edge.from;
    e.to = edge.to;
    e.measurement = edge.T_from_to;
    e.information = edge.information;
    g2o.edges.push_back(e);
  }
  return g2o;
}

}  // namespace hslam::backend
