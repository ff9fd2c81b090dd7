// `hslam compare` end to end: on a simulated office run against its ground truth (with and
// without the hybrid method and its loop closures), on the shared Intel log against its
// relations (the numbers must be those of `hslam evaluate`), on bad input (exit 2, nothing
// run) and with a failing run (exit 1, the others reported).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <string>
#include <vector>

#include "core/trajectory_io.h"
#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::JsonNumber;
using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;

// Where the entry of run `name` starts in table.json.
size_t RunEntry(const std::string& table, const std::string& name) {
  return table.find("\"name\": \"" + name + "\"");
}

void ExpectDecodablePng(const std::string& path) {
  const cv::Mat image = cv::imread(path, cv::IMREAD_COLOR);
  ASSERT_FALSE(image.empty()) << path;
  EXPECT_EQ(image.cols, 1600) << path;
  EXPECT_GT(image.rows, 400) << path;
}

// A robot driving along x through a 10 m x 4 m box, scanning its walls with a RAWLASER1
// (no pose in the laser line) and, when `with_odometry`, reporting ODOM.
std::string CorridorLog(int scans, bool with_odometry) {
  std::string text;
  for (int i = 0; i < scans; ++i) {
    const double x = 1.0 + 0.05 * i;
    const std::string t = std::to_string(10.0 + 0.1 * i);
    if (with_odometry) text += "ODOM " + std::to_string(x) + " 2 0 0.5 0 0 " + t + " h " + t + "\n";
    text += "RAWLASER1 0 -1.5707963 3.1415926 0.0174533 30 0.01 0 181";
    for (int b = 0; b <= 180; ++b)
      text += " " + std::to_string(testing::CorridorRange(x, -M_PI / 2 + b * M_PI / 180));
    text += " 0 " + t + " h " + t + "\n";
  }
  return text;
}

Trajectory CorridorTruth(int scans) {
  Trajectory truth;
  for (int i = 0; i < scans; ++i) truth.push_back({10.0 + 0.1 * i, Pose2(1.0 + 0.05 * i, 2, 0)});
  return truth;
}

TEST(CompareCommandTest, SimulatedOfficeAgainstGroundTruth) {
  TemporaryDirectory dir;
  std::string out, err;
  ASSERT_EQ(RunHslam("simulate --world office --seed 1 --out " + dir.File("sim"), &out, &err), 0)
      << err;
  const std::string compare = dir.File("compare");
  ASSERT_EQ(RunHslam("compare " + dir.File("sim/log.clf") + " --groundtruth " +
                         dir.File("sim/groundtruth.tum") +
                         " --methods odometry,psm --jobs 2 --out " + compare,
                     &out, &err),
            0)
      << err;
  const std::string table_md = ReadTextFile(compare + "/table.md");
  EXPECT_NE(table_md.find("| method |"), std::string::npos) << table_md;
  EXPECT_NE(table_md.find("| odometry |"), std::string::npos) << table_md;
  EXPECT_NE(table_md.find("| psm |"), std::string::npos) << table_md;
  EXPECT_NE(out.find("| psm |"), std::string::npos) << out;  // the table is printed too

  const std::string table = ReadTextFile(compare + "/table.json");
  const size_t odometry = RunEntry(table, "odometry");
  const size_t psm = RunEntry(table, "psm");
  ASSERT_NE(odometry, std::string::npos) << table;
  ASSERT_NE(psm, std::string::npos) << table;
  const double odometry_ate = JsonNumber(table, {"ate", "position_m", "rmse"}, odometry);
  const double psm_ate = JsonNumber(table, {"ate", "position_m", "rmse"}, psm);
  EXPECT_LT(psm_ate, odometry_ate);
  EXPECT_LT(psm_ate, 0.5);
  EXPECT_GT(odometry_ate, 2.0);  // +10 % left-wheel error
  EXPECT_GT(JsonNumber(table, {"rpe", "translation_m", "count"}, psm), 100);
  EXPECT_GT(JsonNumber(table, {"wall_time_s"}, psm), 0.0);
  EXPECT_GT(JsonNumber(table, {"peak_memory_mib"}, psm), 1.0);
  EXPECT_GT(JsonNumber(table, {"ms_per_scan", "mean"}, psm), 0.0);

  ExpectDecodablePng(compare + "/trajectories.png");
  ExpectDecodablePng(compare + "/errors.png");
  for (const char* run : {"odometry", "psm"})
    EXPECT_TRUE(std::filesystem::exists(compare + "/runs/" + run + "/trajectory.tum")) << run;
}

// The hybrid run's back end shows in the tables (keyframes, loop closures as its
// report.json counts them), its map is under trajectories.png, and --set reaches each run.
TEST(CompareCommandTest, HybridRowsHaveLoopClosuresAndItsMapIsUnderThePlot) {
  TemporaryDirectory dir;
  std::string out, err;
  ASSERT_EQ(RunHslam("simulate --world office --seed 1 --out " + dir.File("sim"), &out, &err), 0)
      << err;
  const std::string compare = dir.File("compare");
  ASSERT_EQ(RunHslam("compare " + dir.File("sim/log.clf") + " --groundtruth " +
                         dir.File("sim/groundtruth.tum") +
                         " --methods odometry,hybrid --set frontend.particles.count=20 --jobs 2 "
                         "--quiet --out " +
                         compare,
                     &out, &err),
            0)
      << err;
  const std::string run_report = ReadTextFile(compare + "/runs/hybrid/report.json");
  EXPECT_EQ(JsonNumber(run_report, {"particles"}), 20) << run_report;  // --set passed on
  const double keyframes = JsonNumber(run_report, {"keyframes"});
  const double accepted = JsonNumber(run_report, {"loop_closures", "accepted"});
  const double rejected = JsonNumber(run_report, {"loop_closures", "rejected"});
  EXPECT_GT(keyframes, 50) << run_report;
  EXPECT_GT(accepted, 0) << run_report;  // the office has loops

  const std::string table = ReadTextFile(compare + "/table.json");
  const size_t hybrid = RunEntry(table, "hybrid");
  const size_t odometry = RunEntry(table, "odometry");
  ASSERT_NE(hybrid, std::string::npos) << table;
  EXPECT_NE(table.find("\"map_from\": \"hybrid\""), std::string::npos) << table;
  EXPECT_NE(table.find("\"frontend.particles.count=20\""), std::string::npos) << table;
  EXPECT_EQ(JsonNumber(table, {"keyframes"}, hybrid), keyframes);
  EXPECT_EQ(JsonNumber(table, {"loop_closures", "accepted"}, hybrid), accepted);
  EXPECT_EQ(JsonNumber(table, {"loop_closures", "rejected"}, hybrid), rejected);
  EXPECT_EQ(JsonNumber(table, {"keyframes"}, odometry), 0);
  const double hybrid_ate = JsonNumber(table, {"ate", "position_m", "rmse"}, hybrid);
  EXPECT_LT(hybrid_ate, 0.3);
  EXPECT_LT(hybrid_ate, JsonNumber(table, {"ate", "position_m", "rmse"}, odometry) / 10);

  const std::string table_md = ReadTextFile(compare + "/table.md");
  EXPECT_NE(table_md.find("| keyframes | loop closures acc/rej |"), std::string::npos) << table_md;
  const auto count = [](double value) { return std::to_string(static_cast<int>(value)); };
  EXPECT_NE(table_md.find(" | " + count(keyframes) + " | " + count(accepted) + " / " +
                          count(rejected) + " |\n"),
            std::string::npos)
      << table_md;
  EXPECT_NE(table_md.find("| — | — |\n"), std::string::npos) << table_md;  // odometry's row
  EXPECT_NE(table_md.find("over the map of `hybrid`"), std::string::npos) << table_md;
  ExpectDecodablePng(compare + "/trajectories.png");
  ExpectDecodablePng(compare + "/errors.png");
  const std::string html = ReadTextFile(compare + "/report.html");
  EXPECT_NE(html.find("<th>loop closures acc/rej</th>"), std::string::npos);
  EXPECT_NE(html.find("trajectories over the map of hybrid"), std::string::npos);
  EXPECT_TRUE(std::filesystem::exists(compare + "/runs/hybrid/report.html"));
  EXPECT_TRUE(std::filesystem::exists(compare + "/runs/hybrid/graph.g2o"));
}

TEST(CompareCommandTest, IntelRelationErrorsAreThoseOfEvaluate) {
  HSLAM_REQUIRE_DATA("radish/intel.clf.bz2", log_path);
  HSLAM_REQUIRE_DATA("radish/intel.relations", relations_path);
  TemporaryDirectory dir;
  const std::string compare = dir.File("compare");
  std::string out, err;
  ASSERT_EQ(RunHslam("compare " + log_path + " --relations " + relations_path +
                         " --methods odometry,psm --quiet --out " + compare,
                     &out, &err),
            0)
      << err;
  EXPECT_TRUE(out.empty()) << out;  // --quiet
  const std::string table = ReadTextFile(compare + "/table.json");
  for (const std::string name : {"odometry", "psm"}) {
    SCOPED_TRACE(name);
    const size_t entry = RunEntry(table, name);
    ASSERT_NE(entry, std::string::npos) << table;
    std::string evaluated;
    ASSERT_EQ(RunHslam("evaluate --json --trajectory " + compare + "/runs/" + name +
                           "/trajectory.tum --relations " + relations_path,
                       &evaluated, &err),
              0)
        << err;
    for (const char* scope : {"all", "local"}) {
      for (const char* metric : {"translation_m", "rotation_deg"}) {
        for (const char* moment : {"mean", "std"}) {
          const double expected = JsonNumber(evaluated, {scope, metric, moment});
          ASSERT_TRUE(std::isfinite(expected)) << evaluated;
          EXPECT_NEAR(JsonNumber(table, {scope, metric, moment}, entry), expected, 1e-6)
              << scope << " " << metric << " " << moment;
        }
      }
      EXPECT_EQ(JsonNumber(table, {scope, "count"}, entry),
                JsonNumber(evaluated, {scope, "count"}));
    }
  }
  // The published raw-odometry score (README), and PSM well under it.
  EXPECT_NEAR(JsonNumber(table, {"all", "translation_m", "mean"}, RunEntry(table, "odometry")),
              7.37, 0.05);
  EXPECT_LT(JsonNumber(table, {"all", "translation_m", "mean"}, RunEntry(table, "psm")), 4.0);
  ExpectDecodablePng(compare + "/trajectories.png");
  ExpectDecodablePng(compare + "/errors.png");
}

class CompareBadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    log_ = dir_.File("log.clf");
    testing::WriteTextFile(log_, CorridorLog(40, /*with_odometry=*/true));
    truth_ = dir_.File("truth.tum");
    ASSERT_TRUE(WriteTumTrajectory(truth_, CorridorTruth(40)).ok());
    testing::WriteTextFile(dir_.File("log.relations"), "10.0 11.0 0.5 0 0 0 0 0\n");
  }

  // Runs compare with `arguments`; expects exit 2 and a one-line reason containing `reason`.
  void ExpectUsageError(const std::string& arguments, const std::string& reason) {
    std::string out, err;
    EXPECT_EQ(RunHslam("compare " + arguments + " --out " + dir_.File("out"), &out, &err), 2)
        << arguments << "\n"
        << err;
    EXPECT_NE(err.find(reason), std::string::npos) << arguments << "\n" << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    // Nothing ran, nothing was written.
    EXPECT_FALSE(std::filesystem::exists(dir_.File("out"))) << arguments;
  }

  TemporaryDirectory dir_;
  std::string log_;
  std::string truth_;
};

TEST_F(CompareBadInputTest, MissingFilesUnknownMethodsAndReferenceChoiceExitTwo) {
  ExpectUsageError(dir_.File("missing.clf") + " --groundtruth " + truth_ + " --methods odometry",
                   "missing.clf");
  ExpectUsageError(log_ + " --relations " + dir_.File("missing.relations") + " --methods odometry",
                   "missing.relations");
  ExpectUsageError(log_ + " --groundtruth " + truth_ + " --methods odometry,nosuch",
                   "'nosuch' refused by hslam map");
  // A combination the map command refuses is caught the same way, before anything runs.
  ExpectUsageError(log_ + " --groundtruth " + truth_ + " --methods odometry,odometry:laser",
                   "'odometry:laser' refused by hslam map");
  ExpectUsageError(log_ + " --groundtruth " + truth_ + " --methods odometry,,psm", "bad entry");
  ExpectUsageError(log_ + " --groundtruth " + truth_ + " --methods psm,psm", "'psm' twice");
  ExpectUsageError(log_ + " --methods odometry", "exactly one of --relations or --groundtruth");
  ExpectUsageError(log_ + " --groundtruth " + truth_ + " --relations " +
                       dir_.File("log.relations") + " --methods odometry",
                   "exactly one of --relations or --groundtruth");
  ExpectUsageError(log_ + " --groundtruth " + truth_ + " --methods odometry --jobs 0", "--jobs");
  // Settings every run gets are offered to the map command first too.
  ExpectUsageError(log_ + " --groundtruth " + truth_ + " --methods odometry --set nosuch.key=1",
                   "unknown key 'nosuch.key'");
  ExpectUsageError(
      log_ + " --groundtruth " + truth_ + " --methods hybrid --config " + dir_.File("missing.yaml"),
      "missing.yaml");
}

TEST_F(CompareBadInputTest, AFailingRunIsQuotedAndTheOthersStillReported) {
  // Without odometry the odometry method fails inside the map command; psm:laser runs.
  const std::string laser_only = dir_.File("laser_only.clf");
  testing::WriteTextFile(laser_only, CorridorLog(40, /*with_odometry=*/false));
  const std::string compare = dir_.File("compare");
  std::string out, err;
  EXPECT_EQ(RunHslam("compare " + laser_only + " --groundtruth " + truth_ +
                         " --methods odometry,psm:laser --quiet --out " + compare,
                     &out, &err),
            1)
      << err;
  EXPECT_NE(err.find("run odometry failed: exit 2: \""), std::string::npos) << err;
  EXPECT_NE(err.find("no odometry in log"), std::string::npos) << err;
  const std::string table_md = ReadTextFile(compare + "/table.md");
  EXPECT_NE(table_md.find("| odometry | — | failed |"), std::string::npos) << table_md;
  EXPECT_NE(table_md.find("| psm:laser | laser | "), std::string::npos) << table_md;
  const std::string table = ReadTextFile(compare + "/table.json");
  EXPECT_NE(table.find("\"ok\": false"), std::string::npos) << table;
  EXPECT_TRUE(
      std::isfinite(JsonNumber(table, {"ate", "position_m", "rmse"}, RunEntry(table, "psm:laser"))))
      << table;
  ExpectDecodablePng(compare + "/trajectories.png");
  ExpectDecodablePng(compare + "/errors.png");
}

}  // namespace
}  // namespace hslam
