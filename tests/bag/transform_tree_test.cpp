#include "bag/transform_tree.h"

#include <gtest/gtest.h>

namespace hslam::bag {
namespace {

TEST(TransformTreeTest, ComposesAChainOfParents) {
  TransformTree tree;
  tree.Set("base_link", "mount", Pose2(1.0, 0.0, M_PI / 2));
  tree.Set("/mount", "laser", Pose2(0.5, 0.0, 0.0));  // a leading '/' is the same frame
  const auto T = tree.Lookup("base_link", "laser");
  ASSERT_TRUE(T.has_value());
  EXPECT_NEAR(T->x, 1.0, 1e-12);
  EXPECT_NEAR(T->y, 0.5, 1e-12);
  EXPECT_NEAR(T->yaw, M_PI / 2, 1e-12);
  const auto self = tree.Lookup("laser", "/laser");
  ASSERT_TRUE(self.has_value());
  EXPECT_EQ(self->x, 0.0);
}

TEST(TransformTreeTest, AFrameThatDoesNotReachTheParentHasNoTransform) {
  TransformTree tree;
  tree.Set("odom", "base_link", Pose2(3, 4, 0));
  EXPECT_FALSE(tree.Lookup("base_link", "laser").has_value());
  EXPECT_FALSE(tree.Lookup("base_link", "odom").has_value());  // only child -> parent
  tree.Set("a", "b", Pose2());
  tree.Set("b", "a", Pose2());  // a loop ends the walk
  EXPECT_FALSE(tree.Lookup("base_link", "a").has_value());
  EXPECT_EQ(tree.Edges().size(), 3u);
}

}  // namespace
}  // namespace hslam::bag
