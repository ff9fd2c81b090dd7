#include "apps/html_report.h"

#include <gtest/gtest.h>

#include "tests/testing/test_support.h"

namespace hslam::apps {
namespace {

TEST(HtmlReportTest, EmbedsImagesAndEscapesText) {
  testing::TemporaryDirectory dir;
  // Not a real PNG: the bytes are embedded as they are; "Man" is the RFC 4648 example.
  testing::WriteTextFile(dir.File("a.png"), "Man");
  HtmlReport report;
  report.title = "run <1> & co";
  report.facts = {{"scans", "13631"}};
  report.tables.push_back({"errors", {{"method", "m"}, {"psm", "0.013"}}});
  report.images.push_back({"the map", dir.File("a.png")});
  std::string html;
  ASSERT_TRUE(FormatHtmlReport(report, &html).ok());
  EXPECT_NE(html.find("<title>run &lt;1&gt; &amp; co</title>"), std::string::npos);
  EXPECT_NE(html.find("data:image/png;base64,TWFu\""), std::string::npos) << html;
  EXPECT_NE(html.find("<th>method</th><th>m</th>"), std::string::npos);
  EXPECT_NE(html.find("<td>psm</td><td>0.013</td>"), std::string::npos);
  EXPECT_NE(html.find("<dt>scans</dt><dd>13631</dd>"), std::string::npos);
}

// The layout a run's report.html relies on: the facts in their order, then the tables, then
// the images, each image's data URI first in its tag (what the e2e checks look for).
TEST(HtmlReportTest, FactsInOrderThenTablesThenImages) {
  testing::TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("map.png"), "Man");
  HtmlReport report;
  report.title = "hslam hybrid: log.clf";
  report.facts = {{"method", "hybrid"}, {"keyframes", "290"}, {"loop closures", "31 accepted"}};
  report.tables.push_back({"hybrid counters", {{"counter", "value"}, {"loops_added", "43"}}});
  report.images.push_back({"map <png>", dir.File("map.png")});
  std::string html;
  ASSERT_TRUE(FormatHtmlReport(report, &html).ok());
  const std::size_t method = html.find("<dt>method</dt>");
  const std::size_t keyframes = html.find("<dt>keyframes</dt>");
  const std::size_t loops = html.find("<dt>loop closures</dt><dd>31 accepted</dd>");
  const std::size_t table = html.find("<caption>hybrid counters</caption>");
  const std::size_t image =
      html.find("<img src=\"data:image/png;base64,TWFu\" alt=\"map &lt;png&gt;\">");
  ASSERT_NE(method, std::string::npos) << html;
  ASSERT_NE(image, std::string::npos) << html;
  EXPECT_LT(method, keyframes);
  EXPECT_LT(keyframes, loops);
  EXPECT_LT(loops, table);
  EXPECT_LT(table, image);
  EXPECT_NE(html.find("<figcaption>map &lt;png&gt;</figcaption>"), std::string::npos);
}

TEST(HtmlReportTest, Base64PadsPartialGroups) {
  testing::TemporaryDirectory dir;
  testing::WriteTextFile(dir.File("b.png"), "Ma");
  testing::WriteTextFile(dir.File("c.png"), "M");
  HtmlReport report;
  report.images = {{"b", dir.File("b.png")}, {"c", dir.File("c.png")}};
  std::string html;
  ASSERT_TRUE(FormatHtmlReport(report, &html).ok());
  EXPECT_NE(html.find("base64,TWE=\""), std::string::npos);
  EXPECT_NE(html.find("base64,TQ==\""), std::string::npos);
}

TEST(HtmlReportTest, MissingImageIsAnErrorNamingIt) {
  HtmlReport report;
  report.images = {{"gone", "/nonexistent/x.png"}};
  std::string html;
  const Status status = FormatHtmlReport(report, &html);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("/nonexistent/x.png"), std::string::npos);
}

TEST(HtmlReportTest, MarkdownTableRows) {
  const auto rows = RowsOfMarkdownTable(
      "intro\n\n| method | all m |\n|---|---|\n| **psm** | 0.1 |\n| odometry | 7.3 |\n\nafter\n| x "
      "|\n");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], (std::vector<std::string>{"method", "all m"}));
  EXPECT_EQ(rows[1], (std::vector<std::string>{"psm", "0.1"}));
  EXPECT_EQ(rows[2][1], "7.3");
}

}  // namespace
}  // namespace hslam::apps
