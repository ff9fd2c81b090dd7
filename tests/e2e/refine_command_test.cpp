// `hslam refine` end to end (offline map refinement, design §9): the back end alone over
// a simulated office run mapped by `hslam map --method hybrid`; its outputs, its accuracy
// against the run's, the loop search switched off, and bad run folders.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "core/g2o_io.h"
#include "core/trajectory_io.h"
#include "evaluation/trajectory_metrics.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;
using testing::WriteTextFile;

int CountLines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

// A value of report.json (a number, a string with its quotes, true/false), as text.
std::string ReportValue(const std::string& report, const std::string& key) {
  const size_t at = report.find("\"" + key + "\": ");
  if (at == std::string::npos) return "";
  const size_t begin = at + key.size() + 4;
  return report.substr(begin, report.find_first_of(",\n", begin) - begin);
}

int LoopEdges(const G2oGraph& graph) {
  return static_cast<int>(
      std::count_if(graph.edges.begin(), graph.edges.end(),
                    [](const G2oGraph::Edge& e) { return std::abs(e.to - e.from) != 1; }));
}

double AteRmse(const std::string& trajectory_path, const Trajectory& truth) {
  Trajectory trajectory;
  EXPECT_TRUE(ReadTumTrajectory(trajectory_path, &trajectory).ok()) << trajectory_path;
  return evaluation::ComputeAte(trajectory, truth).position_error_m.rmse;
}

// One simulated office run and its hybrid map, shared by the tests (the map takes a while).
class RefineCommandTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<TemporaryDirectory>();
    std::string err;
    ASSERT_EQ(
        RunHslam("simulate --world office --seed 1 --out " + dir_->File("sim"), nullptr, &err), 0)
        << err;
    ASSERT_EQ(RunHslam("map " + dir_->File("sim/log.clf") +
                           " --method hybrid --particles 20 --quiet --out " + dir_->File("run"),
                       nullptr, &err),
              0)
        << err;
  }
  static void TearDownTestSuite() { dir_.reset(); }

  void SetUp() override {
    ASSERT_TRUE(ReadTumTrajectory(dir_->File("sim/groundtruth.tum"), &truth_).ok());
    ASSERT_TRUE(ReadG2o(dir_->File("run/graph.g2o"), &earlier_graph_).ok());
  }

  static std::string Log() { return dir_->File("sim/log.clf"); }
  static std::string Run() { return dir_->File("run"); }
  // A copy of the earlier run in a fresh folder, to break.
  static std::string CopyOfRun(const std::string& name) {
    const std::string copy = dir_->File(name);
    std::filesystem::copy(Run(), copy, std::filesystem::copy_options::recursive);
    return copy;
  }
  // Exit code 2, one line on stderr containing `needle`, and no output folder.
  static void ExpectOneLineError(const std::string& arguments, const std::string& out_dir,
                                 const std::string& needle) {
    std::string out, err;
    EXPECT_EQ(RunHslam(arguments + " --out " + out_dir, &out, &err), 2) << arguments << "\n" << err;
    EXPECT_EQ(CountLines(err), 1) << err;
    EXPECT_NE(err.find(needle), std::string::npos) << "expected '" << needle << "' in: " << err;
    EXPECT_FALSE(std::filesystem::exists(out_dir)) << out_dir;
  }

  static std::unique_ptr<TemporaryDirectory> dir_;
  Trajectory truth_;
  G2oGraph earlier_graph_;
};

std::unique_ptr<TemporaryDirectory> RefineCommandTest::dir_;

TEST_F(RefineCommandTest, RefinesTheRunWithoutMakingItWorse) {
  std::string out, err;
  const std::string refined = dir_->File("refined");
  ASSERT_EQ(RunHslam("refine " + Run() + " --log " + Log() + " --out " + refined, &out, &err), 0)
      << err;
  EXPECT_NE(out.find("keyframes of " + Run() + " refined"), std::string::npos) << out;
  EXPECT_NE(out.find("refine: keyframes "), std::string::npos) << out;
  for (const char* name : {"trajectory.tum", "map.pgm", "map.yaml", "map.png", "report.json",
                           "graph.g2o", "keyframes.tum"})
    EXPECT_TRUE(std::filesystem::is_regular_file(refined + "/" + name)) << name;

  Trajectory trajectory;
  ASSERT_TRUE(ReadTumTrajectory(refined + "/trajectory.tum", &trajectory).ok());
  EXPECT_EQ(trajectory.size(), truth_.size());  // one pose per scan of the log
  const double earlier_ate = AteRmse(Run() + "/trajectory.tum", truth_);
  const double refined_ate = AteRmse(refined + "/trajectory.tum", truth_);
  std::printf("ATE rmse: hybrid %.4f m, refined %.4f m\n", earlier_ate, refined_ate);
  EXPECT_LE(refined_ate, earlier_ate + 0.05);

  G2oGraph graph;
  ASSERT_TRUE(ReadG2o(refined + "/graph.g2o", &graph).ok());
  EXPECT_EQ(graph.vertices.size(), earlier_graph_.vertices.size());
  EXPECT_GT(LoopEdges(graph), 0);  // the office run closes loops, and refine finds them again
  Trajectory keyframes;
  ASSERT_TRUE(ReadTumTrajectory(refined + "/keyframes.tum", &keyframes).ok());
  EXPECT_EQ(keyframes.size(), graph.vertices.size());

  const std::string report = ReadTextFile(refined + "/report.json");
  EXPECT_EQ(ReportValue(report, "method"), "\"refine\"");
  EXPECT_EQ(ReportValue(report, "partial"), "false");
  EXPECT_EQ(ReportValue(report, "scans_processed"), std::to_string(truth_.size()));
  EXPECT_EQ(ReportValue(report, "keyframes"), std::to_string(graph.vertices.size()));
  EXPECT_EQ(ReportValue(report, "accepted"), std::to_string(LoopEdges(graph)));
  EXPECT_EQ(ReportValue(report, "earlier_loops"), std::to_string(LoopEdges(earlier_graph_)));

  // A refined run can be refined again; --quiet prints nothing.
  ASSERT_EQ(RunHslam("refine " + refined + " --log " + Log() + " --quiet --out " +
                         dir_->File("refined_twice"),
                     &out, &err),
            0)
      << err;
  EXPECT_EQ(out, "");
  EXPECT_EQ(err, "");
  EXPECT_LE(AteRmse(dir_->File("refined_twice/trajectory.tum"), truth_), earlier_ate + 0.05);
}

TEST_F(RefineCommandTest, WithoutLoopSearchKeepsTheEarlierPoses) {
  std::string out, err;
  const std::string refined = dir_->File("no_loops");
  ASSERT_EQ(RunHslam("refine " + Run() + " --log " + Log() +
                         " --quiet --set backend.loop.max_candidates=0 --set "
                         "backend.drift.enabled=false --out " +
                         refined,
                     &out, &err),
            0)
      << err;
  G2oGraph graph;
  ASSERT_TRUE(ReadG2o(refined + "/graph.g2o", &graph).ok());
  EXPECT_EQ(LoopEdges(graph), 0);
  EXPECT_EQ(graph.vertices.size(), earlier_graph_.vertices.size());
  EXPECT_EQ(static_cast<int>(graph.edges.size()),
            static_cast<int>(earlier_graph_.vertices.size()) - 1);
  // Nothing to optimise: the keyframes keep their poses, so every scan keeps its place.
  Trajectory earlier, trajectory;
  ASSERT_TRUE(ReadTumTrajectory(Run() + "/trajectory.tum", &earlier).ok());
  ASSERT_TRUE(ReadTumTrajectory(refined + "/trajectory.tum", &trajectory).ok());
  ASSERT_EQ(trajectory.size(), earlier.size());
  for (size_t k = 0; k < earlier.size(); ++k) {
    ASSERT_NEAR(trajectory[k].time_s, earlier[k].time_s, 1e-9) << k;
    ASSERT_TRUE(testing::PoseNear(trajectory[k].pose, earlier[k].pose, 1e-5, 1e-5)) << k;
  }
  const std::string report = ReadTextFile(refined + "/report.json");
  EXPECT_EQ(ReportValue(report, "accepted"), "0");
  EXPECT_EQ(ReportValue(report, "loop_candidates"), "0");
}

TEST_F(RefineCommandTest, BadInputIsOneLineAndWritesNothing) {
  const std::string out_dir = dir_->File("never");
  for (const char* name : {"keyframes.tum", "graph.g2o", "trajectory.tum"}) {
    const std::string broken = CopyOfRun(std::string("without_") + name);
    std::filesystem::remove(broken + "/" + name);
    ExpectOneLineError("refine " + broken + " --log " + Log(), out_dir, broken + "/" + name);
  }

  // Keyframe times half a scan period (10 Hz) off the log's scans.
  Trajectory keyframes;
  ASSERT_TRUE(ReadTumTrajectory(Run() + "/keyframes.tum", &keyframes).ok());
  ASSERT_GT(keyframes.size(), 2u);
  for (StampedPose& keyframe : keyframes) keyframe.time_s += 0.05;
  const std::string shifted = CopyOfRun("shifted");
  ASSERT_TRUE(WriteTumTrajectory(shifted + "/keyframes.tum", keyframes).ok());
  ExpectOneLineError("refine " + shifted + " --log " + Log(), out_dir,
                     shifted + "/keyframes.tum: keyframe 0");

  // Keyframe times ten periods off: each names another scan, placed elsewhere.
  for (StampedPose& keyframe : keyframes) keyframe.time_s += 0.95;
  const std::string other_scans = CopyOfRun("other_scans");
  ASSERT_TRUE(WriteTumTrajectory(other_scans + "/keyframes.tum", keyframes).ok());
  ExpectOneLineError("refine " + other_scans + " --log " + Log(), out_dir,
                     other_scans + "/keyframes.tum: keyframe ");

  // One keyframe fewer than the graph's vertices.
  keyframes.pop_back();
  for (StampedPose& keyframe : keyframes) keyframe.time_s -= 1.0;
  const std::string short_run = CopyOfRun("short");
  ASSERT_TRUE(WriteTumTrajectory(short_run + "/keyframes.tum", keyframes).ok());
  ExpectOneLineError("refine " + short_run + " --log " + Log(), out_dir,
                     short_run + "/graph.g2o: ");

  // A graph without its sequential edge 0 -> 1.
  G2oGraph graph = earlier_graph_;
  graph.edges.erase(
      std::remove_if(graph.edges.begin(), graph.edges.end(),
                     [](const G2oGraph::Edge& e) { return e.from == 0 && e.to == 1; }),
      graph.edges.end());
  const std::string unjoined = CopyOfRun("unjoined");
  ASSERT_TRUE(WriteG2o(unjoined + "/graph.g2o", graph).ok());
  ExpectOneLineError("refine " + unjoined + " --log " + Log(), out_dir,
                     unjoined + "/graph.g2o: no sequential edge 0 -> 1");

  // A malformed keyframes file names its line.
  const std::string malformed = CopyOfRun("malformed");
  WriteTextFile(malformed + "/keyframes.tum", "1.0 2.0 three\n");
  ExpectOneLineError("refine " + malformed + " --log " + Log(), out_dir,
                     malformed + "/keyframes.tum:1");

  ExpectOneLineError("refine " + Run() + " --log " + Log() + " --set backend.no_such_key=1",
                     out_dir, "backend.no_such_key");
  ExpectOneLineError("refine " + Run() + " --log " + dir_->File("missing.clf"), out_dir,
                     "missing.clf");
  ExpectOneLineError("refine " + dir_->File("no_such_run") + " --log " + Log(), out_dir,
                     "no_such_run/keyframes.tum");
  ExpectOneLineError("refine " + Run(), out_dir, "--log");
}

}  // namespace
}  // namespace hslam
