#ifndef HSLAM_BAG_TRANSFORM_TREE_H_
#define HSLAM_BAG_TRANSFORM_TREE_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/pose2.h"

namespace hslam::bag {

// The planar part of a bag's /tf_static and /tf transforms, as a tree of frames: each
// child frame has one parent (tf2's rule) and the pose of the child in it. Used for the
// laser's mounting on the robot, which may pass through intermediate frames
// (base_link <- laser_mount <- laser). Frame names are taken without a leading '/'.
class TransformTree {
 public:
  // Sets (or replaces) T_parent_child. A transform onto its own frame is ignored.
  void Set(const std::string& parent, const std::string& child, const Pose2& T_parent_child);

  // T_parent_child through the tree (the child's chain of parents up to `parent`);
  // empty when `child` does not reach `parent`. A frame is its own identity.
  std::optional<Pose2> Lookup(const std::string& parent, const std::string& child) const;

  // "parent -> child" for every edge, for error messages.
  std::vector<std::string> Edges() const;
  bool empty() const { return edges_.empty(); }

  static std::string Normalized(const std::string& frame);

 private:
  struct Edge {
    std::string parent;
    Pose2 T_parent_child;
  };
  std::map<std::string, Edge> edges_;  // by child frame
};

}  // namespace hslam::bag

#endif  // HSLAM_BAG_TRANSFORM_TREE_H_
