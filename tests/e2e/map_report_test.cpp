// `hslam map`'s DIR/report.html, for every method: one self-contained page with map.png
// embedded and the numbers of report.json.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "tests/testing/test_support.h"

namespace hslam {
namespace {

using testing::CorridorLog;
using testing::ReadTextFile;
using testing::RunHslam;
using testing::TemporaryDirectory;

// The integer after `"key": ` in report.json (its fixed layout); -1 when missing.
int JsonInt(const std::string& json, const std::string& key) {
  const std::size_t at = json.find("\"" + key + "\": ");
  return at == std::string::npos ? -1 : std::atoi(json.c_str() + at + key.size() + 4);
}

class MapReportTest : public ::testing::TestWithParam<const char*> {};

TEST_P(MapReportTest, ReportHtmlEmbedsTheMapAndTheHeadlineNumbers) {
  const std::string method = GetParam();
  TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("log.clf"), CorridorLog(80));
  const std::string run = dir.File("run");
  std::string out, err;
  ASSERT_EQ(RunHslam("map " + dir.File("log.clf") + " --method " + method +
                         " --set frontend.particles.count=20 --quiet --out " + run,
                     &out, &err),
            0)
      << err;
  ASSERT_TRUE(std::filesystem::exists(run + "/report.html"));
  const std::string html = ReadTextFile(run + "/report.html");
  const std::string json = ReadTextFile(run + "/report.json");
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_NE(html.find("<img src=\"data:image/png;base64,iVBOR"), std::string::npos)
      << "map.png is not embedded";  // "iVBOR": base64 of the PNG signature
  EXPECT_EQ(html.find("src=\"map.png\""), std::string::npos);
  EXPECT_NE(html.find("<dt>method</dt><dd>" + method), std::string::npos) << html.substr(0, 2000);
  EXPECT_NE(html.find("<dt>scans</dt><dd>80 of 80 processed</dd>"), std::string::npos);
  for (const char* label : {"wall time", "ms per scan", "peak memory", "partial"})
    EXPECT_NE(html.find(std::string("<dt>") + label + "</dt>"), std::string::npos) << label;
  // The back end's numbers agree with report.json.
  const int keyframes = JsonInt(json, "keyframes");
  ASSERT_GE(keyframes, 0) << json;
  EXPECT_NE(html.find("<dt>keyframes</dt><dd>" + std::to_string(keyframes) + "</dd>"),
            std::string::npos);
  EXPECT_NE(html.find("<dt>loop closures</dt><dd>" + std::to_string(JsonInt(json, "accepted")) +
                      " accepted, " + std::to_string(JsonInt(json, "rejected")) + " rejected</dd>"),
            std::string::npos)
      << json;
  if (method == "hybrid") {
    EXPECT_GT(keyframes, 1) << json;
  }
}

INSTANTIATE_TEST_SUITE_P(Methods, MapReportTest,
                         ::testing::Values("odometry", "psm", "frontend", "hybrid"),
                         [](const auto& info) { return std::string(info.param); });

}  // namespace
}  // namespace hslam
