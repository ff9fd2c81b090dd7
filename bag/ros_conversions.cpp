#include "bag/ros_conversions.h"

#include <cmath>
#include <cstdio>
#include <limits>
#include <numeric>

namespace hslam::bag {
namespace {

bool IsType(const std::string& name, const char* package, const char* type) {
  const std::string p(package), t(type);
  return name == p + "/msg/" + t || name == p + "/" + t;
}

// How far the beam count may be from the angle fields' (fence-post conventions differ).
constexpr double kBeamCountTolerance = 1.05;

// The double p * pi / q (p / q in lowest terms), for q a multiple of 2.
double PiFraction(long p, long q) {
  const long g = std::gcd(p < 0 ? -p : p, q);
  return p == 0 ? 0.0 : M_PI * double(p / g) / double(q / g);
}

// ROS keeps angles in float32, while drivers (and CARMEN's FLASER geometry) compute them as
// a whole number of steps of pi: 0.25 deg (pi / 720) or pi / 512 (URG's 1024 steps per turn)
// for a start angle, pi / k or 2 pi / k for an increment. When the float is exactly such a
// value rounded to float, that value is taken, so bearings are what the driver meant
// rather than float-rounded (a CARMEN log and its MCAP copy then map identically). Either
// way the angle is within half a float step of the float.
double AngleFromFloat(float value) {
  if (!(std::abs(value) <= 4.0f * float(M_PI))) return value;  // no angle of a scan
  for (const long q : {720L, 512L}) {
    const long p = std::lround(double(value) / M_PI * q);
    if (float(PiFraction(p, q)) == value) return PiFraction(p, q);
  }
  return value;
}

double IncrementFromFloat(float value) {
  if (!(std::abs(value) > 0.0f)) return value;
  for (const double turn : {M_PI, 2.0 * M_PI}) {
    const double k = std::round(turn / std::abs(double(value)));
    if (k < 1.0 || k > 1e7) continue;
    const double candidate = std::copysign(turn / k, double(value));
    if (float(candidate) == value) return candidate;
  }
  return value;
}

}  // namespace

RosType RosTypeOf(const std::string& schema_name) {
  if (IsType(schema_name, "sensor_msgs", "LaserScan")) return RosType::kLaserScan;
  if (IsType(schema_name, "nav_msgs", "Odometry")) return RosType::kOdometry;
  if (IsType(schema_name, "sensor_msgs", "Imu")) return RosType::kImu;
  if (IsType(schema_name, "tf2_msgs", "TFMessage")) return RosType::kTfMessage;
  return RosType::kOther;
}

const char* RosTypeName(RosType type) {
  switch (type) {
    case RosType::kLaserScan:
      return "sensor_msgs/msg/LaserScan";
    case RosType::kOdometry:
      return "nav_msgs/msg/Odometry";
    case RosType::kImu:
      return "sensor_msgs/msg/Imu";
    case RosType::kTfMessage:
      return "tf2_msgs/msg/TFMessage";
    case RosType::kOther:
      break;
  }
  return "other";
}

double NanosecondsToSeconds(std::uint64_t ns) {
  // In long double (a 64-bit mantissa holds any nanosecond count exactly), so the one
  // rounding is to double: the time a text log's "1211.720330" parses to.
  return static_cast<double>(static_cast<long double>(ns) / 1e9L);
}

double MessageTime(const RosHeader& header, std::uint64_t log_time_ns) {
  if (header.stamp_is_zero()) return NanosecondsToSeconds(log_time_ns);
  const long double ns = static_cast<long double>(header.stamp_sec) * 1e9L + header.stamp_nanosec;
  return static_cast<double>(ns / 1e9L);
}

Pose2 PlanarPose(const RosVector3& position, const RosQuaternion& orientation) {
  return Pose2(position.x, position.y, orientation.Yaw());
}

namespace {
bool Finite(const RosVector3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
bool Finite(const RosQuaternion& q) {
  return std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z) && std::isfinite(q.w);
}
}  // namespace

bool IsFinite(const RosOdometry& o) {
  return Finite(o.position) && Finite(o.orientation) && Finite(o.linear_velocity) &&
         Finite(o.angular_velocity);
}
bool IsFinite(const RosImu& imu) {
  return Finite(imu.angular_velocity) && Finite(imu.linear_acceleration);
}
bool IsFinite(const RosTransform& t) { return Finite(t.translation) && Finite(t.rotation); }

bool ToLaserScan(const RosLaserScan& ros, double time_s, const Pose2& T_base_laser, LaserScan* scan,
                 std::string* why) {
  const int beams = static_cast<int>(ros.ranges.size());
  if (!std::isfinite(ros.angle_min) || !std::isfinite(ros.angle_max) ||
      !std::isfinite(ros.angle_increment) || (beams > 1 && ros.angle_increment == 0.0f)) {
    *why = "LaserScan angle fields are not finite or the increment is zero";
    return false;
  }
  if (!(ros.range_max > 0.0f) || !std::isfinite(ros.range_max) || !(ros.range_min >= 0.0f) ||
      !(ros.range_min < ros.range_max)) {
    *why = "LaserScan range_min / range_max are not 0 <= min < max";
    return false;
  }
  const double expected =
      beams > 1 ? (double(ros.angle_max) - double(ros.angle_min)) / ros.angle_increment + 1.0 : 1.0;
  if (beams == 0 || std::abs(expected - beams) > kBeamCountTolerance) {
    char text[200];
    std::snprintf(
        text, sizeof(text),
        "LaserScan has %d ranges, its angle fields (%.6g .. %.6g step %.6g rad) give %.1f", beams,
        ros.angle_min, ros.angle_max, ros.angle_increment, expected);
    *why = text;
    return false;
  }
  scan->time_s = time_s;
  scan->sensor_id = 0;
  scan->angle_min_rad = AngleFromFloat(ros.angle_min);
  scan->angle_increment_rad = IncrementFromFloat(ros.angle_increment);
  scan->range_min_m = ros.range_min;
  scan->range_max_m = ros.range_max;
  scan->T_robot_laser = T_base_laser;
  scan->odom_pose.reset();
  scan->ranges_m.resize(beams);
  const float kInvalid = std::numeric_limits<float>::quiet_NaN();
  for (int i = 0; i < beams; ++i) {
    const float r = ros.ranges[i];
    if (r == std::numeric_limits<float>::infinity())
      scan->ranges_m[i] = ros.range_max;
    else if (!(r > 0.0f) || !(r >= ros.range_min))  // NaN, -inf, <= 0, below range_min
      scan->ranges_m[i] = kInvalid;
    else
      scan->ranges_m[i] = r;
  }
  return true;
}

}  // namespace hslam::bag
