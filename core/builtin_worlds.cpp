#include "core/builtin_worlds.h"

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <utility>

namespace hslam {
namespace {

constexpr double kResolutionM = 0.05;
constexpr double kWallM = 0.2;    // wall thickness
constexpr double kMarginM = 0.5;  // free border around the outer walls
constexpr char kOffice[] = "office";
constexpr char kCorridorLoop[] = "corridor-loop";

// Draws walls and furniture on a raster in world coordinates (metres, y up). The building
// spans [0, width] x [0, height]; the raster adds a free margin so the outer walls'
// bounding box is the building's.
class Canvas {
 public:
  Canvas(double width_m, double height_m)
      : origin_(-kMarginM, -kMarginM),
        cells_(Cells(height_m + 2 * kMarginM), Cells(width_m + 2 * kMarginM), CV_8UC1,
               cv::Scalar(World::kFreeCell)) {
    Outline(0.0, 0.0, width_m, height_m);
  }

  // Fills the box [x0, x1] x [y0, y1] (corners rounded to the cell grid).
  void Box(double x0, double y0, double x1, double y1, std::uint8_t value = World::kWallCell) {
    const int col0 = Cells(x0 - origin_.x());
    const int col1 = Cells(x1 - origin_.x());
    const int up0 = Cells(y0 - origin_.y());
    const int up1 = Cells(y1 - origin_.y());
    const cv::Rect rect(col0, cells_.rows - up1, col1 - col0, up1 - up0);
    cells_(rect & cv::Rect(0, 0, cells_.cols, cells_.rows)).setTo(cv::Scalar(value));
  }
  // The walls of a rectangle whose outer edges are [x0, x1] x [y0, y1].
  void Outline(double x0, double y0, double x1, double y1) {
    Box(x0, y0, x1, y0 + kWallM);
    Box(x0, y1 - kWallM, x1, y1);
    Box(x0, y0, x0 + kWallM, y1);
    Box(x1 - kWallM, y0, x1, y1);
  }
  // A horizontal wall whose lower face is at y, and a vertical one whose left face is at x.
  void HWall(double y, double x0, double x1) { Box(x0, y, x1, y + kWallM); }
  void VWall(double x, double y0, double y1) { Box(x, y0, x + kWallM, y1); }
  // A door gap in a horizontal wall (lower face y) or a vertical wall (left face x).
  void HDoor(double x_center, double y, double width_m) {
    Box(x_center - width_m / 2, y, x_center + width_m / 2, y + kWallM, World::kFreeCell);
  }
  void VDoor(double x, double y_center, double width_m) {
    Box(x, y_center - width_m / 2, x + kWallM, y_center + width_m / 2, World::kFreeCell);
  }
  void Pillar(double x, double y, double radius_m) {
    cv::circle(cells_, Pixel(x, y), Cells(radius_m), cv::Scalar(World::kWallCell), cv::FILLED);
  }
  // A w x h rectangle centred at (x, y) and turned by yaw: furniture not aligned with the
  // walls, so that scan matching also sees oblique edges.
  void RotatedBox(double x, double y, double w, double h, double yaw_rad) {
    const double c = std::cos(yaw_rad);
    const double s = std::sin(yaw_rad);
    const int signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    cv::Point corners[4];
    for (int i = 0; i < 4; ++i) {
      const double dx = 0.5 * signs[i][0] * w;
      const double dy = 0.5 * signs[i][1] * h;
      corners[i] = Pixel(x + c * dx - s * dy, y + s * dx + c * dy);
    }
    cv::fillConvexPoly(cells_, corners, 4, cv::Scalar(World::kWallCell));
  }

  World Finish() { return World(std::move(cells_), kResolutionM, origin_); }

 private:
  static int Cells(double length_m) {
    return static_cast<int>(std::lround(length_m / kResolutionM));
  }
  cv::Point Pixel(double x, double y) const {
    return {static_cast<int>(std::floor((x - origin_.x()) / kResolutionM)),
            cells_.rows - 1 - static_cast<int>(std::floor((y - origin_.y()) / kResolutionM))};
  }

  Eigen::Vector2d origin_;
  cv::Mat cells_;
};

BuiltinWorld MakeOffice() {
  // 30 m x 20 m. A corridor free over y in [9, 11]; rooms B1..B3 below it, T1..T4 above.
  Canvas canvas(30.0, 20.0);
  canvas.HWall(8.8, 0.0, 30.0);    // corridor, south wall
  canvas.HWall(11.0, 0.0, 30.0);   // corridor, north wall
  canvas.VWall(9.9, 0.0, 8.8);     // B1 | B2
  canvas.VWall(19.9, 0.0, 8.8);    // B2 | B3
  canvas.VWall(7.4, 11.2, 20.0);   // T1 | T2
  canvas.VWall(14.9, 11.2, 20.0);  // T2 | T3
  canvas.VWall(22.4, 11.2, 20.0);  // T3 | T4
  for (double x : {5.0, 15.0, 25.0}) canvas.HDoor(x, 8.8, 1.2);
  for (double x : {3.5, 11.0, 19.0, 26.0}) canvas.HDoor(x, 11.0, 1.2);
  // Pilasters along the corridor's south wall break its symmetry.
  for (double x : {8.0, 18.0, 28.0}) canvas.Box(x - 0.2, 9.0, x + 0.2, 9.2);
  // B1: a table, a pillar, a shelf on the west wall.
  canvas.Box(2.0, 2.5, 4.0, 3.5);
  canvas.Pillar(7.5, 3.0, 0.25);
  canvas.Box(0.2, 5.0, 0.6, 7.5);
  // B2: a free-standing partition and a sofa at an angle.
  canvas.Box(12.5, 4.0, 17.5, 4.2);
  canvas.RotatedBox(17.5, 6.8, 1.8, 0.8, 0.5);
  // B3: two desks and a pillar.
  canvas.Box(22.0, 2.0, 24.0, 3.0);
  canvas.Box(26.0, 2.0, 28.0, 3.0);
  canvas.Pillar(27.5, 6.0, 0.3);
  // T1: a table. T2: two pillars. T3: an oblique table. T4: shelves and a table.
  canvas.Box(2.5, 15.0, 5.0, 16.5);
  canvas.Pillar(10.0, 17.0, 0.3);
  canvas.Pillar(12.5, 14.5, 0.2);
  canvas.RotatedBox(18.5, 16.5, 2.0, 1.0, -0.4);
  canvas.Box(28.8, 13.0, 29.8, 18.0);
  canvas.Box(24.5, 15.5, 26.5, 17.0);

  BuiltinWorld out;
  out.name = kOffice;
  out.world = canvas.Finish();
  out.route.start_pose = Pose2(1.5, 10.0, 0.0);
  // clang-format off
  out.route.waypoints_m = {
      // B1: round the table.
      {5.0, 10.0}, {5.0, 7.0}, {1.3, 5.0}, {1.3, 1.3}, {5.5, 1.3}, {5.0, 7.0}, {5.0, 10.0},
      // B2: round the partition.
      {15.0, 10.0}, {15.0, 6.0}, {11.5, 5.5}, {11.5, 2.5}, {18.5, 2.5}, {18.5, 5.0},
      {15.0, 6.0}, {15.0, 10.0},
      // T3: round the oblique table.
      {19.0, 10.0}, {19.0, 13.5}, {16.5, 14.0}, {16.5, 18.5}, {21.0, 18.5}, {21.0, 14.0},
      {19.0, 13.5}, {19.0, 10.0},
      // B3: between the desks.
      {25.0, 10.0}, {25.0, 6.5}, {25.0, 1.2}, {21.0, 1.2}, {21.0, 4.5}, {25.0, 6.5},
      {25.0, 10.0},
      // Back west along the corridor, past T1 and T2, to the start.
      {1.5, 10.0}};
  // clang-format on
  return out;
}

BuiltinWorld MakeCorridorLoop() {
  // 70 m x 40 m. The ring corridor is free over [5, 65] x [5, 35] minus [7, 63] x [7, 33];
  // rooms lie between it and the outer walls, and between it and the inner courtyard.
  Canvas canvas(70.0, 40.0);
  canvas.Outline(4.8, 4.8, 65.2, 35.2);    // the corridor's outer walls
  canvas.Outline(7.0, 7.0, 63.0, 33.0);    // the corridor's inner walls
  canvas.Outline(12.0, 12.0, 58.0, 28.0);  // the courtyard behind the inner rooms
  // Room partitions, perpendicular to the corridor (hidden from it but for the doors).
  for (double x : {12.0, 20.0, 28.0, 36.0, 44.0, 52.0, 60.0}) {
    canvas.VWall(x, 0.0, 4.8);
    canvas.VWall(x, 35.2, 40.0);
    canvas.VWall(x, 7.2, 12.0);
    canvas.VWall(x, 28.0, 32.8);
  }
  for (double y : {12.0, 20.0, 28.0}) {
    canvas.HWall(y, 0.0, 4.8);
    canvas.HWall(y, 65.2, 70.0);
    canvas.HWall(y, 7.2, 12.0);
    canvas.HWall(y, 58.0, 62.8);
  }
  // South corridor: doors on both sides and pilasters.
  for (double x : {9.0, 24.0, 40.0, 56.0}) canvas.HDoor(x, 4.8, 1.2);
  for (double x : {16.0, 32.0, 48.0}) canvas.HDoor(x, 7.0, 1.2);
  for (double x : {20.0, 36.0, 52.0}) canvas.Box(x - 0.25, 5.0, x + 0.25, 5.2);
  // East and west corridors: doors on both sides.
  for (double y : {16.0, 24.0}) {
    canvas.VDoor(65.0, y, 1.2);
    canvas.VDoor(4.8, y + 2.0, 1.2);
  }
  canvas.VDoor(7.0, 22.0, 1.2);
  canvas.VDoor(62.8, 18.0, 1.2);
  // North corridor: doors only near its ends, so over x in [11, 55] it is a featureless
  // stretch of two plain parallel walls (44 m, far beyond the 8 m of an LMS200).
  canvas.HDoor(10.0, 35.0, 1.2);
  canvas.HDoor(56.0, 32.8, 1.2);
  canvas.HDoor(60.0, 35.0, 1.2);
  // Furniture in a few rooms, seen through the doors.
  canvas.Box(22.0, 1.5, 26.0, 2.5);
  canvas.Pillar(40.0, 2.5, 0.3);
  canvas.Box(31.0, 9.0, 33.0, 10.0);
  canvas.RotatedBox(67.5, 16.0, 1.5, 0.8, 0.6);

  BuiltinWorld out;
  out.name = kCorridorLoop;
  out.world = canvas.Finish();
  out.route.start_pose = Pose2(10.0, 6.0, 0.0);
  out.route.waypoints_m = {{64.0, 6.0}, {64.0, 34.0}, {6.0, 34.0}, {6.0, 6.0}, {10.0, 6.0}};
  return out;
}

}  // namespace

std::vector<std::string> BuiltinWorldNames() { return {kOffice, kCorridorLoop}; }

Status MakeBuiltinWorld(const std::string& name, BuiltinWorld* out) {
  if (name == kOffice) {
    *out = MakeOffice();
  } else if (name == kCorridorLoop) {
    *out = MakeCorridorLoop();
  } else {
    return Status::InvalidInput("unknown world '" + name +
                                "' (built-in worlds: office, corridor-loop)");
  }
  return Status::Ok();
}

}  // namespace hslam
