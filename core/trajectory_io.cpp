#include "core/trajectory_io.h"

#include <cmath>
#include <cstdio>

#include "core/file_io.h"
#include "core/numeric_table_reader.h"

namespace hslam {
namespace {

// Beyond these a value is no pose of a robot: a corrupt or another kind of file.
constexpr double kMaxTimeS = 4102444800.0;  // 2100-01-01, in seconds since 1970
constexpr double kMaxCoordinateM = 1e7;
// Files written with 4 decimals are unit quaternions within this.
constexpr double kQuaternionNormTolerance = 1e-2;

std::string Text(double value) {
  std::string text;
  AppendFormatted(&text, "%g", value);
  return text;
}

}  // namespace

std::string FormatTumTrajectory(const Trajectory& trajectory) {
  std::string out = "# timestamp x y z qx qy qz qw\n";
  out.reserve(out.size() + trajectory.size() * 96);
  for (const StampedPose& stamped : trajectory) {
    const double half = 0.5 * stamped.pose.yaw;
    AppendFormatted(&out, "%.6f %.6f %.6f 0 0 0 %.9f %.9f\n", stamped.time_s, stamped.pose.x,
                    stamped.pose.y, std::sin(half), std::cos(half));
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
        if (std::abs(v[0]) > kMaxTimeS)
          return Status::InvalidInput(where + "time stamp " + Text(v[0]) +
                                      " s is beyond the year 2100");
        for (int k = 1; k <= 3; ++k)
          if (std::abs(v[k]) > kMaxCoordinateM)
            return Status::InvalidInput(where + "coordinate " + Text(v[k]) + " m is beyond 1e7 m");
        const double norm = std::sqrt(qx * qx + qy * qy + qz * qz + qw * qw);
        if (std::abs(norm - 1.0) > kQuaternionNormTolerance)
          return Status::InvalidInput(where + "quaternion of norm " + Text(norm) +
                                      ", not a unit quaternion (not a TUM pose: a relations "
                                      "file?)");
        const double yaw = std::atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz));
        trajectory->push_back({v[0], Pose2(v[1], v[2], yaw)});
        return Status::Ok();
      });
}

}  // namespace hslam
