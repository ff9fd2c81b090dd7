#include "apps/run_outputs.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "tests/testing/synthetic_room.h"
#include "tests/testing/test_support.h"

namespace hslam::apps {
namespace {

// A grid of the synthetic room scanned from two poses, the trajectory of those poses and a
// hybrid-like report.
class RunOutputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const Pose2& pose : {Pose2(0, 0, 0), Pose2(0.5, 0.2, 0.3)}) {
      grid_.InsertScan(testing::RoomScan(pose, Pose2(), 181, -M_PI / 2, M_PI / 180), pose);
      trajectory_.push_back({10.0 + trajectory_.size(), pose});
    }
    report_.log_path = "/data/office/log.clf";
    report_.method = "hybrid";
    report_.motion = "odometry";
    report_.scans_read = 3;
    report_.scans_processed = 2;
    report_.log_duration_s = 2.0;
    report_.wall_time_s = 0.5;
    report_.per_scan = Summarize({1.0, 2.0, 4.0});
    report_.particles = 20;
    report_.keyframes = 7;
    report_.loop_closures_accepted = 3;
    report_.loop_closures_rejected = 5;
    report_.partial = true;
    report_.config_overrides = {"frontend.particles.count=20"};
    report_.method_counters = {{"loops_added", 4}, {"optimization_s", 0.25}};
  }

  testing::TemporaryDirectory dir_;
  mapping::OccupancyGrid grid_;
  Trajectory trajectory_;
  RunReport report_;
};

TEST_F(RunOutputsTest, WritesEveryOutput) {
  ASSERT_TRUE(WriteRunOutputs(dir_.File("run"), trajectory_, grid_, report_).ok());
  for (const char* name :
       {"trajectory.tum", "map.pgm", "map.yaml", "map.png", "report.html", "report.json"})
    EXPECT_TRUE(std::filesystem::exists(dir_.File("run/") + name)) << name;
}

TEST_F(RunOutputsTest, ReportHtmlHoldsTheHeadlineNumbersAndTheMap) {
  ASSERT_TRUE(WriteRunOutputs(dir_.File("run"), trajectory_, grid_, report_).ok());
  const std::string html = testing::ReadTextFile(dir_.File("run/report.html"));
  EXPECT_NE(html.find("<title>hslam hybrid: log.clf</title>"), std::string::npos) << html;
  for (const char* fact :
       {"<dt>method</dt><dd>hybrid, motion odometry</dd>",
        "<dt>scans</dt><dd>2 of 3 processed</dd>",
        "<dt>wall time</dt><dd>0.50 s (4.0× real time)</dd>",
        "<dt>ms per scan</dt><dd>mean 2.333, median 2.000, max 4.00</dd>",
        "<dt>peak memory</dt><dd>", "<dt>particles</dt><dd>20", "<dt>keyframes</dt><dd>7</dd>",
        "<dt>loop closures</dt><dd>3 accepted, 5 rejected</dd>",
        "<dt>partial</dt><dd>yes (interrupted)</dd>",
        "<dt>configuration</dt><dd>defaults, frontend.particles.count=20</dd>",
        "<td>loops_added</td><td>4</td>", "<td>optimization_s</td><td>0.25</td>"})
    EXPECT_NE(html.find(fact), std::string::npos) << fact;
  // map.png is embedded, whole: its base64 text is 4/3 of its size; nothing else is linked.
  const std::string marker = "<img src=\"data:image/png;base64,";
  const std::size_t image = html.find(marker);
  ASSERT_NE(image, std::string::npos);
  const std::size_t end = html.find('"', image + marker.size());
  ASSERT_NE(end, std::string::npos);
  const auto png_bytes = std::filesystem::file_size(dir_.File("run/map.png"));
  EXPECT_EQ(end - image - marker.size(), (png_bytes + 2) / 3 * 4);
  EXPECT_EQ(html.find("src=\"", end), std::string::npos);
  EXPECT_EQ(html.find("href="), std::string::npos);
}

TEST_F(RunOutputsTest, MethodsWithoutFilterOrBackEndShowZeros) {
  report_.method = "odometry";
  report_.particles = 0;
  report_.keyframes = 0;
  report_.loop_closures_accepted = report_.loop_closures_rejected = 0;
  report_.partial = false;
  report_.config_overrides.clear();
  report_.method_counters.clear();
  ASSERT_TRUE(WriteRunOutputs(dir_.File("run"), trajectory_, grid_, report_).ok());
  const std::string html = testing::ReadTextFile(dir_.File("run/report.html"));
  EXPECT_NE(html.find("<dt>keyframes</dt><dd>0</dd>"), std::string::npos) << html;
  EXPECT_NE(html.find("<dt>loop closures</dt><dd>0 accepted, 0 rejected</dd>"), std::string::npos);
  EXPECT_NE(html.find("<dt>partial</dt><dd>no</dd>"), std::string::npos);
  EXPECT_EQ(html.find("<dt>particles</dt>"), std::string::npos);
  EXPECT_EQ(html.find("<dt>configuration</dt>"), std::string::npos);
  EXPECT_EQ(html.find("<table"), std::string::npos);  // no counters, no table
}

}  // namespace
}  // namespace hslam::apps
