#include "evaluation/plots.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "tests/testing/test_support.h"

namespace hslam::evaluation {
namespace {

using ::hslam::testing::TemporaryDirectory;

cv::Vec3b Bgr(const cv::Scalar& s) {
  return cv::Vec3b(static_cast<std::uint8_t>(s[0]), static_cast<std::uint8_t>(s[1]),
                   static_cast<std::uint8_t>(s[2]));
}

// Pixels of exactly `colour` (anti-aliased edges excluded).
cv::Mat ColourMask(const cv::Mat& image, const cv::Scalar& colour) {
  cv::Mat mask;
  cv::inRange(image, colour, colour, mask);
  return mask;
}

int CountColour(const cv::Mat& image, const cv::Scalar& colour) {
  return cv::countNonZero(ColourMask(image, colour));
}

// Mean row of the pixels of `colour` at or below `first_row` (NaN when there are none).
double MeanRow(const cv::Mat& image, const cv::Scalar& colour, int first_row = 0) {
  cv::Mat mask = ColourMask(image, colour);
  mask.rowRange(0, first_row).setTo(0);
  const cv::Moments m = cv::moments(mask, /*binaryImage=*/true);
  return m.m00 > 0 ? m.m01 / m.m00 : std::nan("");
}

// Series plots without a title put their legend row above this row, the data below.
constexpr int kBelowLegendRow = 50;

// 20 m × 10 m at 5 cm, lower-left corner at (-10, -5): free, with a 1 m occupied block
// whose lower-left corner is at world (5, 2) (upper right of the map).
PlotMap BlockMap() {
  PlotMap map;
  map.image = cv::Mat(200, 400, CV_8UC1, cv::Scalar(254));
  map.resolution_m = 0.05;
  map.origin = Pose2(-10.0, -5.0, 0.0);
  map.image(cv::Rect(300, 200 - 140, 20, 20)).setTo(0);
  return map;
}

PlotTrajectory Line(const std::string& label, const cv::Scalar& colour, double y) {
  PlotTrajectory trajectory{label, colour, {}};
  for (int i = 0; i <= 40; ++i) trajectory.poses.push_back(Pose2(-8.0 + 0.4 * i, y, 0.0));
  return trajectory;
}

TEST(SeriesColourTest, DistinctAndNotGrey) {
  for (int i = 0; i < 9; ++i) {
    const cv::Scalar c = SeriesColour(i);
    EXPECT_FALSE(c[0] == c[1] && c[1] == c[2]) << i;
    for (int j = 0; j < i; ++j) EXPECT_NE(Bgr(c), Bgr(SeriesColour(j))) << i << " " << j;
  }
  EXPECT_EQ(Bgr(SeriesColour(9)), Bgr(SeriesColour(0)));
  EXPECT_EQ(Bgr(SeriesColour(-1)), Bgr(SeriesColour(8)));
}

TEST(TrajectoryPlotTest, DrawsEveryTrajectoryOverTheMapAtTheRequestedWidth) {
  const PlotMap map = BlockMap();
  const std::vector<PlotTrajectory> trajectories = {Line("a", SeriesColour(0), -2.0),
                                                    Line("b", SeriesColour(1), 1.0)};
  TrajectoryPlotOptions options;
  options.title = "title";
  const cv::Mat image = RenderTrajectoryPlot(trajectories, map, options);
  ASSERT_EQ(image.type(), CV_8UC3);
  EXPECT_EQ(image.cols, 1600);
  // 20 m × 10 m framed at one scale: about half as high as wide (plus title and margins).
  EXPECT_GT(image.rows, 750);
  EXPECT_LT(image.rows, 950);
  // Both lines (16 m long, ~75 px per metre) in their colours, b above a (y up).
  EXPECT_GT(CountColour(image, SeriesColour(0)), 1000);
  EXPECT_GT(CountColour(image, SeriesColour(1)), 1000);
  EXPECT_GT(MeanRow(image, SeriesColour(0)), MeanRow(image, SeriesColour(1)) + 100);
  // The occupied block is drawn black in the upper right: at world (5.5, 2.5).
  const cv::Mat black = ColourMask(image, cv::Scalar(0, 0, 0));
  const cv::Rect upper_right(image.cols / 2, 0, image.cols / 2 - 60, image.rows / 2);
  const cv::Rect lower_left(60, image.rows / 2, image.cols / 2 - 60, image.rows / 2 - 100);
  EXPECT_GT(cv::countNonZero(black(upper_right)), 2000);
  EXPECT_LT(cv::countNonZero(black(lower_left)), 200);
}

TEST(TrajectoryPlotTest, WithoutMapAndWithoutPoses) {
  // No map: white background, the trajectories still drawn.
  const cv::Mat no_map = RenderTrajectoryPlot({Line("a", SeriesColour(2), 0.0)}, PlotMap());
  ASSERT_FALSE(no_map.empty());
  EXPECT_EQ(no_map.cols, 1600);
  EXPECT_GT(CountColour(no_map, SeriesColour(2)), 1000);
  EXPECT_GT(CountColour(no_map, cv::Scalar(255, 255, 255)), no_map.total() / 2);

  // Nothing at all: a readable placeholder, not a crash or an empty image.
  PlotTrajectory empty{"empty", SeriesColour(3), {}};
  empty.poses.push_back(Pose2(std::nan(""), 0.0, 0.0));
  const cv::Mat nothing = RenderTrajectoryPlot({empty}, PlotMap());
  ASSERT_FALSE(nothing.empty());
  EXPECT_EQ(nothing.cols, 1600);
  EXPECT_EQ(CountColour(nothing, SeriesColour(3)), 0);

  TrajectoryPlotOptions bad;
  bad.width_px = 10;
  EXPECT_TRUE(RenderTrajectoryPlot({}, PlotMap(), bad).empty());
}

TEST(TrajectoryPlotTest, FarOffTrajectoriesDoNotShrinkTheMapAway) {
  const PlotMap map = BlockMap();
  PlotTrajectory far{"far", SeriesColour(4), {Pose2(0, 0, 0), Pose2(1e6, 1e6, 0)}};
  const cv::Mat image = RenderTrajectoryPlot({far}, map);
  ASSERT_FALSE(image.empty());
  // The map spans at least half the frame (clipped at half a map size around it).
  const cv::Mat free = ColourMask(image, cv::Scalar(254, 254, 254));
  EXPECT_GT(cv::countNonZero(free), image.total() / 6);
}

TEST(SeriesPlotTest, DrawsEachSeriesAtTheRequestedSize) {
  SeriesPlotOptions options;
  options.title = "errors";
  options.x_label = "t (s)";
  options.y_label = "error (m)";
  std::vector<PlotSeries> series = {{"a", SeriesColour(0), {}}, {"b", SeriesColour(1), {}}};
  for (int i = 0; i < 50; ++i) {
    series[0].points.push_back({i * 2.0, 0.1 + 0.01 * i});
    series[1].points.push_back({i * 2.0, 0.5});
  }
  series[1].points.push_back({std::nan(""), 1.0});  // skipped
  const cv::Mat dots = RenderSeriesPlot(series, options);
  ASSERT_EQ(dots.type(), CV_8UC3);
  EXPECT_EQ(dots.cols, 1600);
  EXPECT_EQ(dots.rows, 900);
  EXPECT_GT(CountColour(dots, SeriesColour(0)), 50 * 10);
  EXPECT_GT(CountColour(dots, SeriesColour(1)), 50 * 10);
  // Linear axis from 0: b (0.5) above a (0.1 .. 0.59, 0.345 on average); the legend row
  // (under the title) left out.
  EXPECT_LT(MeanRow(dots, SeriesColour(1), 100), MeanRow(dots, SeriesColour(0), 100));

  options.connect_points = true;
  options.width_px = 800;
  options.height_px = 500;
  const cv::Mat lines = RenderSeriesPlot(series, options);
  EXPECT_EQ(lines.cols, 800);
  EXPECT_EQ(lines.rows, 500);
  EXPECT_GT(CountColour(lines, SeriesColour(0)), 500);
}

TEST(SeriesPlotTest, WideRangesGetALogarithmicAxis) {
  // a at 1e-3 and 1e3, b at 1: on a log axis b sits midway between a's two dots, on a
  // linear one next to a's lower dot.
  const std::vector<PlotSeries> series = {
      {"a", SeriesColour(0), {{0.0, 1e-3}, {10.0, 1e3}}},
      {"b", SeriesColour(1), {{5.0, 1.0}}},
  };
  SeriesPlotOptions options;  // kAuto
  const cv::Mat log_plot = RenderSeriesPlot(series, options);
  options.y_scale = AxisScale::kLinear;
  const cv::Mat linear_plot = RenderSeriesPlot(series, options);
  const auto rows_of_a = [](const cv::Mat& image) {
    std::vector<cv::Point> points;
    cv::findNonZero(ColourMask(image, SeriesColour(0)), points);
    // The legend dot sits above the plot area: keep the two data dots.
    int top = image.rows, bottom = 0;
    for (const cv::Point& p : points) {
      if (p.y < kBelowLegendRow) continue;
      top = std::min(top, p.y);
      bottom = std::max(bottom, p.y);
    }
    return std::make_pair(top, bottom);
  };
  const auto [log_top, log_bottom] = rows_of_a(log_plot);
  const double log_b = MeanRow(log_plot, SeriesColour(1), kBelowLegendRow);
  EXPECT_NEAR(log_b, 0.5 * (log_top + log_bottom), 10.0);
  const auto [linear_top, linear_bottom] = rows_of_a(linear_plot);
  const double linear_b = MeanRow(linear_plot, SeriesColour(1), kBelowLegendRow);
  EXPECT_NEAR(linear_b, linear_bottom, 10.0);
  EXPECT_GT(linear_bottom - linear_top, 300);
}

TEST(SeriesPlotTest, EmptyInputGivesAxesWithoutData) {
  const cv::Mat none = RenderSeriesPlot({});
  ASSERT_FALSE(none.empty());
  EXPECT_EQ(none.cols, 1600);
  EXPECT_EQ(none.rows, 900);
  const cv::Mat no_points = RenderSeriesPlot({{"a", SeriesColour(0), {}}});
  ASSERT_FALSE(no_points.empty());
  // Only the legend dot has the series colour.
  EXPECT_LT(CountColour(no_points, SeriesColour(0)), 300);
  SeriesPlotOptions bad;
  bad.height_px = 10;
  EXPECT_TRUE(RenderSeriesPlot({}, bad).empty());
}

TEST(PlotsTest, AbsurdValuesKeepTheLayoutFinite) {
  const std::vector<PlotSeries> series = {
      {"huge", SeriesColour(0), {{0.0, 1e300}, {1e300, -1e300}, {-1e308, 1.0}}}};
  for (const AxisScale scale : {AxisScale::kAuto, AxisScale::kLinear, AxisScale::kLog}) {
    SeriesPlotOptions options;
    options.y_scale = scale;
    const cv::Mat image = RenderSeriesPlot(series, options);
    ASSERT_FALSE(image.empty());
    EXPECT_EQ(image.cols, 1600);
  }
  const PlotTrajectory far{"far", SeriesColour(1), {Pose2(-1e300, 0, 0), Pose2(1e300, 1e300, 0)}};
  const cv::Mat image = RenderTrajectoryPlot({far}, PlotMap());
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 1600);
}

TEST(WritePngTest, WritesADecodableImage) {
  TemporaryDirectory dir;
  const cv::Mat image = RenderSeriesPlot({{"a", SeriesColour(0), {{0, 1}, {1, 2}}}});
  ASSERT_TRUE(WritePng(dir.File("plot.png"), image).ok());
  const cv::Mat back = cv::imread(dir.File("plot.png"), cv::IMREAD_COLOR);
  ASSERT_FALSE(back.empty());
  EXPECT_EQ(back.size(), image.size());
  EXPECT_EQ(cv::norm(back, image, cv::NORM_INF), 0.0);
  EXPECT_FALSE(WritePng(dir.File("empty.png"), cv::Mat()).ok());
  EXPECT_FALSE(WritePng(dir.File("missing/dir/plot.png"), image).ok());
}

TEST(RelationErrorsOverTimeTest, AgreesWithTheRelationMetric) {
  // Poses every 0.5 s along x with a growing yaw drift; relations over 1 s and 3 s.
  Trajectory trajectory;
  for (int i = 0; i < 40; ++i)
    trajectory.push_back({100.0 + 0.5 * i, Pose2(0.5 * i, 0.01 * i * i, 0.002 * i)});
  std::vector<Relation> relations;
  for (int i = 0; i + 6 < 40; i += 3) {
    relations.push_back({100.0 + 0.5 * i, 101.0 + 0.5 * i, Pose2(1.0, 0.0, 0.0)});
    relations.push_back({100.0 + 0.5 * i, 103.0 + 0.5 * i, Pose2(3.0, 0.0, 0.0)});
  }
  relations.push_back({500.0, 501.0, Pose2(1.0, 0.0, 0.0)});  // no pose: left out
  const std::vector<cv::Point2d> errors = RelationErrorsOverTime(trajectory, relations, 100.0);
  const RelationMetricResult metric = EvaluateRelations(trajectory, relations);
  ASSERT_EQ(static_cast<int>(errors.size()), metric.all.count);
  double sum = 0.0;
  for (const cv::Point2d& e : errors) sum += e.y;
  EXPECT_NEAR(sum / errors.size(), metric.all.translation_m.mean, 1e-12);
  EXPECT_DOUBLE_EQ(errors.front().x, 0.0);
  EXPECT_DOUBLE_EQ(errors[2].x, 1.5);
}

TEST(PositionErrorsOverTimeTest, AppliesTheAlignment) {
  Trajectory truth, estimate;
  const Pose2 T_truth_estimate(1.0, 2.0, 0.3);
  for (int i = 0; i < 10; ++i) {
    truth.push_back({10.0 + i, Pose2(i, 0.0, 0.0)});
    // The estimate is the truth in another frame, 0.1 m off to the left.
    estimate.push_back({10.0 + i, T_truth_estimate.Inverse() * Pose2(i, 0.1, 0.0)});
  }
  estimate.push_back({50.0, Pose2()});  // no ground truth near: left out
  const std::vector<cv::Point2d> errors =
      PositionErrorsOverTime(estimate, truth, T_truth_estimate, 10.0, 0.05);
  ASSERT_EQ(errors.size(), 10u);
  for (int i = 0; i < 10; ++i) {
    EXPECT_DOUBLE_EQ(errors[i].x, i);
    EXPECT_NEAR(errors[i].y, 0.1, 1e-9);
  }
}

}  // namespace
}  // namespace hslam::evaluation
