#include "core/trajectory_io.h"

#include <gtest/gtest.h>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

TEST(TrajectoryIoTest, TumRoundTripKeepsPosesAndTimes) {
  testing::TemporaryDirectory dir;
  Trajectory written;
  for (int i = 0; i < 50; ++i)
    written.push_back({1000.0 + 0.2 * i, Pose2(0.1 * i, -0.05 * i * i, -3.0 + 0.13 * i)});
  ASSERT_TRUE(WriteTumTrajectory(dir.File("t.tum"), written).ok());
  Trajectory read;
  const Status status = ReadTumTrajectory(dir.File("t.tum"), &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(read.size(), written.size());
  for (size_t i = 0; i < read.size(); ++i) {
    EXPECT_NEAR(read[i].time_s, written[i].time_s, 1e-6);
    EXPECT_TRUE(testing::PoseNear(read[i].pose, written[i].pose, 1e-6, 1e-8));
  }
}

TEST(TrajectoryIoTest, ReadsYawFromGeneralQuaternion) {
  testing::TemporaryDirectory dir;
  // 90 degrees about z.
  testing::WriteTextFile(dir.File("q.tum"), "# comment\n5.0 1 2 0 0 0 0.7071068 0.7071068\n");
  Trajectory read;
  ASSERT_TRUE(ReadTumTrajectory(dir.File("q.tum"), &read).ok());
  ASSERT_EQ(read.size(), 1u);
  EXPECT_NEAR(read[0].pose.yaw, M_PI / 2.0, 1e-6);
}

TEST(TrajectoryIoTest, BadLinesNameFileAndLine) {
  testing::TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("bad.tum"), "1 0 0 0 0 0 0 1\n2 0 0 0 0 0 1\n");
  Trajectory read;
  Status status = ReadTumTrajectory(dir.File("bad.tum"), &read);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("bad.tum:2:"), std::string::npos) << status.message();

  testing::WriteTextFile(dir.File("nan.tum"), "1 0 nan 0 0 0 0 1\n");
  status = ReadTumTrajectory(dir.File("nan.tum"), &read);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("nan.tum:1:"), std::string::npos) << status.message();

  testing::WriteTextFile(dir.File("empty.tum"), "");
  EXPECT_FALSE(ReadTumTrajectory(dir.File("empty.tum"), &read).ok());
  EXPECT_FALSE(ReadTumTrajectory(dir.File("missing.tum"), &read).ok());
}

}  // namespace
}  // namespace hslam
