#ifndef HSLAM_TESTS_TESTING_SYNTHETIC_ROOM_H_
#define HSLAM_TESTS_TESTING_SYNTHETIC_ROOM_H_

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/pose2.h"
#include "core/sensor_data.h"

namespace hslam::testing {

// A square room whose walls lie on cell centres at 0.05 m resolution: east x = 2.025
// (cell column 40), west x = -1.975 (-40), north y = 1.525 (row 30), south y = -1.475
// (-30). Grid and measurement-model tests scan it from known poses.
constexpr double kRoomEast = 2.025, kRoomWest = -1.975, kRoomNorth = 1.525, kRoomSouth = -1.475;
constexpr int kRoomEastCell = 40, kRoomWestCell = -40, kRoomNorthCell = 30, kRoomSouthCell = -30;

// Range from (x, y) along `angle` to the room's walls.
inline double RoomRange(double x, double y, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  double t = std::numeric_limits<double>::infinity();
  if (c > 1e-12) t = std::min(t, (kRoomEast - x) / c);
  if (c < -1e-12) t = std::min(t, (kRoomWest - x) / c);
  if (s > 1e-12) t = std::min(t, (kRoomNorth - y) / s);
  if (s < -1e-12) t = std::min(t, (kRoomSouth - y) / s);
  return t;
}

// A noise-free scan of the room (max range 8 m) by a laser mounted at T_robot_laser on a
// robot at T_world_robot.
inline LaserScan RoomScan(const Pose2& T_world_robot, const Pose2& T_robot_laser, int beams,
                          double angle_min_rad, double angle_increment_rad) {
  LaserScan scan;
  scan.angle_min_rad = angle_min_rad;
  scan.angle_increment_rad = angle_increment_rad;
  scan.range_max_m = 8.0;
  scan.T_robot_laser = T_robot_laser;
  const Pose2 laser = T_world_robot * T_robot_laser;
  for (int i = 0; i < beams; ++i)
    scan.ranges_m.push_back(
        static_cast<float>(RoomRange(laser.x, laser.y, laser.yaw + scan.Bearing(i))));
  return scan;
}

}  // namespace hslam::testing

#endif  // HSLAM_TESTS_TESTING_SYNTHETIC_ROOM_H_
