#include "tests/testing/log_messages.h"

#include <cstdio>
#include <functional>

namespace hslam::testing {
namespace {

std::string Hex(double value) {
  char text[40];
  std::snprintf(text, sizeof(text), " %a", value);
  return text;
}

std::string PoseText(const Pose2& pose) { return Hex(pose.x) + Hex(pose.y) + Hex(pose.yaw); }

}  // namespace

std::vector<std::string> ReplayedMessages(const LogSource& source, std::size_t max_messages) {
  std::vector<std::string> lines;
  const auto keep = [&](std::string line) {
    lines.push_back(std::move(line));
    return max_messages == 0 || lines.size() < max_messages;
  };
  LogVisitor visit;
  visit.odometry = [&](const OdometryReading& r) {
    return keep("odometry" + Hex(r.time_s) + PoseText(r.pose) + Hex(r.tv_mps) + Hex(r.rv_radps));
  };
  visit.imu = [&](const ImuReading& r) {
    return keep("imu" + Hex(r.time_s) + Hex(r.gyro_z_radps) + Hex(r.accel_x_mps2) +
                Hex(r.accel_y_mps2));
  };
  visit.scan = [&](const LaserScan& scan) {
    std::string line = "scan" + Hex(scan.time_s) + " " + std::to_string(scan.sensor_id) +
                       Hex(scan.angle_min_rad) + Hex(scan.angle_increment_rad) +
                       Hex(scan.range_min_m) + Hex(scan.range_max_m) +
                       PoseText(scan.T_robot_laser) +
                       (scan.odom_pose ? PoseText(*scan.odom_pose) : std::string(" -"));
    for (const float r : scan.ranges_m) line += Hex(r);
    return keep(std::move(line));
  };
  const Status status = source.Replay(visit);
  if (!status.ok()) lines.push_back("error " + status.message());
  return lines;
}

}  // namespace hslam::testing
