// Comparison plots of `hslam compare`: trajectories over a map and error series over time.
// Drawn with OpenCV core/imgproc only; text in the Hershey simplex font, sized for images
// about 1600 px wide.
#include "evaluation/plots.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "core/file_io.h"
#include "core/image_codec.h"
#include "evaluation/trajectory_metrics.h"

namespace hslam::evaluation {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
// map_server's unknown pixel (mapping::kUnknownPixel; evaluation sits beside mapping).
constexpr std::uint8_t kUnknownPixel = 205;
// Sub-pixel bits for OpenCV drawing: vertices at 1/16 pixel, so lines do not jitter.
constexpr int kShiftBits = 4;
constexpr double kShiftScale = 1 << kShiftBits;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

const cv::Scalar kBlack(0, 0, 0);
const cv::Scalar kWhite(255, 255, 255);
const cv::Scalar kDarkGrey(80, 80, 80);
const cv::Scalar kGridGrey(225, 225, 225);
const cv::Scalar kMinorGridGrey(242, 242, 242);

// Text sizes: titles, labels (legend, axis titles, scale bar), tick labels.
struct FontStyle {
  double scale;
  int thickness;
};
constexpr FontStyle kTitleFont{1.1, 2};
constexpr FontStyle kLabelFont{0.8, 2};
constexpr FontStyle kTickFont{0.7, 1};

cv::Size TextSize(const std::string& text, FontStyle font) {
  int baseline = 0;
  return cv::getTextSize(text, kFont, font.scale, font.thickness, &baseline);
}

// Draws `text` with its left end at x (centred on x for align 0, right end for align 1)
// and its vertical middle at y.
void DrawText(cv::Mat* canvas, const std::string& text, double x, double y, FontStyle font,
              const cv::Scalar& colour, int align = -1) {
  const cv::Size size = TextSize(text, font);
  const double left = align < 0 ? x : (align == 0 ? x - size.width / 2.0 : x - size.width);
  cv::putText(*canvas, text,
              cv::Point(static_cast<int>(std::lround(left)),
                        static_cast<int>(std::lround(y + size.height / 2.0))),
              kFont, font.scale, colour, font.thickness, cv::LINE_AA);
}

cv::Point ToShifted(double x, double y) {
  return {static_cast<int>(std::lround(std::clamp(x, -1e6, 1e6) * kShiftScale)),
          static_cast<int>(std::lround(std::clamp(y, -1e6, 1e6) * kShiftScale))};
}

// The largest 1-2-5 value not above `limit` (limit > 0).
double RoundDown125(double limit) {
  const double decade = std::pow(10.0, std::floor(std::log10(limit)));
  for (const double mantissa : {5.0, 2.0, 1.0})
    if (mantissa * decade <= limit * (1 + 1e-9)) return mantissa * decade;
  return decade;
}

// "%g" with short exponents: 0.001, 1e-5, 2e6.
std::string FormatTick(double value) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", std::abs(value) < 1e-12 ? 0.0 : value);
  std::string label = text;
  const std::size_t e = label.find('e');
  if (e != std::string::npos) {
    std::size_t digits = e + 1;
    if (label[digits] == '+') label.erase(digits, 1);
    if (label[digits] == '-') ++digits;
    while (digits + 1 < label.size() && label[digits] == '0') label.erase(digits, 1);
  }
  return label;
}

// A legend box, top-right at (right, top): a colour swatch and a label per entry, then a
// row explaining the start (circle) and end (square) markers.
void DrawLegendBox(cv::Mat* canvas, const std::vector<std::pair<std::string, cv::Scalar>>& entries,
                   int right, int top) {
  if (entries.empty()) return;
  constexpr int kSwatchPx = 44;
  constexpr int kRowPx = 34;
  const std::string start_label = "start", end_label = "end";
  int text_width = 0;
  for (const auto& entry : entries)
    text_width = std::max(text_width, TextSize(entry.first, kLabelFont).width);
  const int markers_width = 2 * (22 + TextSize(start_label, kLabelFont).width) + 10;
  const int width = std::max(12 + kSwatchPx + 12 + text_width, markers_width) + 14;
  const int rows = static_cast<int>(entries.size()) + 1;
  const cv::Rect box(right - width, top, width, 10 + kRowPx * rows);
  cv::Mat roi = (*canvas)(box & cv::Rect(0, 0, canvas->cols, canvas->rows));
  // A mostly opaque white box: the map stays faintly visible under it.
  cv::addWeighted(roi, 0.15, cv::Mat(roi.size(), roi.type(), kWhite), 0.85, 0.0, roi);
  cv::rectangle(*canvas, box, kDarkGrey, 1);
  const auto row_y = [&](int row) { return top + 5 + kRowPx * row + kRowPx / 2; };
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int y = row_y(static_cast<int>(i));
    cv::line(*canvas, {box.x + 12, y}, {box.x + 12 + kSwatchPx, y}, entries[i].second, 5,
             cv::LINE_AA);
    DrawText(canvas, entries[i].first, box.x + 24 + kSwatchPx, y, kLabelFont, kBlack);
  }
  const int y = row_y(rows - 1);
  int x = box.x + 12;
  cv::circle(*canvas, {x + 7, y}, 7, kDarkGrey, cv::FILLED, cv::LINE_AA);
  DrawText(canvas, start_label, x + 22, y, kLabelFont, kDarkGrey);
  x += 22 + TextSize(start_label, kLabelFont).width + 20;
  cv::rectangle(*canvas, cv::Rect(x, y - 7, 14, 14), kDarkGrey, cv::FILLED);
  DrawText(canvas, end_label, x + 22, y, kLabelFont, kDarkGrey);
}

// World rectangle [x0, x1] × [y0, y1].
struct WorldBox {
  double x0 = kInfinity, y0 = kInfinity, x1 = -kInfinity, y1 = -kInfinity;
  bool empty() const { return !(x0 <= x1 && y0 <= y1); }
  void Add(double x, double y) {
    x0 = std::min(x0, x);
    y0 = std::min(y0, y);
    x1 = std::max(x1, x);
    y1 = std::max(y1, y);
  }
};

// The world box of the map's known (non-205) pixels; empty when none is known.
WorldBox KnownMapBox(const PlotMap& map) {
  WorldBox box;
  std::vector<cv::Point> known;
  cv::findNonZero(map.image != kUnknownPixel, known);
  if (known.empty()) return box;
  const cv::Rect r = cv::boundingRect(known);
  for (const int col : {r.x, r.x + r.width}) {
    for (const int row : {r.y, r.y + r.height}) {
      const Eigen::Vector2d p_world =
          map.origin *
          Eigen::Vector2d(col * map.resolution_m, (map.image.rows - row) * map.resolution_m);
      box.Add(p_world.x(), p_world.y());
    }
  }
  return box;
}

void DrawScaleBar(cv::Mat* canvas, double pixels_per_m, const cv::Rect& area) {
  const double length_m = RoundDown125(area.width / 5.0 / pixels_per_m);
  const int length_px = std::max(1, static_cast<int>(std::lround(length_m * pixels_per_m)));
  const std::string label = FormatTick(length_m) + " m";
  const cv::Size text = TextSize(label, kLabelFont);
  const int left = area.x + 16;
  const int bar_y = area.y + area.height - 18;
  const cv::Rect box(left - 10, bar_y - text.height - 26, std::max(length_px, text.width) + 20,
                     text.height + 38);
  cv::rectangle(*canvas, box, kWhite, cv::FILLED);
  cv::rectangle(*canvas, box, kDarkGrey, 1);
  cv::line(*canvas, {left, bar_y}, {left + length_px, bar_y}, kBlack, 3);
  cv::line(*canvas, {left, bar_y - 8}, {left, bar_y}, kBlack, 2);
  cv::line(*canvas, {left + length_px, bar_y - 8}, {left + length_px, bar_y}, kBlack, 2);
  DrawText(canvas, label, left, bar_y - 12 - text.height / 2.0, kLabelFont, kBlack);
}

// Ticks of one axis: positions in data units (log10 of the value on a log axis) and labels.
struct Axis {
  bool log = false;
  double lo = 0.0, hi = 1.0;  // data range shown (log10 units on a log axis)
  std::vector<double> major;  // tick positions, labelled
  std::vector<double> minor;  // unlabelled grid positions
};

// Round ticks about (hi − lo) / target_ticks apart, the range widened to whole steps.
// Values beyond ±1e12 are clamped, so the step stays finite.
Axis LinearAxis(double lo, double hi, int target_ticks) {
  Axis axis;
  lo = std::clamp(lo, -1e12, 1e12);
  hi = std::clamp(hi, -1e12, 1e12);
  if (!(hi > lo)) {
    const double pad = std::max(1.0, std::abs(lo) * 0.1);
    lo -= pad;
    hi += pad;
  }
  const double step = RoundDown125((hi - lo) / target_ticks);
  axis.lo = std::floor(lo / step + 1e-9) * step;
  axis.hi = std::ceil(hi / step - 1e-9) * step;
  const int steps = static_cast<int>(std::lround((axis.hi - axis.lo) / step));
  for (int k = 0; k <= std::min(steps, 4 * target_ticks); ++k)
    axis.major.push_back(axis.lo + k * step);
  return axis;
}

Axis LogAxis(double lo_positive, double hi) {
  Axis axis;
  axis.log = true;
  axis.lo = std::floor(std::log10(lo_positive));
  axis.hi = std::ceil(std::log10(hi));
  if (axis.hi <= axis.lo) axis.hi = axis.lo + 1;
  for (double d = axis.lo; d <= axis.hi + 1e-9; d += 1.0) {
    axis.major.push_back(d);
    if (d < axis.hi)
      for (int m = 2; m <= 9; ++m) axis.minor.push_back(d + std::log10(m));
  }
  return axis;
}

std::string AxisLabel(const Axis& axis, double position) {
  return FormatTick(axis.log ? std::pow(10.0, position) : position);
}

// Legend entries of the series plot, side by side in rows no wider than `width_px`.
constexpr int kRowSwatchPx = 40;
constexpr int kRowGapPx = 36;
constexpr int kRowHeightPx = 36;

int RowEntryWidth(const std::string& label) {
  return kRowSwatchPx + 10 + TextSize(label, kLabelFont).width;
}

std::vector<std::vector<std::size_t>> LegendRows(
    const std::vector<std::pair<std::string, cv::Scalar>>& entries, int width_px) {
  std::vector<std::vector<std::size_t>> rows;
  int used = 0;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const int width = RowEntryWidth(entries[i].first);
    if (rows.empty() || used + kRowGapPx + width > width_px) {
      rows.emplace_back();
      used = -kRowGapPx;
    }
    rows.back().push_back(i);
    used += kRowGapPx + width;
  }
  return rows;
}

}  // namespace

cv::Scalar SeriesColour(int index) {
  // Tableau 10 without its grey, in BGR.
  static const cv::Scalar kPalette[] = {
      {180, 119, 31}, {14, 127, 255},  {44, 160, 44},  {40, 39, 214},  {189, 103, 148},
      {75, 86, 140},  {194, 119, 227}, {34, 189, 188}, {207, 190, 23},
  };
  constexpr int kCount = sizeof(kPalette) / sizeof(kPalette[0]);
  return kPalette[((index % kCount) + kCount) % kCount];
}

bool TrajectoryPlotOptions::IsValid(std::string* why) const {
  if (width_px < 200 || width_px > 10000 || max_height_px < 200 || max_height_px > 10000) {
    *why = "width_px and max_height_px must be in 200..10000";
    return false;
  }
  if (line_thickness_px < 1 || line_thickness_px > 20) {
    *why = "line_thickness_px must be in 1..20";
    return false;
  }
  return true;
}

cv::Mat RenderTrajectoryPlot(const std::vector<PlotTrajectory>& trajectories, const PlotMap& map,
                             const TrajectoryPlotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return cv::Mat();
  const bool has_map = !map.image.empty() && map.image.type() == CV_8UC1 && map.resolution_m > 0.0;
  WorldBox frame = has_map ? KnownMapBox(map) : WorldBox();
  WorldBox limit;  // a trajectory far off the map is clipped at half a map size around it
  if (!frame.empty()) {
    const double margin_m = 0.5 * std::max(frame.x1 - frame.x0, frame.y1 - frame.y0);
    limit.Add(frame.x0 - margin_m, frame.y0 - margin_m);
    limit.Add(frame.x1 + margin_m, frame.y1 + margin_m);
  }
  for (const PlotTrajectory& trajectory : trajectories) {
    for (const Pose2& p : trajectory.poses) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      if (limit.empty())  // ±1e9 m keeps the frame's size finite
        frame.Add(std::clamp(p.x, -1e9, 1e9), std::clamp(p.y, -1e9, 1e9));
      else
        frame.Add(std::clamp(p.x, limit.x0, limit.x1), std::clamp(p.y, limit.y0, limit.y1));
    }
  }

  const int title_px = options.title.empty() ? 0 : 56;
  constexpr int kMarginPx = 24;
  if (frame.empty()) {
    cv::Mat canvas(options.width_px * 9 / 16, options.width_px, CV_8UC3, kWhite);
    if (!options.title.empty())
      DrawText(&canvas, options.title, canvas.cols / 2.0, 30, kTitleFont, kBlack, 0);
    DrawText(&canvas, "no trajectory", canvas.cols / 2.0, canvas.rows / 2.0, kTitleFont, kDarkGrey,
             0);
    return canvas;
  }
  // At least 2 m either way, so a single pose or a straight line still gets a frame.
  const double cx = 0.5 * (frame.x0 + frame.x1), cy = 0.5 * (frame.y0 + frame.y1);
  const double width_m = std::max(frame.x1 - frame.x0, 2.0) * 1.04;
  const double height_m = std::max(frame.y1 - frame.y0, 2.0) * 1.04;
  const int area_w = options.width_px - 2 * kMarginPx;
  const int max_area_h = options.max_height_px - title_px - 2 * kMarginPx;
  const double pixels_per_m = std::min(area_w / width_m, max_area_h / height_m);
  const int area_h = std::max(1, static_cast<int>(std::ceil(height_m * pixels_per_m)));
  cv::Mat canvas(title_px + area_h + 2 * kMarginPx, options.width_px, CV_8UC3, kWhite);
  const cv::Rect area(kMarginPx, title_px + kMarginPx, area_w, area_h);
  // Canvas pixel centre (u, v) ↔ world: x = x_left + (u - area.x + 0.5) / ppm, y likewise
  // downwards from y_top.
  const double x_left = cx - area.width / 2.0 / pixels_per_m;
  const double y_top = cy + area.height / 2.0 / pixels_per_m;
  const auto to_canvas = [&](double x, double y) {
    return cv::Point2d(area.x + (x - x_left) * pixels_per_m - 0.5,
                       area.y + (y_top - y) * pixels_per_m - 0.5);
  };

  cv::Mat background(area.size(), CV_8UC1, cv::Scalar(has_map ? kUnknownPixel : 255));
  if (has_map) {
    // Affine map from area pixel (u, v) to map pixel (col, row), both at pixel centres:
    // world = (x_left + (u + 0.5)/ppm, y_top − (v + 0.5)/ppm), p = origin⁻¹·world,
    // col = p.x/res − 0.5, row = rows − p.y/res − 0.5.
    const double c = std::cos(map.origin.yaw), s = std::sin(map.origin.yaw);
    const double k = 1.0 / (pixels_per_m * map.resolution_m);
    const double wx0 = x_left + 0.5 / pixels_per_m - map.origin.x;
    const double wy0 = y_top - 0.5 / pixels_per_m - map.origin.y;
    // p.x = c·wx + s·wy, p.y = −s·wx + c·wy with wx = wx0 + u/ppm, wy = wy0 − v/ppm.
    const double px0 = c * wx0 + s * wy0, py0 = -s * wx0 + c * wy0;
    const cv::Matx23d M(c * k, -s * k, px0 / map.resolution_m - 0.5,  //
                        s * k, c * k, map.image.rows - py0 / map.resolution_m - 0.5);
    // Zoomed out, nearest sampling would drop thin walls; blend instead.
    const int interpolation = k > 1.0 ? cv::INTER_LINEAR : cv::INTER_NEAREST;
    cv::warpAffine(map.image, background, M, area.size(), interpolation | cv::WARP_INVERSE_MAP,
                   cv::BORDER_CONSTANT, cv::Scalar(kUnknownPixel));
  }
  cv::cvtColor(background, canvas(area), cv::COLOR_GRAY2BGR);
  cv::rectangle(canvas, area, kDarkGrey, 1);

  cv::Mat plot = canvas(area);
  const int thickness = options.line_thickness_px;
  const int marker_px = std::max(6, 3 * thickness);
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (const PlotTrajectory& trajectory : trajectories) {
    std::vector<cv::Point> points;
    points.reserve(trajectory.poses.size());
    for (const Pose2& p : trajectory.poses) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      const cv::Point2d q = to_canvas(p.x, p.y) - cv::Point2d(area.x, area.y);
      points.push_back(ToShifted(q.x, q.y));
    }
    if (!trajectory.label.empty()) legend.push_back({trajectory.label, trajectory.colour_bgr});
    if (points.empty()) continue;
    cv::polylines(plot, points, false, trajectory.colour_bgr, thickness, cv::LINE_AA, kShiftBits);
    const int r = marker_px << kShiftBits;
    cv::circle(plot, points.front(), r, trajectory.colour_bgr, cv::FILLED, cv::LINE_AA, kShiftBits);
    cv::circle(plot, points.front(), r, kBlack, 1, cv::LINE_AA, kShiftBits);
    const cv::Point half(r, r);
    cv::rectangle(plot, points.back() - half, points.back() + half, trajectory.colour_bgr,
                  cv::FILLED, cv::LINE_8, kShiftBits);
    cv::rectangle(plot, points.back() - half, points.back() + half, kBlack, 1, cv::LINE_8,
                  kShiftBits);
  }
  if (!options.title.empty())
    DrawText(&canvas, options.title, canvas.cols / 2.0, 8 + title_px / 2.0, kTitleFont, kBlack, 0);
  DrawLegendBox(&canvas, legend, area.x + area.width - 12, area.y + 12);
  DrawScaleBar(&canvas, pixels_per_m, area);
  return canvas;
}

bool SeriesPlotOptions::IsValid(std::string* why) const {
  if (width_px < 300 || width_px > 10000 || height_px < 200 || height_px > 10000) {
    *why = "width_px must be in 300..10000 and height_px in 200..10000";
    return false;
  }
  if (!(log_range_ratio > 1.0)) {
    *why = "log_range_ratio must be > 1";
    return false;
  }
  return true;
}

cv::Mat RenderSeriesPlot(const std::vector<PlotSeries>& series, const SeriesPlotOptions& options) {
  std::string why;
  if (!options.IsValid(&why)) return cv::Mat();
  cv::Mat canvas(options.height_px, options.width_px, CV_8UC3, kWhite);

  // Data ranges over the finite points.
  double x_min = kInfinity, x_max = -kInfinity, y_min = kInfinity, y_max = -kInfinity;
  double y_min_positive = kInfinity;
  for (const PlotSeries& s : series) {
    for (const cv::Point2d& p : s.points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      x_min = std::min(x_min, p.x);
      x_max = std::max(x_max, p.x);
      y_min = std::min(y_min, p.y);
      y_max = std::max(y_max, p.y);
      if (p.y > 0) y_min_positive = std::min(y_min_positive, p.y);
    }
  }
  const bool has_data = x_min <= x_max;
  bool log_y = options.y_scale == AxisScale::kLog;
  if (options.y_scale == AxisScale::kAuto)
    log_y = has_data && y_max > 0 && y_max > options.log_range_ratio * y_min_positive;
  if (log_y && !(y_max > 0)) log_y = false;  // nothing positive to put on a log axis

  const Axis x_axis = has_data
                          ? LinearAxis(x_min >= 0 && x_min < 0.2 * x_max ? 0.0 : x_min, x_max, 8)
                          : LinearAxis(0.0, 1.0, 5);
  // A log axis spans at most 8 decades below the largest value: one near-zero error does
  // not squash the rest.
  const Axis y_axis = !has_data ? LinearAxis(0.0, 1.0, 5)
                      : log_y   ? LogAxis(std::max(y_min_positive, y_max * 1e-8), y_max)
                                : LinearAxis(y_min >= 0 ? 0.0 : y_min, y_max, 6);

  // Layout: title, legend row, plot area, tick labels and axis titles.
  std::vector<std::pair<std::string, cv::Scalar>> legend;
  for (const PlotSeries& s : series)
    if (!s.label.empty()) legend.push_back({s.label, s.colour_bgr});
  const int title_px = options.title.empty() ? 16 : 60;
  const int legend_width_px = options.width_px - 80;
  const std::vector<std::vector<std::size_t>> legend_rows = LegendRows(legend, legend_width_px);
  const int legend_px =
      legend.empty() ? 0 : 8 + kRowHeightPx * static_cast<int>(legend_rows.size());
  int tick_width = 0;
  for (const double t : y_axis.major)
    tick_width = std::max(tick_width, TextSize(AxisLabel(y_axis, t), kTickFont).width);
  const int left_px = 30 + (options.y_label.empty() ? 0 : 40) + tick_width;
  const int bottom_px = 40 + (options.x_label.empty() ? 0 : 44);
  const cv::Rect area(left_px, title_px + legend_px, options.width_px - left_px - 40,
                      options.height_px - title_px - legend_px - bottom_px);
  if (area.width < 50 || area.height < 50) return cv::Mat();
  // The axis ranges map onto the area inset by a few pixels, so that points on the range
  // ends are drawn whole inside the frame.
  constexpr int kInsetPx = 10;
  const auto to_u = [&](double x) {
    return area.x + kInsetPx +
           (x - x_axis.lo) / (x_axis.hi - x_axis.lo) * (area.width - 2 * kInsetPx);
  };
  const auto to_v_position = [&](double position) {
    return area.y + area.height - kInsetPx -
           (position - y_axis.lo) / (y_axis.hi - y_axis.lo) * (area.height - 2 * kInsetPx);
  };
  const auto to_v = [&](double y) {
    double position = y;
    if (y_axis.log) position = y > 0 ? std::log10(y) : y_axis.lo;
    return to_v_position(std::clamp(position, y_axis.lo, y_axis.hi));
  };

  // Grid, ticks and tick labels.
  for (const double m : y_axis.minor) {
    const int v = static_cast<int>(std::lround(to_v_position(m)));
    cv::line(canvas, {area.x, v}, {area.x + area.width, v}, kMinorGridGrey, 1);
  }
  for (const double t : y_axis.major) {
    const int v = static_cast<int>(std::lround(to_v_position(t)));
    cv::line(canvas, {area.x, v}, {area.x + area.width, v}, kGridGrey, 1);
    cv::line(canvas, {area.x - 8, v}, {area.x, v}, kBlack, 1);
    DrawText(&canvas, AxisLabel(y_axis, t), area.x - 12, v, kTickFont, kBlack, 1);
  }
  for (const double t : x_axis.major) {
    const int u = static_cast<int>(std::lround(to_u(t)));
    cv::line(canvas, {u, area.y}, {u, area.y + area.height}, kGridGrey, 1);
    cv::line(canvas, {u, area.y + area.height}, {u, area.y + area.height + 8}, kBlack, 1);
    DrawText(&canvas, AxisLabel(x_axis, t), u, area.y + area.height + 24, kTickFont, kBlack, 0);
  }

  // Series, clipped to the plot area.
  cv::Mat plot = canvas(area);
  for (const PlotSeries& s : series) {
    std::vector<cv::Point> points;
    points.reserve(s.points.size());
    for (const cv::Point2d& p : s.points) {
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) continue;
      points.push_back(ToShifted(to_u(p.x) - area.x, to_v(p.y) - area.y));
    }
    if (options.connect_points && points.size() > 1) {
      cv::polylines(plot, points, false, s.colour_bgr, 2, cv::LINE_AA, kShiftBits);
    } else {
      for (const cv::Point& p : points)
        cv::circle(plot, p, 3 << kShiftBits, s.colour_bgr, cv::FILLED, cv::LINE_AA, kShiftBits);
    }
  }
  cv::rectangle(canvas, area, kBlack, 1);
  if (!has_data)
    DrawText(&canvas, "no data", area.x + area.width / 2.0, area.y + area.height / 2.0, kTitleFont,
             kDarkGrey, 0);

  // Titles.
  if (!options.title.empty())
    DrawText(&canvas, options.title, canvas.cols / 2.0, title_px / 2.0 + 4, kTitleFont, kBlack, 0);
  if (!options.x_label.empty())
    DrawText(&canvas, options.x_label, area.x + area.width / 2.0, area.y + area.height + 40 + 24,
             kLabelFont, kBlack, 0);
  if (!options.y_label.empty()) {
    // Drawn horizontally into a strip, then turned a quarter counter-clockwise.
    const cv::Size size = TextSize(options.y_label, kLabelFont);
    cv::Mat strip(size.height + 16, size.width + 8, CV_8UC3, kWhite);
    DrawText(&strip, options.y_label, 4, strip.rows / 2.0, kLabelFont, kBlack);
    cv::rotate(strip, strip, cv::ROTATE_90_COUNTERCLOCKWISE);
    const int top = std::max(0, area.y + area.height / 2 - strip.rows / 2);
    const cv::Rect target(10, top, strip.cols, std::min(strip.rows, canvas.rows - top));
    strip(cv::Rect(0, 0, target.width, target.height)).copyTo(canvas(target));
  }
  // Legend: rows under the title, entries side by side, each row centred.
  for (std::size_t r = 0; r < legend_rows.size(); ++r) {
    int total = -kRowGapPx;
    for (const std::size_t i : legend_rows[r]) total += kRowGapPx + RowEntryWidth(legend[i].first);
    int x = std::max(10, (options.width_px - total) / 2);
    const int y = title_px + kRowHeightPx / 2 + kRowHeightPx * static_cast<int>(r);
    for (const std::size_t i : legend_rows[r]) {
      const auto& [label, colour] = legend[i];
      if (options.connect_points) {
        cv::line(canvas, {x, y}, {x + kRowSwatchPx, y}, colour, 4, cv::LINE_AA);
      } else {
        cv::circle(canvas, {x + kRowSwatchPx / 2, y}, 7, colour, cv::FILLED, cv::LINE_AA);
      }
      DrawText(&canvas, label, x + kRowSwatchPx + 10, y, kLabelFont, kBlack);
      x += RowEntryWidth(label) + kRowGapPx;
    }
  }
  return canvas;
}

Status WritePng(const std::string& path, const cv::Mat& image) {
  if (image.empty()) return Status::InvalidInput(path + ": no image to write");
  std::vector<std::uint8_t> png;
  if (Status s = EncodeImage(".png", image, &png); !s.ok())
    return Status::Internal(path + ": " + s.message());
  return WriteFileAtomically(path, std::string(png.begin(), png.end()));
}

std::vector<cv::Point2d> RelationErrorsOverTime(const Trajectory& trajectory,
                                                const std::vector<Relation>& relations,
                                                double start_time_s,
                                                const RelationMetricOptions& options) {
  const TimeSortedTrajectory poses(trajectory);
  std::vector<cv::Point2d> errors;
  errors.reserve(relations.size());
  for (const Relation& relation : relations) {
    const StampedPose* p1 = poses.Nearest(relation.t1_s, options.max_time_difference_s);
    const StampedPose* p2 = poses.Nearest(relation.t2_s, options.max_time_difference_s);
    if (p1 == nullptr || p2 == nullptr) continue;
    // δ = P1⁻¹·P2 against the relation, as in EvaluateRelations (Kümmerle et al. 2009).
    const Pose2 delta = Between(p1->pose, p2->pose);
    errors.emplace_back(relation.t1_s - start_time_s,
                        std::hypot(delta.x - relation.T_1_2.x, delta.y - relation.T_1_2.y));
  }
  return errors;
}

std::vector<cv::Point2d> PositionErrorsOverTime(const Trajectory& estimate,
                                                const Trajectory& groundtruth,
                                                const Pose2& T_groundtruth_estimate,
                                                double start_time_s, double max_time_difference_s) {
  const TimeSortedTrajectory sorted_estimate(estimate);
  const TimeSortedTrajectory sorted_groundtruth(groundtruth);
  std::vector<cv::Point2d> errors;
  errors.reserve(estimate.size());
  for (const StampedPose& stamped : sorted_estimate.poses()) {
    const StampedPose* truth = sorted_groundtruth.Nearest(stamped.time_s, max_time_difference_s);
    if (truth == nullptr) continue;
    const Pose2 aligned = T_groundtruth_estimate * stamped.pose;
    errors.emplace_back(stamped.time_s - start_time_s,
                        std::hypot(aligned.x - truth->pose.x, aligned.y - truth->pose.y));
  }
  return errors;
}

}  // namespace hslam::evaluation
