#include "core/trajectory_io.h"

#include <gtest/gtest.h>

#include <string>
#include <utility>
#include <vector>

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

// A value of any size is written whole (a 160-character line buffer cut 1e308 before).
TEST(TrajectoryIoTest, HugeValuesAreWrittenWhole) {
  const Trajectory trajectory = {{1e308, Pose2(-1.5e300, 2, 0.5)}, {2.0, Pose2(1, 2, 0)}};
  const std::string text = FormatTumTrajectory(trajectory);
  EXPECT_EQ(text.find('\n', text.find('\n') + 1), text.find("\n2.000000 "));
  EXPECT_NE(text.find(" 0.247403959 0.968912422\n2.000000 1.000000 2.000000 0 0 0 "),
            std::string::npos)
      << text;
}

TEST(TrajectoryIoTest, AbsurdValuesAreRefusedNamingFileAndLine) {
  testing::TemporaryDirectory dir;
  for (const auto& [line, reason] : std::vector<std::pair<std::string, std::string>>{
           {"1e308 0 0 0 0 0 0 1", "time stamp 1e+308 s is beyond the year 2100"},
           {"4200000000 0 0 0 0 0 0 1", "beyond the year 2100"},
           {"1 2e7 0 0 0 0 0 1", "coordinate 2e+07 m is beyond 1e7 m"},
           {"1 0 0 -3e7 0 0 0 1", "coordinate -3e+07 m is beyond 1e7 m"},
           {"1 0 0 0 0 0 0 0", "quaternion of norm 0"},
           // A relations line "t1 t2 x y z roll pitch yaw" read as a pose.
           {"1 0 0.5 0.1 0 0 0 0.3",
            "not a unit quaternion (not a TUM pose: a relations file?)"}}) {
    testing::WriteTextFile(dir.File("bad.tum"), "0 0 0 0 0 0 0 1\n" + line + "\n");
    Trajectory trajectory;
    const Status status = ReadTumTrajectory(dir.File("bad.tum"), &trajectory);
    EXPECT_EQ(status.code(), Status::Code::kInvalidInput) << line;
    EXPECT_EQ(status.message().rfind(dir.File("bad.tum") + ":2: ", 0), 0u) << status.message();
    EXPECT_NE(status.message().find(reason), std::string::npos) << status.message();
  }
}

}  // namespace
}  // namespace hslam
