#include "core/g2o_io.h"

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <memory>
#include <unordered_set>

#include "core/file_io.h"
#include "core/line_reader.h"
#include "core/text_parsing.h"

namespace hslam {
namespace {

// Beyond this a coordinate is no robot's: a corrupt or another kind of file.
constexpr double kMaxCoordinateM = 1e7;

bool Absurd(double x_m, double y_m) {
  return std::abs(x_m) > kMaxCoordinateM || std::abs(y_m) > kMaxCoordinateM;
}

}  // namespace

std::string FormatG2o(const G2oGraph& graph) {
  std::string out;
  out.reserve(graph.vertices.size() * 64 + graph.edges.size() * 160);
  for (const G2oGraph::Vertex& v : graph.vertices)
    AppendFormatted(&out, "VERTEX_SE2 %d %.9f %.9f %.9f\n", v.id, v.pose.x, v.pose.y, v.pose.yaw);
  for (const int id : graph.fixed) out += "FIX " + std::to_string(id) + "\n";
  for (const G2oGraph::Edge& e : graph.edges) {
    const Eigen::Matrix3d& I = e.information;
    AppendFormatted(&out, "EDGE_SE2 %d %d %.9f %.9f %.9f %.9g %.9g %.9g %.9g %.9g %.9g\n", e.from,
                    e.to, e.measurement.x, e.measurement.y, e.measurement.yaw, I(0, 0), I(0, 1),
                    I(0, 2), I(1, 1), I(1, 2), I(2, 2));
  }
  return out;
}

Status WriteG2o(const std::string& path, const G2oGraph& graph) {
  return WriteFileAtomically(path, FormatG2o(graph));
}

Status ReadG2o(const std::string& path, G2oGraph* graph) {
  *graph = G2oGraph();
  std::unique_ptr<LineReader> reader;
  Status status = LineReader::Open(path, &reader);
  if (!status.ok()) return status;
  std::unordered_set<int> ids;
  std::string_view line;
  Tokens tokens;
  double v[11];
  const auto numbers = [&](size_t first, size_t count) {
    for (size_t k = 0; k < count; ++k)
      if (!ParseFiniteDouble(tokens[first + k], &v[k])) return false;
    return true;
  };
  while (reader->Next(&line)) {
    Tokenize(line, &tokens);
    if (tokens.empty() || tokens[0][0] == '#') continue;
    const std::string where = path + ":" + std::to_string(reader->line_number()) + ": ";
    const std::string_view tag = tokens[0];
    int id = 0;
    int to = 0;
    if (tag == "VERTEX_SE2") {
      if (tokens.size() != 5 || !ParseInt(tokens[1], &id) || !numbers(2, 3))
        return Status::InvalidInput(where + "expected 'VERTEX_SE2 id x y theta'");
      if (!ids.insert(id).second)
        return Status::InvalidInput(where + "duplicate vertex " + std::to_string(id));
      if (Absurd(v[0], v[1])) return Status::InvalidInput(where + "vertex beyond 1e7 m");
      graph->vertices.push_back({id, Pose2(v[0], v[1], v[2])});
    } else if (tag == "EDGE_SE2") {
      if (tokens.size() != 12 || !ParseInt(tokens[1], &id) || !ParseInt(tokens[2], &to) ||
          !numbers(3, 9))
        return Status::InvalidInput(where +
                                    "expected 'EDGE_SE2 from to dx dy dtheta' and 6 information "
                                    "values");
      if (ids.count(id) == 0 || ids.count(to) == 0)
        return Status::InvalidInput(where + "edge names a vertex not defined before it");
      if (Absurd(v[0], v[1])) return Status::InvalidInput(where + "edge longer than 1e7 m");
      G2oGraph::Edge edge;
      edge.from = id;
      edge.to = to;
      edge.measurement = Pose2(v[0], v[1], v[2]);
      edge.information << v[3], v[4], v[5], v[4], v[6], v[7], v[5], v[7], v[8];
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen(edge.information);
      if (eigen.eigenvalues().minCoeff() < -1e-9 * std::max(1.0, eigen.eigenvalues().maxCoeff()))
        return Status::InvalidInput(where + "information matrix is not positive semi-definite");
      graph->edges.push_back(edge);
    } else if (tag == "FIX") {
      if (tokens.size() < 2) return Status::InvalidInput(where + "expected 'FIX id'");
      for (size_t k = 1; k < tokens.size(); ++k) {
        if (!ParseInt(tokens[k], &id) || ids.count(id) == 0)
          return Status::InvalidInput(where + "FIX names an unknown vertex");
        graph->fixed.push_back(id);
      }
    } else {
      return Status::InvalidInput(where + "unsupported g2o element '" + PrintableText(tag) +
                                  "' (only VERTEX_SE2, EDGE_SE2, FIX)");
    }
  }
  if (!reader->status().ok()) return reader->status();
  if (graph->vertices.empty()) return Status::InvalidInput(path + ": no vertices in g2o file");
  return Status::Ok();
}

}  // namespace hslam
