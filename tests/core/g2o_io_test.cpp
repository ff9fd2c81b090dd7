#include "core/g2o_io.h"

#include <gtest/gtest.h>

#include <algorithm>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

TEST(G2oIoTest, RoundTripKeepsVerticesEdgesAndInformation) {
  G2oGraph graph;
  for (int i = 0; i < 4; ++i) graph.vertices.push_back({i, Pose2(i * 1.5, 0.2 * i, 0.3 * i)});
  graph.fixed.push_back(0);
  G2oGraph::Edge edge;
  edge.from = 0;
  edge.to = 3;
  edge.measurement = Pose2(4.4, 0.5, 0.9);
  edge.information << 100, 2, 3, 2, 200, 5, 3, 5, 1000;
  graph.edges.push_back(edge);
  testing::TemporaryDirectory dir;
  ASSERT_TRUE(WriteG2o(dir.File("g.g2o"), graph).ok());
  G2oGraph read;
  const Status status = ReadG2o(dir.File("g.g2o"), &read);
  ASSERT_TRUE(status.ok()) << status.message();
  ASSERT_EQ(read.vertices.size(), 4u);
  ASSERT_EQ(read.edges.size(), 1u);
  ASSERT_EQ(read.fixed, std::vector<int>{0});
  EXPECT_TRUE(testing::PoseNear(read.vertices[2].pose, graph.vertices[2].pose, 1e-9, 1e-9));
  EXPECT_EQ(read.edges[0].from, 0);
  EXPECT_EQ(read.edges[0].to, 3);
  EXPECT_TRUE(testing::PoseNear(read.edges[0].measurement, edge.measurement, 1e-9, 1e-9));
  EXPECT_TRUE(read.edges[0].information.isApprox(edge.information, 1e-9));
}

TEST(G2oIoTest, RejectsMalformedGraphs) {
  testing::TemporaryDirectory dir;
  const auto expect_error = [&](const std::string& text, const std::string& needle) {
    testing::WriteTextFile(dir.File("x.g2o"), text);
    G2oGraph graph;
    const Status status = ReadG2o(dir.File("x.g2o"), &graph);
    ASSERT_FALSE(status.ok()) << text;
    EXPECT_NE(status.message().find(needle), std::string::npos) << status.message();
  };
  expect_error("VERTEX_SE2 0 0 0\n", "x.g2o:1:");
  expect_error("VERTEX_SE2 0 0 0 0\nEDGE_SE2 0 1 1 0 0 1 0 0 1 0 1\n", "x.g2o:2:");
  expect_error("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 0 1 0 0\n", "duplicate vertex");
  expect_error("VERTEX_SE3:QUAT 0 0 0 0 0 0 0 1\n", "unsupported");
  expect_error("VERTEX_SE2 0 0 0 0\nVERTEX_SE2 1 1 0 0\nEDGE_SE2 0 1 1 0 0 -5 0 0 1 0 1\n",
               "positive semi-definite");
  expect_error("", "no vertices");
}

// Found by fuzz/g2o_io_fuzzer: an unknown tag holding a carriage return was quoted raw, so
// the error was not one line.
TEST(G2oIoTest, ErrorsStayOneLine) {
  testing::TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("x.g2o"), "VERTEX_SE2 0 0 0 0\nVER\rTEX 1 2 3 4\n");
  G2oGraph graph;
  const Status status = ReadG2o(dir.File("x.g2o"), &graph);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.message().find("x.g2o:2: unsupported g2o element 'VER\\x0dTEX'"),
            std::string::npos)
      << status.message();
  EXPECT_EQ(status.message().find_first_of("\r\n"), std::string::npos) << status.message();
}

TEST(G2oIoTest, HugeValuesAreWrittenWholeAndReadBackRefused) {
  G2oGraph graph;
  graph.vertices = {{0, Pose2(0, 0, 0)}, {1, Pose2(-1e300, 1e300, 0)}};
  G2oGraph::Edge edge;
  edge.from = 0;
  edge.to = 1;
  edge.measurement = Pose2(1e300, 0, 0);
  edge.information = Eigen::Matrix3d::Identity() * 1e300;
  graph.edges = {edge};
  const std::string text = FormatG2o(graph);
  // Each line whole: the edge ends with its last information value.
  EXPECT_NE(text.find(" 1e+300 0 1e+300\n"), std::string::npos) << text.substr(text.size() - 80);
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3);
  testing::TemporaryDirectory dir;
  ASSERT_TRUE(WriteG2o(dir.File("huge.g2o"), graph).ok());
  G2oGraph read;
  const Status status = ReadG2o(dir.File("huge.g2o"), &read);
  EXPECT_EQ(status.message(), dir.File("huge.g2o") + ":2: vertex beyond 1e7 m");
}

}  // namespace
}  // namespace hslam
