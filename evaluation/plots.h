#ifndef HSLAM_EVALUATION_PLOTS_H_
#define HSLAM_EVALUATION_PLOTS_H_

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pose2.h"
#include "core/status.h"
#include "core/trajectory_io.h"
#include "evaluation/relations.h"

namespace hslam::evaluation {

// A distinct colour per series index (BGR, the Tableau-10 palette without its grey; cycles
// after 9), none of them grey, black or white.
cv::Scalar SeriesColour(int index);

// A grid drawn under trajectories, in map_server form (the same three fields as
// mapping::MapImage): 8-bit grey, 254 free, 0 occupied, 205 unknown, row 0 at the top.
struct PlotMap {
  cv::Mat image;               // CV_8UC1; empty: no map, white background
  double resolution_m = 0.05;  // metres per pixel
  Pose2 origin;                // world pose of the lower-left corner of pixel (0, rows-1)
};

// One trajectory to draw.
struct PlotTrajectory {
  std::string label;  // legend text; empty: not in the legend
  cv::Scalar colour_bgr{0, 0, 255};
  std::vector<Pose2> poses;  // world frame, in order; non-finite poses are skipped
};

struct TrajectoryPlotOptions {
  // Output width; the height follows the framed area's aspect ratio.
  int width_px = 1600;
  // The scale shrinks so that the height stays within this.
  int max_height_px = 1400;
  // Drawn at the top; empty: no title row.
  std::string title;
  int line_thickness_px = 2;

  bool IsValid(std::string* why) const;
};

// All trajectories in one image at one scale (world x to the right, y up): over the map
// when it has an image, framed around its known cells and the trajectories (a trajectory
// far off the map is clipped at half a map size around it); each trajectory a polyline in its
// colour with a circle at its start and a square at its end, a legend and a labelled 1-2-5
// scale bar. With no pose and no map the image says "no trajectory". CV_8UC3 (BGR);
// empty only for invalid options.
cv::Mat RenderTrajectoryPlot(const std::vector<PlotTrajectory>& trajectories, const PlotMap& map,
                             const TrajectoryPlotOptions& options = {});

// One data series of a plot.
struct PlotSeries {
  std::string label;  // legend text; empty: not in the legend
  cv::Scalar colour_bgr{0, 0, 255};
  std::vector<cv::Point2d> points;  // (x, y); points with a non-finite coordinate are skipped
};

enum class AxisScale { kAuto, kLinear, kLog };

struct SeriesPlotOptions {
  int width_px = 1600;
  int height_px = 900;
  std::string title;    // empty: no title
  std::string x_label;  // axis titles; empty: none
  std::string y_label;
  // A polyline per series (one value per x, e.g. a pose error over time); false draws a
  // dot per point (scattered values, e.g. errors of relations of any length).
  bool connect_points = false;
  // kAuto is logarithmic when the largest y exceeds the smallest positive y by more than
  // log_range_ratio, linear otherwise. On a log axis y <= 0 is drawn at the bottom edge.
  AxisScale y_scale = AxisScale::kAuto;
  double log_range_ratio = 100.0;

  bool IsValid(std::string* why) const;
};

// A plot with framed axes, tick labels on round values (decades on a log axis), grid
// lines, axis titles, the title and a legend row under it; series drawn in order. With no
// finite point the axes are drawn around "no data". CV_8UC3 (BGR); empty only for invalid
// options.
cv::Mat RenderSeriesPlot(const std::vector<PlotSeries>& series,
                         const SeriesPlotOptions& options = {});

// `image` encoded as PNG and written atomically. Fails on an empty image or an unwritable
// path.
Status WritePng(const std::string& path, const cv::Mat& image);

// The translational error |δ.xy − r.xy| of each relation that `trajectory` matches, exactly
// as EvaluateRelations computes it, as (t1 − start_time_s, error_m), in relation order.
std::vector<cv::Point2d> RelationErrorsOverTime(const Trajectory& trajectory,
                                                const std::vector<Relation>& relations,
                                                double start_time_s,
                                                const RelationMetricOptions& options = {});

// The position error |T_groundtruth_estimate·p.xy − g.xy| of each estimated pose with a
// ground-truth pose within max_time_difference_s (as ComputeAte pairs them), as
// (t − start_time_s, error_m), in time order.
std::vector<cv::Point2d> PositionErrorsOverTime(const Trajectory& estimate,
                                                const Trajectory& groundtruth,
                                                const Pose2& T_groundtruth_estimate,
                                                double start_time_s, double max_time_difference_s);

}  // namespace hslam::evaluation

#endif  // HSLAM_EVALUATION_PLOTS_H_
