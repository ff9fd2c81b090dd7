#include "mapping/map_image.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "tests/testing/test_support.h"

namespace hslam::mapping {
namespace {

using ::hslam::testing::TemporaryDirectory;

// 200 × 120 pixels at 5 cm (10 m × 6 m), lower-left corner at (-2, -3); free with a wall
// along row 100.
MapImage FreeMap() {
  MapImage map;
  map.image = cv::Mat(120, 200, CV_8UC1, cv::Scalar(254));
  map.image.row(100).setTo(0);
  map.resolution_m = 0.05;
  map.origin = Pose2(-2.0, -3.0, 0.0);
  return map;
}

// World point at the centre of pixel (col, row) of FreeMap().
Pose2 AtPixel(double col, double row) {
  return Pose2(-2.0 + (col + 0.5) * 0.05, -3.0 + (120 - row - 0.5) * 0.05, 0.0);
}

cv::Vec3b Bgr(const cv::Scalar& s) {
  return cv::Vec3b(static_cast<std::uint8_t>(s[0]), static_cast<std::uint8_t>(s[1]),
                   static_cast<std::uint8_t>(s[2]));
}

std::vector<TrajectoryOverlay> TwoTrajectories() {
  TrajectoryOverlay red;
  red.colour_bgr = cv::Scalar(0, 0, 255);
  red.label = "estimate";
  for (int col = 20; col <= 180; col += 10) red.poses.push_back(AtPixel(col, 80));
  TrajectoryOverlay green;
  green.colour_bgr = cv::Scalar(0, 200, 0);
  green.label = "ground truth";
  for (int row = 30; row <= 60; row += 5) green.poses.push_back(AtPixel(150, row));
  return {red, green};
}

TEST(WorldToPixelTest, MapsTheOriginToTheLowerLeftCorner) {
  const MapImage map = FreeMap();
  cv::Point2d p = WorldToPixel(map, {-2.0, -3.0});
  EXPECT_NEAR(p.x, 0.0, 1e-9);
  EXPECT_NEAR(p.y, 120.0, 1e-9);
  p = WorldToPixel(map, AtPixel(7, 9).translation());
  EXPECT_NEAR(p.x, 7.5, 1e-9);
  EXPECT_NEAR(p.y, 9.5, 1e-9);
  const Eigen::Vector2d back = PixelToWorld(map, p);
  EXPECT_NEAR(back.x(), AtPixel(7, 9).x, 1e-12);
  EXPECT_NEAR(back.y(), AtPixel(7, 9).y, 1e-12);

  MapImage rotated = FreeMap();
  rotated.origin = Pose2(1.0, 1.0, M_PI / 2);  // image x axis along world +y
  p = WorldToPixel(rotated, {1.0, 1.3});
  EXPECT_NEAR(p.x, 6.0, 1e-9);
  EXPECT_NEAR(p.y, 120.0, 1e-9);
  const Eigen::Vector2d q = PixelToWorld(rotated, {6.0, 100.0});
  EXPECT_NEAR(q.x(), 0.0, 1e-9);  // 20 rows up = 1 m along the image's y = world -x
  EXPECT_NEAR(q.y(), 1.3, 1e-9);
}

TEST(RenderMapTest, DrawsTrajectoriesInTheirColoursOverTheMap) {
  const MapImage map = FreeMap();
  MapPngOptions options;
  options.crop_to_known = false;
  const cv::Mat canvas = RenderMap(map, TwoTrajectories(), options);
  ASSERT_EQ(canvas.type(), CV_8UC3);
  ASSERT_EQ(canvas.cols, 200);
  ASSERT_EQ(canvas.rows, 120);
  EXPECT_EQ(canvas.at<cv::Vec3b>(80, 100), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(canvas.at<cv::Vec3b>(80, 60), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(canvas.at<cv::Vec3b>(45, 150), cv::Vec3b(0, 200, 0));
  // The map shows through elsewhere.
  EXPECT_EQ(canvas.at<cv::Vec3b>(60, 100), cv::Vec3b(254, 254, 254));
  EXPECT_EQ(canvas.at<cv::Vec3b>(100, 120), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(canvas.at<cv::Vec3b>(90, 100), cv::Vec3b(254, 254, 254));
}

TEST(RenderMapTest, ScaleBarAndLegend) {
  const MapImage map = FreeMap();
  MapPngOptions options;
  options.crop_to_known = false;
  options.draw_scale_bar = false;
  options.draw_legend = false;
  const cv::Mat plain = RenderMap(map, {}, options);
  options.draw_scale_bar = true;
  options.draw_legend = true;
  const cv::Mat full = RenderMap(map, TwoTrajectories(), options);
  // 20 px per metre, at most a fifth of 200 px: a 2 m (40 px) bar along row 110 from x = 10.
  EXPECT_EQ(plain.at<cv::Vec3b>(110, 30), cv::Vec3b(254, 254, 254));
  EXPECT_EQ(full.at<cv::Vec3b>(110, 30), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(full.at<cv::Vec3b>(110, 49), cv::Vec3b(0, 0, 0));
  EXPECT_EQ(full.at<cv::Vec3b>(110, 53), cv::Vec3b(255, 255, 255));  // box, past the bar
  // Legend swatches in the trajectory colours, top-left.
  EXPECT_EQ(full.at<cv::Vec3b>(15, 20), cv::Vec3b(0, 0, 255));
  EXPECT_EQ(full.at<cv::Vec3b>(33, 20), cv::Vec3b(0, 200, 0));
}

TEST(RenderMapTest, CropsToTheKnownAreaAndTrajectoriesPlusMargin) {
  MapImage map = FreeMap();
  map.image.setTo(205);
  map.image(cv::Rect(60, 40, 40, 20)).setTo(254);
  MapPngOptions options;
  options.crop_margin_px = 5;
  options.draw_scale_bar = false;
  options.draw_legend = false;
  cv::Mat canvas = RenderMap(map, {}, options);
  EXPECT_EQ(canvas.cols, 50);
  EXPECT_EQ(canvas.rows, 30);
  EXPECT_EQ(canvas.at<cv::Vec3b>(5, 5), cv::Vec3b(254, 254, 254));  // first known pixel
  EXPECT_EQ(canvas.at<cv::Vec3b>(4, 4), cv::Vec3b(205, 205, 205));

  options.scale = 2;
  canvas = RenderMap(map, {}, options);
  EXPECT_EQ(canvas.cols, 100);
  EXPECT_EQ(canvas.rows, 60);

  // A trajectory reaching beyond the image widens the crop (unknown outside the image).
  options.scale = 1;
  TrajectoryOverlay path;
  path.poses = {AtPixel(80, 50), AtPixel(220, 50)};
  canvas = RenderMap(map, {path}, options);
  EXPECT_EQ(canvas.cols, 220 - 60 + 1 + 10);
  EXPECT_EQ(canvas.rows, 30);
  EXPECT_EQ(canvas.at<cv::Vec3b>(15, 150), Bgr(path.colour_bgr));
}

TEST(WriteMapPngTest, WritesADecodablePngOfTheExpectedSize) {
  TemporaryDirectory dir;
  MapPngOptions options;
  options.crop_to_known = false;
  options.scale = 3;
  const std::vector<TrajectoryOverlay> trajectories = TwoTrajectories();
  const Status status = WriteMapPng(dir.File("map.png"), FreeMap(), trajectories, options);
  ASSERT_TRUE(status.ok()) << status.message();
  const cv::Mat png = cv::imread(dir.File("map.png"), cv::IMREAD_UNCHANGED);
  ASSERT_FALSE(png.empty());
  EXPECT_EQ(png.type(), CV_8UC3);
  EXPECT_EQ(png.cols, 600);
  EXPECT_EQ(png.rows, 360);
  EXPECT_EQ(png.at<cv::Vec3b>(80 * 3 + 1, 100 * 3 + 1), Bgr(trajectories[0].colour_bgr));
  EXPECT_EQ(png.at<cv::Vec3b>(45 * 3 + 1, 150 * 3 + 1), Bgr(trajectories[1].colour_bgr));
}

TEST(WriteMapPngTest, ErrorsAreStatuses) {
  TemporaryDirectory dir;
  MapImage empty;
  EXPECT_FALSE(WriteMapPng(dir.File("a.png"), empty, {}).ok());
  MapPngOptions bad;
  bad.scale = 0;
  EXPECT_FALSE(WriteMapPng(dir.File("a.png"), FreeMap(), {}, bad).ok());
  const Status status = WriteMapPng(dir.File("missing/dir/a.png"), FreeMap(), {});
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("a.png"), std::string::npos) << status.message();
}

TEST(TrajectoryColourTest, DistinctAndNotGrey) {
  for (int i = 0; i < 8; ++i) {
    const cv::Scalar c = TrajectoryColour(i);
    EXPECT_FALSE(c[0] == c[1] && c[1] == c[2]) << i;
    for (int j = 0; j < i; ++j) EXPECT_NE(TrajectoryColour(j), c) << i << " " << j;
  }
  EXPECT_EQ(TrajectoryColour(8), TrajectoryColour(0));
  EXPECT_EQ(TrajectoryColour(-1), TrajectoryColour(7));
}

}  // namespace
}  // namespace hslam::mapping
