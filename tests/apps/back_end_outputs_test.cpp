// The back end's files of a hybrid run: written, read back, and refused when they do not
// describe one graph.
#include "apps/back_end_outputs.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "tests/testing/synthetic_room.h"
#include "tests/testing/test_support.h"

namespace hslam::apps {
namespace {

using testing::PoseNear;
using testing::TemporaryDirectory;
using testing::WriteTextFile;

constexpr const char* kKeyframes =
    "# timestamp x y z qx qy qz qw\n"
    "1.0 0 0 0 0 0 0 1\n"
    "1.5 0.5 0 0 0 0 0 1\n"
    "2.0 1.0 0 0 0 0 0 1\n";
constexpr const char* kVertices =
    "VERTEX_SE2 0 0 0 0\n"
    "VERTEX_SE2 1 0.5 0 0\n"
    "VERTEX_SE2 2 1.0 0 0\n";
const std::string kInformation = " 100 0 0 100 0 400\n";

std::string Edge(int from, int to, const std::string& information = kInformation) {
  return "EDGE_SE2 " + std::to_string(from) + " " + std::to_string(to) + " 0.5 0 0" + information;
}

// Reads a run folder holding these two files; the error message, or "" on success.
std::string ReadError(const std::string& keyframes, const std::string& graph,
                      BackEndRecord* record = nullptr) {
  TemporaryDirectory dir;
  WriteTextFile(dir.File("keyframes.tum"), keyframes);
  WriteTextFile(dir.File("graph.g2o"), graph);
  BackEndRecord local;
  const Status status = ReadBackEndOutputs(dir.path(), record != nullptr ? record : &local);
  if (status.ok()) return "";
  EXPECT_EQ(status.code(), Status::Code::kInvalidInput);
  // The reason names the folder's file, after the folder itself.
  EXPECT_EQ(status.message().rfind(dir.path() + "/", 0), 0u) << status.message();
  return status.message().substr(dir.path().size() + 1);
}

TEST(BackEndOutputsTest, WrittenOutputsReadBack) {
  std::vector<LaserScan> scans;
  const std::vector<Pose2> poses = {Pose2(0, 0, 0), Pose2(0.5, 0.1, 0.2), Pose2(1.0, 0.2, 0.4)};
  for (std::size_t i = 0; i < poses.size(); ++i) {
    scans.push_back(testing::RoomScan(poses[i], Pose2(), 181, -M_PI / 2, M_PI / 180));
    scans.back().time_s = 10.0 + 0.5 * static_cast<double>(i);
  }
  backend::BackEndOptions options;
  options.loop.max_candidates = 0;
  backend::BackEnd back_end(options);
  for (std::size_t i = 0; i < poses.size(); ++i)
    ASSERT_TRUE(back_end
                    .AddKeyframe(scans[i], static_cast<int>(i),
                                 i == 0 ? poses[0] : poses[i - 1].Inverse() * poses[i])
                    .ok());
  TemporaryDirectory dir;
  ASSERT_TRUE(WriteBackEndOutputs(dir.path(), back_end).ok());

  BackEndRecord record;
  ASSERT_TRUE(ReadBackEndOutputs(dir.path(), &record).ok());
  ASSERT_EQ(record.keyframes.size(), poses.size());
  ASSERT_EQ(record.sequential.size(), poses.size() - 1);
  EXPECT_TRUE(record.loops.empty());
  for (std::size_t i = 0; i < poses.size(); ++i) {
    EXPECT_NEAR(record.keyframes[i].time_s, scans[i].time_s, 1e-6);
    EXPECT_TRUE(PoseNear(record.keyframes[i].pose, back_end.poses()[i], 1e-6, 1e-6));
  }
  for (std::size_t i = 0; i + 1 < poses.size(); ++i) {
    const backend::PoseGraphEdge& read = record.sequential[i];
    const backend::PoseGraphEdge& written = back_end.graph().edge(static_cast<int>(i));
    EXPECT_EQ(read.from, static_cast<int>(i));
    EXPECT_EQ(read.to, static_cast<int>(i) + 1);
    EXPECT_EQ(read.kind, backend::PoseGraphEdge::kSequential);
    EXPECT_TRUE(PoseNear(read.T_from_to, written.T_from_to, 1e-8, 1e-8));
    EXPECT_TRUE(read.information.isApprox(written.information, 1e-6));
  }
}

TEST(BackEndOutputsTest, SplitsSequentialAndLoopEdges) {
  BackEndRecord record;
  ASSERT_EQ(ReadError(kKeyframes, kVertices + Edge(1, 2) + Edge(0, 2) + Edge(0, 1), &record), "");
  ASSERT_EQ(record.sequential.size(), 2u);
  EXPECT_EQ(record.sequential[0].from, 0);
  EXPECT_EQ(record.sequential[1].from, 1);
  ASSERT_EQ(record.loops.size(), 1u);
  EXPECT_EQ(record.loops[0].kind, backend::PoseGraphEdge::kLoop);
  EXPECT_EQ(record.loops[0].to, 2);
  EXPECT_NEAR(record.loops[0].information(2, 2), 400.0, 1e-9);
}

TEST(BackEndOutputsTest, RefusesFilesThatAreNotOneGraph) {
  const std::string sequential = Edge(0, 1) + Edge(1, 2);
  const std::string too_few =
      ReadError(kKeyframes, "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0.5 0 0\n" + Edge(0, 1));
  EXPECT_EQ(too_few.rfind("graph.g2o: 2 vertices, but ", 0), 0u) << too_few;
  EXPECT_NE(too_few.find("/keyframes.tum has 3 keyframes"), std::string::npos) << too_few;
  EXPECT_EQ(ReadError(kKeyframes, "VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 0.5 0 0\nVERTEX_SE2 5 1 0 0\n" +
                                      Edge(0, 1)),
            "graph.g2o: vertex 5 is not a keyframe id (0..2)");
  EXPECT_EQ(ReadError(kKeyframes, kVertices + Edge(0, 1)), "graph.g2o: no sequential edge 1 -> 2");
  EXPECT_EQ(ReadError(kKeyframes, kVertices + sequential + Edge(0, 1)),
            "graph.g2o: two sequential edges 0 -> 1");
  EXPECT_EQ(ReadError(kKeyframes, kVertices + Edge(0, 1) + Edge(2, 1)),
            "graph.g2o: edge 2 -> 1 runs backwards (sequential edges go from keyframe i-1 to i)");
  EXPECT_EQ(ReadError(kKeyframes, kVertices + sequential + Edge(2, 2)),
            "graph.g2o: edge 2 -> 2 joins a node to itself");
  EXPECT_EQ(ReadError(kKeyframes, kVertices + Edge(0, 1, " 100 0 0 100 0 0\n") + Edge(1, 2)),
            "graph.g2o: edge 0 -> 1: information matrix is not positive definite");
  EXPECT_EQ(ReadError("1.0 0 0 0 0 0 0 1\n1.0 0.5 0 0 0 0 0 1\n", kVertices + sequential),
            "keyframes.tum: keyframe 1 (t 1.000000) is not after keyframe 0 (t 1.000000)");
  EXPECT_NE(ReadError("# only a comment\n", kVertices + sequential).find("keyframes.tum: "),
            std::string::npos);
  EXPECT_NE(ReadError(kKeyframes, "VERTEX_SE2 0 0 0\n").find("graph.g2o:1: "), std::string::npos);
}

}  // namespace
}  // namespace hslam::apps
