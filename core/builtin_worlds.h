#ifndef HSLAM_CORE_BUILTIN_WORLDS_H_
#define HSLAM_CORE_BUILTIN_WORLDS_H_

#include <string>
#include <vector>

#include "core/status.h"
#include "core/world.h"

namespace hslam {

// A world the project draws itself, with the route the simulator drives through it.
struct BuiltinWorld {
  std::string name;
  World world;
  // A closed tour (its last waypoint is the start position), so laps chain smoothly.
  // Every waypoint and every leg keeps >= 0.4 m from the walls.
  Route route;
};

// The names MakeBuiltinWorld accepts: "office" and "corridor-loop". (The generated
// building of `--world random` is MakeRandomWorld's, core/random_world.h.)
std::vector<std::string> BuiltinWorldNames();

// Draws a built-in world at 0.05 m per cell:
//  - "office": 30 m x 20 m (the simulation of the PSM-FastSLAM paper, §3.1): outer walls,
//    a 2 m corridor with rooms on both sides, doors, tables, shelves and pillars; the route
//    visits five rooms and returns along the corridor (~120 m).
//  - "corridor-loop": a 70 m x 40 m building whose 2 m corridors form a ring (~170 m
//    route), side rooms with doors, and a 44 m featureless stretch (plain parallel walls)
//    on the north corridor, for large-loop drift.
// Fails (InvalidInput, naming the known worlds) on an unknown name.
Status MakeBuiltinWorld(const std::string& name, BuiltinWorld* out);

}  // namespace hslam

#endif  // HSLAM_CORE_BUILTIN_WORLDS_H_
