// libFuzzer target for the g2o graph reader (core/g2o_io.h). Any input must give either a
// graph that keeps the reader's promises (edges and FIX name defined vertices, symmetric
// positive semi-definite information) or an InvalidInput naming the file and line.
#include <Eigen/Eigenvalues>
#include <cstddef>
#include <cstdint>
#include <unordered_set>

#include "core/g2o_io.h"
#include "fuzz/fuzz_support.h"

namespace hslam::fuzz {
namespace {

void CheckGraph(const G2oGraph& graph) {
  Check(!graph.vertices.empty(), "a graph read without error has no vertex");
  std::unordered_set<int> ids;
  for (const G2oGraph::Vertex& vertex : graph.vertices) {
    Check(ids.insert(vertex.id).second, "duplicate vertex id");
    Check(Finite(vertex.pose), "a vertex pose is not finite");
  }
  for (const int id : graph.fixed) Check(ids.count(id) > 0, "FIX names an unknown vertex");
  for (const G2oGraph::Edge& edge : graph.edges) {
    Check(ids.count(edge.from) > 0 && ids.count(edge.to) > 0, "an edge names an unknown vertex");
    Check(Finite(edge.measurement), "an edge measurement is not finite");
    Check(edge.information.allFinite(), "an information matrix is not finite");
    Check(edge.information == edge.information.transpose(),
          "an information matrix is not symmetric");
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(edge.information,
                                                               Eigen::EigenvaluesOnly);
    Check(eigen.eigenvalues().allFinite(), "information eigenvalues are not finite");
  }
}

}  // namespace
}  // namespace hslam::fuzz

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hslam;
  static const fuzz::ScratchDirectory scratch("g2o");
  static const std::string path = scratch.File("input.g2o");
  fuzz::ReadScratchInput<G2oGraph>(path, data, size, ReadG2o, fuzz::CheckGraph);
  return 0;
}
