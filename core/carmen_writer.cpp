#include "core/carmen_writer.h"

#include <cstdio>

#include "core/file_io.h"

namespace hslam {
namespace {

constexpr const char* kHost = "hslam";

void Append(std::string* out, const char* format, double value) {
  char text[48];
  std::snprintf(text, sizeof(text), format, value);
  *out += text;
}

void AppendRanges(const LaserScan& scan, std::string* out) {
  for (const float r : scan.ranges_m) Append(out, " %.3f", std::isfinite(r) ? r : 0.0);
}

void AppendPose(const Pose2& pose, std::string* out) {
  Append(out, " %.6f", pose.x);
  Append(out, " %.6f", pose.y);
  Append(out, " %.6f", pose.yaw);
}

void AppendStamp(double time_s, std::string* out) {
  Append(out, " %.6f", time_s);
  *out += ' ';
  *out += kHost;
  Append(out, " %.6f\n", time_s);
}

// FLASER can only describe a front laser sweeping 180 degrees from -90 degrees with the
// legacy beam spacing (see the reader); anything else goes out as ROBOTLASER1.
bool FitsLegacyLaser(const LaserScan& scan) {
  const int n = scan.size();
  if (scan.sensor_id != 0 || n < 2) return false;
  const double increment = (n % 2 == 1) ? M_PI / (n - 1) : M_PI / n;
  return std::abs(scan.angle_min_rad + M_PI / 2.0) < 1e-9 &&
         std::abs(scan.angle_increment_rad - increment) < 1e-9 &&
         std::abs(scan.T_robot_laser.y) < 1e-9 && std::abs(scan.T_robot_laser.yaw) < 1e-9 &&
         scan.odom_pose.has_value();
}

void AppendLaser(const LaserScan& scan, std::string* out) {
  const Pose2 robot = scan.odom_pose.value_or(Pose2());
  const Pose2 laser = robot * scan.T_robot_laser;
  if (FitsLegacyLaser(scan)) {
    *out += "FLASER " + std::to_string(scan.size());
    AppendRanges(scan, out);
    AppendPose(laser, out);
    AppendPose(robot, out);
  } else {
    // Without a pose the scan can only be a RAWLASER (no mounting, no odometry).
    const bool has_pose = scan.odom_pose.has_value();
    *out += (has_pose ? "ROBOTLASER" : "RAWLASER") + std::to_string(scan.sensor_id + 1) + " 0";
    Append(out, " %.9f", scan.angle_min_rad);
    Append(out, " %.9f", scan.FieldOfView());
    Append(out, " %.9f", scan.angle_increment_rad);
    Append(out, " %.3f", scan.range_max_m);
    *out += " 0.01 0 " + std::to_string(scan.size());
    AppendRanges(scan, out);
    *out += " 0";
    if (has_pose) {
      AppendPose(laser, out);
      AppendPose(robot, out);
      *out += " 0 0 0 0 0";
    }
  }
  AppendStamp(scan.time_s, out);
}

}  // namespace

std::string FormatCarmenLog(const SensorLog& log) {
  std::string out =
      "# CARMEN log written by HybridSLAM\n"
      "# ODOM x y theta tv rv accel ts host logger_ts\n"
      "# FLASER num_readings [range_readings] x y theta odom_x odom_y odom_theta ts host "
      "logger_ts\n"
      "# IMU gyro_z accel_x accel_y ts host logger_ts  (planar IMU: rad/s, m/s^2, robot frame)\n";
  for (const auto& [name, value] : log.params) out += "PARAM " + name + " " + value + "\n";
  // Legacy lasers need their mounting and max range as PARAMs to read back the same.
  for (const LaserScan& scan : log.scans) {
    if (!FitsLegacyLaser(scan)) continue;
    if (log.params.count("robot_frontlaser_offset") == 0) {
      out += "PARAM robot_frontlaser_offset";
      Append(&out, " %.6f\n", scan.T_robot_laser.x);
    }
    if (log.params.count("robot_front_laser_max") == 0) {
      out += "PARAM robot_front_laser_max";
      Append(&out, " %.3f\n", scan.range_max_m);
    }
    break;
  }
  out.reserve(out.size() + log.scans.size() * (log.scans.empty() ? 0 : log.scans[0].size() * 7));
  for (const SensorLog::Event& event : log.events) {
    switch (event.kind) {
      case SensorLog::Kind::kOdometry: {
        if (log.odometry_from_scans) break;  // carried by the laser lines already
        const OdometryReading& odom = log.odometry[event.index];
        out += "ODOM";
        AppendPose(odom.pose, &out);
        Append(&out, " %.6f", odom.tv_mps);
        Append(&out, " %.6f", odom.rv_radps);
        out += " 0";
        AppendStamp(odom.time_s, &out);
        break;
      }
      case SensorLog::Kind::kLaser:
        AppendLaser(log.scans[event.index], &out);
        break;
      case SensorLog::Kind::kImu: {
        const ImuReading& imu = log.imu[event.index];
        out += "IMU";
        Append(&out, " %.9f", imu.gyro_z_radps);
        Append(&out, " %.9f", imu.accel_x_mps2);
        Append(&out, " %.9f", imu.accel_y_mps2);
        AppendStamp(imu.time_s, &out);
        break;
      }
    }
  }
  return out;
}

Status WriteCarmenLog(const std::string& path, const SensorLog& log) {
  return WriteFileAtomically(path, FormatCarmenLog(log));
}

}  // namespace hslam
