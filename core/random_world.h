#ifndef HSLAM_CORE_RANDOM_WORLD_H_
#define HSLAM_CORE_RANDOM_WORLD_H_

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "core/builtin_worlds.h"

namespace hslam {

// The name `hslam simulate --world` takes for MakeRandomWorld's building.
inline constexpr char kRandomWorldName[] = "random";

// What MakeRandomWorld drew, in world coordinates (metres), for tests and reports.
struct RandomBuildingPlan {
  // One independent loop of the corridor network: the centreline of a block's corridors as
  // a closed polygon (corners counter-clockwise, the first not repeated) and its length.
  struct Loop {
    std::vector<Eigen::Vector2d> corners_m;
    double length_m = 0.0;
  };
  // A straight stretch of corridor centreline whose two walls are plain: no door, niche,
  // hall or junction between `from_m` and `to_m`.
  struct Stretch {
    Eigen::Vector2d from_m = Eigen::Vector2d::Zero();
    Eigen::Vector2d to_m = Eigen::Vector2d::Zero();
  };

  std::vector<Loop> loops;
  std::vector<Stretch> featureless;
  // The open hall: a square of side hall_side_m centred on a corridor's centreline.
  Eigen::Vector2d hall_center_m = Eigen::Vector2d::Zero();
  double hall_side_m = 0.0;
  // Where three or four corridors meet (T and X junctions), and where two meet (corners).
  std::vector<Eigen::Vector2d> junctions_m;
  std::vector<Eigen::Vector2d> corners_m;
  // The centre of each room's door, in the middle of the corridor wall.
  std::vector<Eigen::Vector2d> doors_m;
};

// Generates a building from `seed`, at 0.05 m per cell. The same seed gives the same cells
// and route: the draws use mt19937_64's output directly, not std::*_distribution (whose
// mappings differ between standard libraries).
//  - Corridors, 2 m wide between 0.2 m walls, run along the lines of a lattice of two to
//    four rectangular blocks (2x1, 1x2, 3x1, 1x3, an L of three, 2x2). Each block's ring
//    of corridors is one loop, 120-580 m long (block sides 30-150 m, on a 0.5 m grid); one
//    block is at least 90 m x 60 m, so the longest loop is >= 300 m. The raster is at most
//    352 m wide or 342 m high and covers at most 66 100 m^2 (26.4 M one-byte cells).
//  - Side rooms (4-8 m along the corridor, 4-6.5 m deep, a 1 m door each, some with a
//    table, a turned sofa or a pillar) line both sides of most corridors, at least 8 m from the
//    junctions, with plain gaps between some of them.
//  - The longest corridor, and each other corridor of >= 60 m with probability 0.3, has no
//    rooms: a featureless stretch of two plain walls (>= 74 m on the longest).
//  - One open hall, a 10-20 m square with pillars and a desk (>= 2 m off the centreline), is
//    centred on a corridor that runs through it.
//  - Every junction and corner has one to three wall niches (0.4-0.9 m deep, 1-2.5 m long,
//    2.5-7.5 m from its centre) of random size and place: junctions that look alike in
//    the lattice differ in their scans.
// The free space is carved first and the walls are what lies within 0.2 m of it, so every
// wall is 0.2 m thick and closed. The route, along the corridors' centrelines (>= 0.9 m
// from the walls), starts at the south-west corner of the first block facing east and
// drives each block's whole ring, branching into a neighbouring block's ring where it
// reaches one of that block's corners and coming back to that corner before going on:
// every loop is closed where it began, the corridors between blocks are driven twice, and
// the tour ends where it started. Its length is the sum of the loops' (480-1880 m).
// `plan` (if not null) receives the loops, hall, featureless stretches, junctions and doors.
BuiltinWorld MakeRandomWorld(std::uint64_t seed, RandomBuildingPlan* plan = nullptr);

}  // namespace hslam

#endif  // HSLAM_CORE_RANDOM_WORLD_H_
