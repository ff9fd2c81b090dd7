#include "bag/transform_tree.h"

namespace hslam::bag {

std::string TransformTree::Normalized(const std::string& frame) {
  return !frame.empty() && frame[0] == '/' ? frame.substr(1) : frame;
}

void TransformTree::Set(const std::string& parent, const std::string& child,
                        const Pose2& T_parent_child) {
  const std::string p = Normalized(parent), c = Normalized(child);
  if (p == c) return;
  edges_[c] = Edge{p, T_parent_child};
}

std::optional<Pose2> TransformTree::Lookup(const std::string& parent,
                                           const std::string& child) const {
  const std::string target = Normalized(parent);
  std::string frame = Normalized(child);
  Pose2 T_frame_child;  // identity
  // A chain longer than the tree has edges is a loop (a malformed tree).
  for (std::size_t steps = 0; steps <= edges_.size(); ++steps) {
    if (frame == target) return T_frame_child;
    const auto edge = edges_.find(frame);
    if (edge == edges_.end()) return std::nullopt;
    T_frame_child = edge->second.T_parent_child * T_frame_child;
    frame = edge->second.parent;
  }
  return std::nullopt;
}

std::vector<std::string> TransformTree::Edges() const {
  std::vector<std::string> edges;
  for (const auto& [child, edge] : edges_) edges.push_back(edge.parent + " -> " + child);
  return edges;
}

}  // namespace hslam::bag
