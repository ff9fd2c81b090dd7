// The procedurally generated building of `hslam simulate --world random`: corridor loops
// of 100-600 m with rooms, a hall, plain stretches and distinctive junctions, so that
// large-loop SLAM can be tested against exact ground truth.
#include "core/random_world.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <random>
#include <utility>

namespace hslam {
namespace {

constexpr double kResolutionM = 0.05;
constexpr int kWallCells = 4;  // 0.2 m walls
constexpr double kWallM = 0.2;
constexpr double kHalfCorridorM = 1.0;  // 2 m corridors
constexpr double kRoomOffsetM = 1.2;    // a room starts behind the corridor's 0.2 m wall
constexpr double kDoorM = 1.0;
constexpr double kBorderM = 11.0;        // raster edge to the outermost centreline
constexpr double kJunctionClearM = 8.0;  // rooms and the hall keep this far from a junction
constexpr double kFeaturelessMinM = 60.0;

// Uniform draws from mt19937_64's output, whose sequence the standard fixes (the
// std::*_distribution mappings are implementation-defined).
class Random {
 public:
  explicit Random(std::uint64_t seed) : engine_(seed) {}
  double Unit() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Unit(); }
  int Index(int n) { return static_cast<int>(engine_() % static_cast<std::uint64_t>(n)); }
  bool Chance(double p) { return Unit() < p; }
  // One of the multiples of `step` above lo in [lo, hi] (lo itself when hi <= lo).
  double Snapped(double lo, double hi, double step) {
    const int count = static_cast<int>(std::floor((hi - lo) / step + 1e-9)) + 1;
    return lo + step * Index(std::max(1, count));
  }

 private:
  std::mt19937_64 engine_;
};

// The corridors' centrelines: columns x rows blocks between the lines xs and ys, some of
// them missing (an L).
struct Lattice {
  int columns = 0;
  int rows = 0;
  std::vector<double> xs, ys;
  std::vector<char> blocks;  // row-major, 1 where a block exists

  bool Block(int c, int r) const {
    return c >= 0 && r >= 0 && c < columns && r < rows && blocks[r * columns + c] != 0;
  }
  int NodeId(int i, int j) const { return j * (columns + 1) + i; }
  Eigen::Vector2d Node(int id) const { return {xs[id % (columns + 1)], ys[id / (columns + 1)]}; }
  // Block b's corners, counter-clockwise from the south-west.
  std::array<int, 4> Corners(int b) const {
    const int c = b % columns;
    const int r = b / columns;
    return {NodeId(c, r), NodeId(c + 1, r), NodeId(c + 1, r + 1), NodeId(c, r + 1)};
  }
};

Lattice DrawLattice(Random* rng) {
  // 2x1, 1x2, 3x1, 1x3, an L (2x2 less a block), 2x2.
  constexpr int kShapes[6][2] = {{2, 1}, {1, 2}, {3, 1}, {1, 3}, {2, 2}, {2, 2}};
  const int shape = rng->Index(6);
  Lattice lattice;
  lattice.columns = kShapes[shape][0];
  lattice.rows = kShapes[shape][1];
  const int count = lattice.columns * lattice.rows - (shape == 4 ? 1 : 0);
  // One big block (>= 90 m x 60 m: a loop of >= 300 m); the others smaller when there are
  // three or four, which keeps the tour under ~1.9 km and the building under ~350 m.
  const double other_max_m = count >= 3 ? 90.0 : 110.0;
  const int big_column = rng->Index(lattice.columns);
  const int big_row = rng->Index(lattice.rows);
  lattice.xs = {kBorderM};
  for (int c = 0; c < lattice.columns; ++c)
    lattice.xs.push_back(lattice.xs.back() + (c == big_column
                                                  ? rng->Snapped(90.0, 150.0, 0.5)
                                                  : rng->Snapped(30.0, other_max_m, 0.5)));
  lattice.ys = {kBorderM};
  for (int r = 0; r < lattice.rows; ++r)
    lattice.ys.push_back(lattice.ys.back() + (r == big_row ? rng->Snapped(60.0, 140.0, 0.5)
                                                           : rng->Snapped(30.0, other_max_m, 0.5)));
  lattice.blocks.assign(lattice.columns * lattice.rows, 1);
  if (shape == 4) {
    std::vector<int> removable;
    for (int b = 0; b < 4; ++b)
      if (b != big_row * 2 + big_column) removable.push_back(b);
    lattice.blocks[removable[rng->Index(3)]] = 0;
  }
  return lattice;
}

// A corridor between two lattice nodes: from `a` along the unit axis `along`.
struct Corridor {
  Eigen::Vector2d a;
  Eigen::Vector2d along;
  double length_m = 0.0;
  bool featureless = false;

  // The point s along the corridor and p to its left.
  Eigen::Vector2d At(double s, double p) const {
    return a + s * along + p * Eigen::Vector2d(-along.y(), along.x());
  }
};

std::vector<Corridor> Corridors(const Lattice& lattice) {
  std::vector<Corridor> corridors;
  for (int j = 0; j <= lattice.rows; ++j)
    for (int i = 0; i < lattice.columns; ++i)
      if (lattice.Block(i, j) || lattice.Block(i, j - 1))
        corridors.push_back({lattice.Node(lattice.NodeId(i, j)), Eigen::Vector2d::UnitX(),
                             lattice.xs[i + 1] - lattice.xs[i]});
  for (int i = 0; i <= lattice.columns; ++i)
    for (int j = 0; j < lattice.rows; ++j)
      if (lattice.Block(i, j) || lattice.Block(i - 1, j))
        corridors.push_back({lattice.Node(lattice.NodeId(i, j)), Eigen::Vector2d::UnitY(),
                             lattice.ys[j + 1] - lattice.ys[j]});
  return corridors;
}

// The raster in world coordinates (metres, y up, origin at the lower-left corner). It is
// first a mask of carved free space (255), then, after MakeWalls, the world's cells.
class Raster {
 public:
  Raster(double width_m, double height_m)
      : cells_(Cells(height_m), Cells(width_m), CV_8UC1, cv::Scalar(0)) {}

  // Sets the axis-aligned box with opposite corners p and q.
  void Box(const Eigen::Vector2d& p, const Eigen::Vector2d& q, std::uint8_t value) {
    const int col0 = Cells(std::min(p.x(), q.x()));
    const int col1 = Cells(std::max(p.x(), q.x()));
    const int up0 = Cells(std::min(p.y(), q.y()));
    const int up1 = Cells(std::max(p.y(), q.y()));
    const cv::Rect rect(col0, cells_.rows - up1, col1 - col0, up1 - up0);
    cells_(rect & cv::Rect(0, 0, cells_.cols, cells_.rows)).setTo(cv::Scalar(value));
  }
  // The box [s0, s1] along `corridor` x [p0, p1] to its left.
  void CorridorBox(const Corridor& corridor, double s0, double s1, double p0, double p1,
                   std::uint8_t value) {
    Box(corridor.At(s0, p0), corridor.At(s1, p1), value);
  }
  void Disc(const Eigen::Vector2d& center, double radius_m) {
    cv::circle(cells_, Pixel(center), Cells(radius_m), cv::Scalar(World::kWallCell), cv::FILLED);
  }
  // A w x h box centred at `center`, turned by yaw.
  void RotatedBox(const Eigen::Vector2d& center, double w, double h, double yaw_rad) {
    const Eigen::Vector2d u(std::cos(yaw_rad), std::sin(yaw_rad));
    const Eigen::Vector2d v(-u.y(), u.x());
    const int signs[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    cv::Point corners[4];
    for (int i = 0; i < 4; ++i)
      corners[i] = Pixel(center + 0.5 * signs[i][0] * w * u + 0.5 * signs[i][1] * h * v);
    cv::fillConvexPoly(cells_, corners, 4, cv::Scalar(World::kWallCell));
  }
  // Turns the carved mask into the world's cells: a wall wherever a cell is not free but
  // lies within kWallCells of free space (a square neighbourhood, so corners stay square),
  // free everywhere else. dilate(mask) - mask is exactly that band.
  void MakeWalls() {
    cv::Mat band;
    cv::dilate(cells_, band,
               cv::getStructuringElement(cv::MORPH_RECT,
                                         cv::Size(2 * kWallCells + 1, 2 * kWallCells + 1)));
    cv::subtract(band, cells_, band);
    cells_ = band;
  }
  cv::Mat Release() { return std::move(cells_); }

 private:
  static int Cells(double length_m) {
    return static_cast<int>(std::lround(length_m / kResolutionM));
  }
  cv::Point Pixel(const Eigen::Vector2d& p) const {
    return {static_cast<int>(std::floor(p.x() / kResolutionM)),
            cells_.rows - 1 - static_cast<int>(std::floor(p.y() / kResolutionM))};
  }

  cv::Mat cells_;
};

// Furniture is drawn once the walls are, so that it stands free in its room.
struct Furniture {
  enum class Kind { kBox, kTurnedBox, kPillar } kind;
  Eigen::Vector2d center;
  double w = 0.0, h = 0.0, yaw_rad = 0.0;
};

// One to three niches in the corridor walls near each lattice node.
void CarveNiches(const Lattice& lattice, const std::vector<Corridor>& corridors, Random* rng,
                 Raster* raster, RandomBuildingPlan* plan) {
  for (int id = 0; id < (lattice.columns + 1) * (lattice.rows + 1); ++id) {
    const Eigen::Vector2d node = lattice.Node(id);
    std::vector<Eigen::Vector2d> directions;
    for (const Corridor& corridor : corridors) {
      if ((corridor.a - node).norm() < 1e-9) directions.push_back(corridor.along);
      if ((corridor.At(corridor.length_m, 0.0) - node).norm() < 1e-9)
        directions.push_back(-corridor.along);
    }
    if (directions.empty()) continue;  // the missing block's outer corner
    (directions.size() >= 3 ? plan->junctions_m : plan->corners_m).push_back(node);
    const int niches = 1 + rng->Index(3);
    for (int n = 0; n < niches; ++n) {
      const Corridor leg{node, directions[rng->Index(static_cast<int>(directions.size()))], 0.0};
      const double side = rng->Chance(0.5) ? 1.0 : -1.0;
      const double s0 = rng->Snapped(2.5, 5.0, 0.1);
      const double length_m = rng->Snapped(1.0, 2.5, 0.1);
      const double depth_m = rng->Snapped(0.4, 0.9, 0.1);
      raster->CorridorBox(leg, s0, s0 + length_m, side * kHalfCorridorM,
                          side * (kHalfCorridorM + depth_m), 255);
    }
  }
}

// Rooms along both sides of a corridor, from kJunctionClearM after its start to as much
// before its end, skipping the hall ([hall_s0, hall_s1] along it, if on it).
void CarveRooms(const Corridor& corridor, double hall_s0, double hall_s1, Random* rng,
                Raster* raster, std::vector<Furniture>* furniture, RandomBuildingPlan* plan) {
  const double end_m = corridor.length_m - kJunctionClearM;
  for (const double side : {1.0, -1.0}) {
    double s = kJunctionClearM;
    for (;;) {
      if (rng->Chance(0.25)) s += rng->Snapped(2.0, 8.0, 0.5);  // a plain gap
      const double w = rng->Snapped(4.0, 8.0, 0.5);
      if (s + w > end_m) break;
      if (s < hall_s1 + 1.0 && s + w > hall_s0 - 1.0) {
        s = hall_s1 + 1.0;
        continue;
      }
      const double depth_m = rng->Snapped(4.0, 6.5, 0.1);
      raster->CorridorBox(corridor, s, s + w, side * kRoomOffsetM, side * (kRoomOffsetM + depth_m),
                          255);
      const double door_s = rng->Snapped(s + kDoorM, s + w - kDoorM, 0.05);
      raster->CorridorBox(corridor, door_s - 0.5 * kDoorM, door_s + 0.5 * kDoorM,
                          side * (kHalfCorridorM - 0.1), side * (kRoomOffsetM + 0.1), 255);
      plan->doors_m.push_back(corridor.At(door_s, side * (kHalfCorridorM + 0.5 * kWallM)));
      // A table, a turned sofa or a pillar in the half of the room away from the door.
      if (rng->Chance(0.6)) {
        Furniture item{static_cast<Furniture::Kind>(rng->Index(3)), Eigen::Vector2d::Zero()};
        item.w = rng->Snapped(1.0, 1.8, 0.1);
        item.h = rng->Snapped(0.6, 0.9, 0.1);
        item.yaw_rad = rng->Uniform(0.2, 1.2);
        if (item.kind == Furniture::Kind::kPillar) item.w = rng->Snapped(0.2, 0.35, 0.05);
        const double along = rng->Snapped(s + 2.0, s + w - 2.0, 0.05);
        item.center = corridor.At(along, side * (kRoomOffsetM + 0.7 * depth_m));
        if (item.kind == Furniture::Kind::kBox && corridor.along.y() != 0.0)
          std::swap(item.w, item.h);  // its long side along the corridor
        furniture->push_back(item);
      }
      s += w + kWallM;
    }
  }
}

// The route: each block's ring, branching into the unvisited blocks at each corner it
// reaches (see MakeRandomWorld's contract). A ring is driven the way round that avoids
// turning back on the leg it came in on or the one it leaves by, where it can.
class TourPlanner {
 public:
  TourPlanner(const Lattice& lattice, Random* rng)
      : lattice_(lattice), rng_(rng), visited_(lattice.blocks.size(), 0) {}

  Route Plan() {
    int first = 0;
    while (!lattice_.Block(first % lattice_.columns, first / lattice_.columns)) ++first;
    const int start = lattice_.Corners(first)[0];
    Ring(first, start, Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero(), true);
    Route route;
    route.start_pose = Pose2(lattice_.Node(start).x(), lattice_.Node(start).y(), 0.0);
    route.waypoints_m = std::move(waypoints_);
    return route;
  }

 private:
  Eigen::Vector2d Direction(int from, int to) const {
    return (lattice_.Node(to) - lattice_.Node(from)).normalized();
  }

  void Ring(int block, int entry, const Eigen::Vector2d& arrival, const Eigen::Vector2d& departure,
            bool counter_clockwise_only) {
    visited_[block] = 1;
    const std::array<int, 4> corners = lattice_.Corners(block);
    const int k =
        static_cast<int>(std::find(corners.begin(), corners.end(), entry) - corners.begin());
    const auto order = [&](bool ccw) {
      std::array<int, 4> out;
      for (int n = 0; n < 4; ++n) out[n] = corners[(k + (ccw ? n + 1 : 3 - n)) % 4];
      return out;
    };
    const auto reversals = [&](bool ccw) {
      const std::array<int, 4> o = order(ccw);
      return (Direction(entry, o[0]).dot(arrival) < -0.5 ? 1 : 0) +
             (Direction(o[2], entry).dot(departure) < -0.5 ? 1 : 0);
    };
    bool ccw = true;
    if (!counter_clockwise_only) {
      const int a = reversals(true);
      const int b = reversals(false);
      ccw = a != b ? a < b : rng_->Chance(0.5);
    }
    const std::array<int, 4> o = order(ccw);
    int at = entry;
    for (int n = 0; n < 4; ++n) {
      waypoints_.push_back(lattice_.Node(o[n]));
      Eigen::Vector2d in = Direction(at, o[n]);
      at = o[n];
      if (n < 3) BranchAt(at, &in, Direction(at, o[n + 1]));
    }
  }

  // Drives the ring of every unvisited block that has `node` as a corner.
  void BranchAt(int node, Eigen::Vector2d* arrival, const Eigen::Vector2d& departure) {
    for (;;) {
      int next = -1;
      for (int b = 0; b < static_cast<int>(visited_.size()) && next < 0; ++b) {
        if (visited_[b] || !lattice_.blocks[b]) continue;
        const std::array<int, 4> corners = lattice_.Corners(b);
        if (std::find(corners.begin(), corners.end(), node) != corners.end()) next = b;
      }
      if (next < 0) return;
      Ring(next, node, *arrival, departure, false);
      *arrival = (waypoints_.back() - waypoints_[waypoints_.size() - 2]).normalized();
    }
  }

  const Lattice& lattice_;
  Random* rng_;
  std::vector<char> visited_;
  std::vector<Eigen::Vector2d> waypoints_;
};

}  // namespace

BuiltinWorld MakeRandomWorld(std::uint64_t seed, RandomBuildingPlan* plan_out) {
  Random rng(seed);
  RandomBuildingPlan plan;
  const Lattice lattice = DrawLattice(&rng);
  std::vector<Corridor> corridors = Corridors(lattice);

  // Plain stretches: the longest corridor, and a few other long ones.
  size_t longest = 0;
  for (size_t i = 0; i < corridors.size(); ++i)
    if (corridors[i].length_m > corridors[longest].length_m) longest = i;
  for (size_t i = 0; i < corridors.size(); ++i) {
    Corridor& corridor = corridors[i];
    corridor.featureless =
        i == longest || (corridor.length_m >= kFeaturelessMinM && rng.Chance(0.3));
    if (corridor.featureless)
      plan.featureless.push_back({corridor.At(kJunctionClearM, 0.0),
                                  corridor.At(corridor.length_m - kJunctionClearM, 0.0)});
  }
  // The hall, on a corridor with rooms, at least kJunctionClearM from its ends.
  std::vector<size_t> hall_candidates;
  for (size_t i = 0; i < corridors.size(); ++i)
    if (!corridors[i].featureless) hall_candidates.push_back(i);
  const Corridor& hall_corridor =
      corridors[hall_candidates[rng.Index(static_cast<int>(hall_candidates.size()))]];
  const double hall_side_m =
      rng.Snapped(10.0, std::min(20.0, hall_corridor.length_m - 2.0 * kJunctionClearM), 0.5);
  const double hall_s =
      rng.Snapped(kJunctionClearM + 0.5 * hall_side_m,
                  hall_corridor.length_m - kJunctionClearM - 0.5 * hall_side_m, 0.5);
  plan.hall_center_m = hall_corridor.At(hall_s, 0.0);
  plan.hall_side_m = hall_side_m;

  Raster raster(lattice.xs.back() + kBorderM, lattice.ys.back() + kBorderM);
  for (const Corridor& corridor : corridors)
    raster.CorridorBox(corridor, -kHalfCorridorM, corridor.length_m + kHalfCorridorM,
                       -kHalfCorridorM, kHalfCorridorM, 255);
  const double half_hall_m = 0.5 * hall_side_m;
  raster.CorridorBox(hall_corridor, hall_s - half_hall_m, hall_s + half_hall_m, -half_hall_m,
                     half_hall_m, 255);
  CarveNiches(lattice, corridors, &rng, &raster, &plan);
  std::vector<Furniture> furniture;
  for (const Corridor& corridor : corridors) {
    if (corridor.featureless) continue;
    const bool has_hall = &corridor == &hall_corridor;
    CarveRooms(corridor, has_hall ? hall_s - half_hall_m : -1e9,
               has_hall ? hall_s + half_hall_m : -1e9, &rng, &raster, &furniture, &plan);
  }
  // Pillars and a desk in the hall, >= 2.5 m off the route along its centreline.
  const int pillars = 2 + rng.Index(3);
  for (int n = 0; n < pillars; ++n) {
    const double side = rng.Chance(0.5) ? 1.0 : -1.0;
    furniture.push_back(
        {Furniture::Kind::kPillar,
         hall_corridor.At(rng.Snapped(hall_s - half_hall_m + 1.0, hall_s + half_hall_m - 1.0, 0.05),
                          side * rng.Snapped(2.5, half_hall_m - 1.0, 0.05)),
         rng.Snapped(0.25, 0.4, 0.05)});
  }
  const double desk_side = rng.Chance(0.5) ? 1.0 : -1.0;
  furniture.push_back(
      {Furniture::Kind::kTurnedBox,
       hall_corridor.At(rng.Snapped(hall_s - half_hall_m + 2.0, hall_s + half_hall_m - 2.0, 0.05),
                        desk_side * rng.Snapped(3.5, half_hall_m - 1.5, 0.05)),
       2.0, 0.8, rng.Uniform(0.0, M_PI)});

  raster.MakeWalls();
  for (const Furniture& item : furniture) {
    switch (item.kind) {
      case Furniture::Kind::kBox:
        raster.Box(item.center - 0.5 * Eigen::Vector2d(item.w, item.h),
                   item.center + 0.5 * Eigen::Vector2d(item.w, item.h), World::kWallCell);
        break;
      case Furniture::Kind::kTurnedBox:
        raster.RotatedBox(item.center, item.w, item.h, item.yaw_rad);
        break;
      case Furniture::Kind::kPillar:
        raster.Disc(item.center, item.w);
        break;
    }
  }

  for (int b = 0; b < static_cast<int>(lattice.blocks.size()); ++b) {
    if (!lattice.blocks[b]) continue;
    RandomBuildingPlan::Loop loop;
    for (int id : lattice.Corners(b)) loop.corners_m.push_back(lattice.Node(id));
    for (int n = 0; n < 4; ++n)
      loop.length_m += (loop.corners_m[(n + 1) % 4] - loop.corners_m[n]).norm();
    plan.loops.push_back(std::move(loop));
  }

  BuiltinWorld out;
  out.name = kRandomWorldName;
  out.route = TourPlanner(lattice, &rng).Plan();
  out.world = World(raster.Release(), kResolutionM, Eigen::Vector2d::Zero());
  if (plan_out != nullptr) *plan_out = std::move(plan);
  return out;
}

}  // namespace hslam
