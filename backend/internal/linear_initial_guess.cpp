// The linear initial guess of LAGO (Carlone, Aragues, Castellanos & Bona, "A fast and
// accurate approximation for planar pose graph optimization", IJRR 2014): an orientation
// estimate, then a position estimate given the orientations.
#include "backend/internal/linear_initial_guess.h"

#include <Eigen/Geometry>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <algorithm>
#include <cmath>

namespace hslam::backend::internal {
namespace {

// Weight of the prior on the current poses, relative to the mean edge weight: small enough
// not to pull a graph anchored by its edges, large enough to pin an unanchored part.
constexpr double kPriorWeightRatio = 1e-9;

// Solves, for corrections d of the free nodes (d = 0 at fixed nodes, one column per
// coordinate),
//   min  sum_e w_e |d_to - d_from - target_e|^2 + prior * |d|^2,
// a weighted graph Laplacian plus a diagonal. Every solve has the same sparsity pattern,
// so the fill-reducing ordering is computed once and each term's slot in the matrix kept.
class LaplacianSolver {
 public:
  // unknown[i]: the index of node i's correction, -1 for a fixed node.
  LaplacianSolver(const std::vector<IndexedEdge>& edges, const std::vector<int>& unknown,
                  int num_unknowns)
      : edges_(edges), unknown_(unknown), matrix_(num_unknowns, num_unknowns) {
    // The lower triangle, all SimplicialLDLT reads: the prior on the diagonal (edge -1),
    // then +w on both diagonals and -w off the diagonal for each edge.
    terms_.reserve(num_unknowns + 3 * edges.size());
    for (int k = 0; k < num_unknowns; ++k) terms_.push_back({k, k, -1, 1.0});
    for (int e = 0; e < static_cast<int>(edges.size()); ++e) {
      const int from = unknown_[edges[e].from];
      const int to = unknown_[edges[e].to];
      if (from >= 0) terms_.push_back({from, from, e, 1.0});
      if (to >= 0) terms_.push_back({to, to, e, 1.0});
      if (from >= 0 && to >= 0) terms_.push_back({std::max(from, to), std::min(from, to), e, -1.0});
    }
    std::vector<Eigen::Triplet<double>> triplets;
    triplets.reserve(terms_.size());
    for (const Term& term : terms_) triplets.emplace_back(term.row, term.col, 1.0);
    matrix_.setFromTriplets(triplets.begin(), triplets.end());
    for (Term& term : terms_)
      term.slot = static_cast<int>(&matrix_.coeffRef(term.row, term.col) - matrix_.valuePtr());
    solver_.analyzePattern(matrix_);
  }

  std::optional<Eigen::MatrixXd> Solve(const Eigen::VectorXd& weights,
                                       const Eigen::MatrixXd& targets) {
    const double prior = kPriorWeightRatio * weights.mean();
    double* values = matrix_.valuePtr();
    std::fill(values, values + matrix_.nonZeros(), 0.0);
    for (const Term& term : terms_)
      values[term.slot] += term.edge < 0 ? prior : term.sign * weights[term.edge];
    solver_.factorize(matrix_);
    if (solver_.info() != Eigen::Success) return std::nullopt;
    Eigen::MatrixXd rhs = Eigen::MatrixXd::Zero(matrix_.rows(), targets.cols());
    for (int e = 0; e < static_cast<int>(edges_.size()); ++e) {
      const int from = unknown_[edges_[e].from];
      const int to = unknown_[edges_[e].to];
      if (to >= 0) rhs.row(to) += weights[e] * targets.row(e);
      if (from >= 0) rhs.row(from) -= weights[e] * targets.row(e);
    }
    Eigen::MatrixXd corrections = solver_.solve(rhs);
    if (solver_.info() != Eigen::Success || !corrections.allFinite()) return std::nullopt;
    return corrections;
  }

 private:
  struct Term {
    int row = 0;
    int col = 0;
    int edge = -1;  // -1: the prior
    double sign = 1.0;
    int slot = 0;  // index into the matrix' values
  };

  const std::vector<IndexedEdge>& edges_;
  const std::vector<int>& unknown_;
  std::vector<Term> terms_;
  Eigen::SparseMatrix<double> matrix_;
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Lower> solver_;
};

// The two linear steps from `poses` with the edges' weights scaled by `scales`.
std::optional<std::vector<Pose2>> Estimate(const std::vector<Pose2>& poses,
                                           const std::vector<IndexedEdge>& edges,
                                           const std::vector<int>& unknown,
                                           const Eigen::VectorXd& yaw_weights,
                                           const Eigen::VectorXd& xy_weights,
                                           const Eigen::VectorXd& scales, LaplacianSolver* solver) {
  const int num_edges = static_cast<int>(edges.size());
  // Orientation estimate: the measured relative yaw less the current heading difference,
  // 2 pi-resolved by the current headings, is what the corrections must add along the edge.
  Eigen::MatrixXd yaw_targets(num_edges, 1);
  for (int e = 0; e < num_edges; ++e)
    yaw_targets(e, 0) =
        -WrapAngle(poses[edges[e].to].yaw - poses[edges[e].from].yaw - edges[e].T_from_to.yaw);
  const std::optional<Eigen::MatrixXd> yaw_corrections =
      solver->Solve(yaw_weights.cwiseProduct(scales), yaw_targets);
  if (!yaw_corrections) return std::nullopt;
  std::vector<Pose2> estimate = poses;
  for (size_t i = 0; i < poses.size(); ++i)
    if (unknown[i] >= 0)
      estimate[i].yaw = WrapAngle(poses[i].yaw + (*yaw_corrections)(unknown[i], 0));

  // Position estimate: with the headings known, p_to - p_from = R(yaw_from) t_from_to is
  // linear in the positions.
  Eigen::MatrixXd xy_targets(num_edges, 2);
  for (int e = 0; e < num_edges; ++e) {
    const Pose2& from = estimate[edges[e].from];
    const Pose2& to = estimate[edges[e].to];
    xy_targets.row(e) = (Eigen::Rotation2Dd(from.yaw) * edges[e].T_from_to.translation() -
                         (to.translation() - from.translation()))
                            .transpose();
  }
  const std::optional<Eigen::MatrixXd> xy_corrections =
      solver->Solve(xy_weights.cwiseProduct(scales), xy_targets);
  if (!xy_corrections) return std::nullopt;
  for (size_t i = 0; i < poses.size(); ++i) {
    if (unknown[i] < 0) continue;
    estimate[i].x += (*xy_corrections)(unknown[i], 0);
    estimate[i].y += (*xy_corrections)(unknown[i], 1);
  }
  return estimate;
}

}  // namespace

std::optional<std::vector<Pose2>> LinearInitialGuess(const std::vector<PoseGraphNode>& nodes,
                                                     const std::vector<IndexedEdge>& edges,
                                                     const ceres::LossFunction* loss) {
  std::vector<int> unknown(nodes.size(), -1);
  int num_unknowns = 0;
  for (size_t i = 0; i < nodes.size(); ++i)
    if (!nodes[i].fixed) unknown[i] = num_unknowns++;
  std::vector<Pose2> poses;
  for (const PoseGraphNode& node : nodes) poses.push_back(node.pose);
  if (num_unknowns == 0 || edges.empty()) return poses;

  const int num_edges = static_cast<int>(edges.size());
  Eigen::VectorXd yaw_weights(num_edges), xy_weights(num_edges);
  for (int e = 0; e < num_edges; ++e) {
    const Eigen::Matrix3d covariance = edges[e].information.inverse();
    yaw_weights[e] = 1.0 / covariance(2, 2);
    xy_weights[e] = 2.0 / covariance.topLeftCorner<2, 2>().trace();
  }
  LaplacianSolver solver(edges, unknown, num_unknowns);
  Eigen::VectorXd scales = Eigen::VectorXd::Ones(num_edges);
  const std::optional<std::vector<Pose2>> guess =
      Estimate(poses, edges, unknown, yaw_weights, xy_weights, scales, &solver);
  if (!guess || loss == nullptr) return guess;

  // One reweighting: rho'(e^T information e) at the first guess, e as the optimiser's.
  for (int e = 0; e < num_edges; ++e) {
    if (!edges[e].robust) continue;
    const Pose2 T = Between((*guess)[edges[e].from], (*guess)[edges[e].to]);
    const Eigen::Vector3d error(T.x - edges[e].T_from_to.x, T.y - edges[e].T_from_to.y,
                                WrapAngle(T.yaw - edges[e].T_from_to.yaw));
    double rho[3];
    loss->Evaluate(error.dot(edges[e].information * error), rho);
    scales[e] = rho[1];
  }
  return Estimate(poses, edges, unknown, yaw_weights, xy_weights, scales, &solver);
}

}  // namespace hslam::backend::internal
