#ifndef HSLAM_CORE_G2O_IO_H_
#define HSLAM_CORE_G2O_IO_H_

#include <Eigen/Core>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/status.h"

namespace hslam {

// A 2D pose graph as stored in g2o's text format:
//   VERTEX_SE2 id x y theta
//   EDGE_SE2 from to dx dy dtheta i11 i12 i13 i22 i23 i33   (upper triangle of the information)
//   FIX id
struct G2oGraph {
  struct Vertex {
    int id = 0;
    Pose2 pose;
  };
  struct Edge {
    int from = 0;
    int to = 0;
    Pose2 measurement;  // T_from_to
    Eigen::Matrix3d information = Eigen::Matrix3d::Identity();
  };
  std::vector<Vertex> vertices;
  std::vector<Edge> edges;
  std::vector<int> fixed;
};

Status WriteG2o(const std::string& path, const G2oGraph& graph);
std::string FormatG2o(const G2oGraph& graph);
// Reads VERTEX_SE2, EDGE_SE2 and FIX lines; other g2o tags are errors (file:line), so a
// 3D graph is not mistaken for a 2D one. Edges must name existing vertices, and the
// information matrix must be symmetric positive semi-definite; a vertex or an edge beyond
// 1e7 m is an error.
Status ReadG2o(const std::string& path, G2oGraph* graph);

}  // namespace hslam

#endif  // HSLAM_CORE_G2O_IO_H_
