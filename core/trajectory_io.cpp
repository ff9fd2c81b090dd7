#include "core/trajectory_io.h"

#include <cmath>
#include <cstdio>

#include "core/file_io.h"
#include "core/numeric_table_reader.h"

namespace hslam {

std::string FormatTumTrajectory(const Trajectory& trajectory) {
  std::string out = "# timestamp x y z qx qy qz qw\n";
  out.reserve(out.size() + trajectory.size() * 96);
  char line[160];
  for (const StampedPose& stamped : trajectory) {
    const double half = 0.5 * stamped.pose.yaw;
    std::snprintf(line, sizeof(line), "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", stamped.time_s,
                  stamped.pose.x, stamped.pose.y, std::sin(half), std::cos(half));
    out += line;
  }
  return out;
}

Status WriteTumTrajectory(const std::string& path, const Trajectory& trajectory) {
  return WriteFileAtomically(path, FormatTumTrajectory(trajectory));
}

Status ReadTumTrajectory(const std::string& path, Trajectory* trajectory) {
  trajectory->clear();
  return ReadNumericTable(
      path, 8, "t x y z qx qy qz qw", "poses", [&](const double* v, const std::string& where) {
        const double qx = v[4], qy = v[5], qz = v[6], qw = v[7];
        const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
        if (norm < 1e-6) return Status::InvalidInput(where + "zero quaternion");
        const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
        trajectory->push_back({v[0], Pose2(v[1], v[2], yaw)});
        return Status::Ok();
      });
}

}  // namespace hslam
