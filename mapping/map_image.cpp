#include "mapping/map_image.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "core/file_io.h"
#include "core/image_codec.h"

namespace hslam::mapping {
namespace {

// Sub-pixel bits for OpenCV drawing: vertices at 1/8 pixel, so lines do not jitter.
constexpr int kShiftBits = 3;
constexpr double kShiftScale = 1 << kShiftBits;

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);

bool OptionsValid(const MapPngOptions& options, std::string* why) {
  if (options.scale < 1 || options.scale > 16) {
    *why = "scale must be in 1..16";
    return false;
  }
  if (options.line_thickness_px < 1 || options.line_thickness_px > 20) {
    *why = "line_thickness_px must be in 1..20";
    return false;
  }
  if (options.crop_margin_px < 0 || options.crop_margin_px > 10000) {
    *why = "crop_margin_px must be in 0..10000";
    return false;
  }
  return true;
}

// The map-pixel rectangle to draw: known pixels and trajectories (clipped to a generous
// frame around the image, so one absurd pose cannot blow the canvas up) plus the margin.
cv::Rect CropRect(const MapImage& map, const std::vector<std::vector<cv::Point2d>>& paths,
                  const MapPngOptions& options) {
  const cv::Rect image_rect(0, 0, map.image.cols, map.image.rows);
  if (!options.crop_to_known) return image_rect;
  cv::Rect rect;
  cv::Mat known_mask = map.image != kUnknownPixel;
  std::vector<cv::Point> known;
  cv::findNonZero(known_mask, known);
  if (!known.empty()) rect = cv::boundingRect(known);
  const cv::Rect frame(-map.image.cols, -map.image.rows, 3 * map.image.cols, 3 * map.image.rows);
  for (const std::vector<cv::Point2d>& path : paths) {
    for (const cv::Point2d& p : path) {
      const cv::Rect cell(static_cast<int>(std::floor(std::clamp(p.x, -1e9, 1e9))),
                          static_cast<int>(std::floor(std::clamp(p.y, -1e9, 1e9))), 1, 1);
      const cv::Rect clipped = cell & frame;
      if (clipped.empty()) continue;
      rect = rect.empty() ? clipped : (rect | clipped);
    }
  }
  if (rect.empty()) return image_rect;
  const int m = options.crop_margin_px;
  return cv::Rect(rect.x - m, rect.y - m, rect.width + 2 * m, rect.height + 2 * m);
}

// A 1-2-5 length whose bar spans at most a fifth of the width (at least 0.1 m).
double ScaleBarLength(double pixels_per_m, int width_px) {
  double best = 0.1;
  for (double decade = 0.1; decade <= 1000.0; decade *= 10.0) {
    for (double mantissa : {1.0, 2.0, 5.0}) {
      const double length = mantissa * decade;
      if (length * pixels_per_m <= width_px / 5.0) best = length;
    }
  }
  return best;
}

void DrawScaleBar(cv::Mat* canvas, double pixels_per_m) {
  if (canvas->cols < 80 || canvas->rows < 40) return;
  const double length_m = ScaleBarLength(pixels_per_m, canvas->cols);
  const int length_px = std::max(1, static_cast<int>(std::lround(length_m * pixels_per_m)));
  char label[32];
  std::snprintf(label, sizeof(label), "%g m", length_m);
  const double font_scale = 0.45;
  int baseline = 0;
  const cv::Size text = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, font_scale, 1, &baseline);
  const int left = 10;
  const int bar_y = canvas->rows - 10;
  const cv::Rect box(left - 5, bar_y - text.height - 14, std::max(length_px, text.width) + 10,
                     text.height + 20);
  cv::rectangle(*canvas, box, kWhite, cv::FILLED);
  cv::rectangle(*canvas, box, kBlack, 1);
  cv::line(*canvas, {left, bar_y}, {left + length_px, bar_y}, kBlack, 2);
  cv::line(*canvas, {left, bar_y - 4}, {left, bar_y}, kBlack, 1);
  cv::line(*canvas, {left + length_px, bar_y - 4}, {left + length_px, bar_y}, kBlack, 1);
  cv::putText(*canvas, label, {left, bar_y - 7}, cv::FONT_HERSHEY_SIMPLEX, font_scale, kBlack, 1,
              cv::LINE_AA);
}

void DrawLegend(cv::Mat* canvas, const std::vector<TrajectoryOverlay>& trajectories) {
  std::vector<const TrajectoryOverlay*> entries;
  for (const TrajectoryOverlay& t : trajectories)
    if (!t.label.empty()) entries.push_back(&t);
  if (entries.empty()) return;
  const double font_scale = 0.45;
  const int line_height = 18;
  int text_width = 0;
  for (const TrajectoryOverlay* t : entries) {
    int baseline = 0;
    text_width = std::max(
        text_width,
        cv::getTextSize(t->label, cv::FONT_HERSHEY_SIMPLEX, font_scale, 1, &baseline).width);
  }
  const cv::Rect box(5, 5, 36 + text_width, 6 + line_height * static_cast<int>(entries.size()));
  cv::rectangle(*canvas, box, kWhite, cv::FILLED);
  cv::rectangle(*canvas, box, kBlack, 1);
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = 5 + line_height * static_cast<int>(i) + 14;
    cv::line(*canvas, {10, y - 4}, {30, y - 4}, entries[i]->colour_bgr, 3);
    cv::putText(*canvas, entries[i]->label, {36, y}, cv::FONT_HERSHEY_SIMPLEX, font_scale, kBlack,
                1, cv::LINE_AA);
  }
}

cv::Point ToDrawPoint(const cv::Point2d& p, const cv::Rect& rect, int scale) {
  // Continuous pixel coordinates put pixel centres at +0.5; OpenCV draws them at integers.
  const double x = (p.x - rect.x) * scale - 0.5;
  const double y = (p.y - rect.y) * scale - 0.5;
  return {static_cast<int>(std::lround(std::clamp(x, -1e6, 1e6) * kShiftScale)),
          static_cast<int>(std::lround(std::clamp(y, -1e6, 1e6) * kShiftScale))};
}

}  // namespace

cv::Point2d WorldToPixel(const MapImage& map, const Eigen::Vector2d& p_world) {
  const Eigen::Vector2d p_map = map.origin.Inverse() * p_world;
  return {p_map.x() / map.resolution_m, map.image.rows - p_map.y() / map.resolution_m};
}

Eigen::Vector2d PixelToWorld(const MapImage& map, const cv::Point2d& pixel) {
  const Eigen::Vector2d p_map(pixel.x * map.resolution_m,
                              (map.image.rows - pixel.y) * map.resolution_m);
  return map.origin * p_map;
}

cv::Scalar TrajectoryColour(int index) {
  static const cv::Scalar kPalette[] = {
      {0, 0, 230},   {200, 90, 0},  {0, 160, 0},   {180, 0, 180},
      {0, 140, 255}, {160, 160, 0}, {60, 20, 140}, {255, 0, 120},
  };
  constexpr int kCount = sizeof(kPalette) / sizeof(kPalette[0]);
  return kPalette[((index % kCount) + kCount) % kCount];
}

cv::Mat RenderMap(const MapImage& map, const std::vector<TrajectoryOverlay>& trajectories,
                  const MapPngOptions& options) {
  std::string why;
  if (map.image.empty() || map.image.type() != CV_8UC1 || !(map.resolution_m > 0.0) ||
      !OptionsValid(options, &why))
    return cv::Mat();
  std::vector<std::vector<cv::Point2d>> paths(trajectories.size());
  for (std::size_t i = 0; i < trajectories.size(); ++i) {
    paths[i].reserve(trajectories[i].poses.size());
    for (const Pose2& pose : trajectories[i].poses)
      if (std::isfinite(pose.x) && std::isfinite(pose.y))
        paths[i].push_back(WorldToPixel(map, pose.translation()));
  }

  const cv::Rect rect = CropRect(map, paths, options);
  const int scale = options.scale;
  if (static_cast<std::int64_t>(rect.width) * scale > kMaxMapImageSide ||
      static_cast<std::int64_t>(rect.height) * scale > kMaxMapImageSide)
    return cv::Mat();
  cv::Mat grey(rect.size(), CV_8UC1, cv::Scalar(kUnknownPixel));
  const cv::Rect inside = rect & cv::Rect(0, 0, map.image.cols, map.image.rows);
  if (!inside.empty()) map.image(inside).copyTo(grey(inside - rect.tl()));
  cv::Mat canvas;
  cv::cvtColor(grey, canvas, cv::COLOR_GRAY2BGR);
  if (scale > 1) cv::resize(canvas, canvas, cv::Size(), scale, scale, cv::INTER_NEAREST);

  const int thickness = options.line_thickness_px;
  const int marker_px = std::max(4, 2 * thickness);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    if (paths[i].empty()) continue;
    const cv::Scalar& colour = trajectories[i].colour_bgr;
    std::vector<cv::Point> points;
    points.reserve(paths[i].size());
    for (const cv::Point2d& p : paths[i]) points.push_back(ToDrawPoint(p, rect, scale));
    cv::polylines(canvas, points, false, colour, thickness, cv::LINE_8, kShiftBits);
    const int r = marker_px << kShiftBits;
    cv::circle(canvas, points.front(), r, colour, cv::FILLED, cv::LINE_8, kShiftBits);
    cv::circle(canvas, points.front(), r, kBlack, 1, cv::LINE_8, kShiftBits);
    const cv::Point half(r, r);
    cv::rectangle(canvas, points.back() - half, points.back() + half, colour, cv::FILLED,
                  cv::LINE_8, kShiftBits);
    cv::rectangle(canvas, points.back() - half, points.back() + half, kBlack, 1, cv::LINE_8,
                  kShiftBits);
  }
  if (options.draw_scale_bar) DrawScaleBar(&canvas, scale / map.resolution_m);
  if (options.draw_legend) DrawLegend(&canvas, trajectories);
  return canvas;
}

Status WriteMapPng(const std::string& path, const MapImage& map,
                   const std::vector<TrajectoryOverlay>& trajectories,
                   const MapPngOptions& options) {
  std::string why;
  if (!OptionsValid(options, &why)) return Status::InvalidInput(path + ": " + why);
  if (map.image.empty() || map.image.type() != CV_8UC1)
    return Status::InvalidInput(path + ": map image must be a non-empty 8-bit grey image");
  if (!(map.resolution_m > 0.0)) return Status::InvalidInput(path + ": map resolution must be > 0");
  const cv::Mat canvas = RenderMap(map, trajectories, options);
  if (canvas.empty())
    return Status::InvalidInput(path + ": rendered map would exceed " +
                                std::to_string(kMaxMapImageSide) + " pixels a side");
  std::vector<std::uint8_t> png;
  if (Status s = EncodeImage(".png", canvas, &png); !s.ok())
    return Status::Internal(path + ": " + s.message());
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

}  // namespace hslam::mapping
