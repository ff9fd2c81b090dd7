// Decoders of sensor_msgs/LaserScan, nav_msgs/Odometry, sensor_msgs/Imu and
// tf2_msgs/TFMessage from ROS 2 CDR, field by field in .msg order.
#include "bag/ros_messages.h"

#include <cmath>

#include "bag/cdr_reader.h"

namespace hslam::bag {
namespace {

// A TFMessage entry is at least a header (4 + 4 + 4 bytes), a child frame (4), a
// translation and a rotation (7 doubles): a bound on how many a message can hold.
constexpr std::size_t kMinTransformBytes = 16 + 7 * 8;

bool Done(const CdrReader& cdr, std::string* why) {
  if (cdr.ok()) return true;
  *why = cdr.error();
  return false;
}

bool ReadHeader(CdrReader* cdr, RosHeader* header) {
  return cdr->Int32("header.stamp.sec", &header->stamp_sec) &&
         cdr->Uint32("header.stamp.nanosec", &header->stamp_nanosec) &&
         cdr->String("header.frame_id", &header->frame_id);
}

bool ReadVector3(CdrReader* cdr, const char* field, RosVector3* v) {
  return cdr->Float64(field, &v->x) && cdr->Float64(field, &v->y) && cdr->Float64(field, &v->z);
}

bool ReadQuaternion(CdrReader* cdr, const char* field, RosQuaternion* q) {
  return cdr->Float64(field, &q->x) && cdr->Float64(field, &q->y) && cdr->Float64(field, &q->z) &&
         cdr->Float64(field, &q->w);
}

}  // namespace

double RosQuaternion::Yaw() const {
  // A rotation about z alone (the planar case): 2 atan2(z, w) loses less than the general
  // formula (a heading written as (sin(yaw/2), cos(yaw/2)) comes back exactly more often).
  if (x == 0.0 && y == 0.0) {
    const double yaw = 2.0 * std::atan2(z, w);
    return yaw > M_PI ? yaw - 2.0 * M_PI : (yaw <= -M_PI ? yaw + 2.0 * M_PI : yaw);
  }
  return std::atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z));
}

bool DecodeHeader(const std::uint8_t* data, std::size_t size, RosHeader* header, std::string* why) {
  CdrReader cdr(data, size);
  ReadHeader(&cdr, header);
  return Done(cdr, why);
}

bool DecodeLaserScan(const std::uint8_t* data, std::size_t size, RosLaserScan* scan,
                     std::string* why) {
  CdrReader cdr(data, size);
  ReadHeader(&cdr, &scan->header);
  cdr.Float32("angle_min", &scan->angle_min);
  cdr.Float32("angle_max", &scan->angle_max);
  cdr.Float32("angle_increment", &scan->angle_increment);
  cdr.Float32("time_increment", &scan->time_increment);
  cdr.Float32("scan_time", &scan->scan_time);
  cdr.Float32("range_min", &scan->range_min);
  cdr.Float32("range_max", &scan->range_max);
  cdr.Float32Sequence("ranges", &scan->ranges);
  cdr.SkipSequence("intensities", sizeof(float));
  return Done(cdr, why);
}

bool DecodeOdometry(const std::uint8_t* data, std::size_t size, RosOdometry* odometry,
                    std::string* why) {
  CdrReader cdr(data, size);
  double covariance[36];
  ReadHeader(&cdr, &odometry->header);
  cdr.String("child_frame_id", &odometry->child_frame_id);
  ReadVector3(&cdr, "pose.pose.position", &odometry->position);
  ReadQuaternion(&cdr, "pose.pose.orientation", &odometry->orientation);
  cdr.Float64Array("pose.covariance", covariance, 36);
  ReadVector3(&cdr, "twist.twist.linear", &odometry->linear_velocity);
  ReadVector3(&cdr, "twist.twist.angular", &odometry->angular_velocity);
  cdr.Float64Array("twist.covariance", covariance, 36);
  return Done(cdr, why);
}

bool DecodeImu(const std::uint8_t* data, std::size_t size, RosImu* imu, std::string* why) {
  CdrReader cdr(data, size);
  RosQuaternion orientation;
  double covariance[9];
  ReadHeader(&cdr, &imu->header);
  ReadQuaternion(&cdr, "orientation", &orientation);
  cdr.Float64Array("orientation_covariance", covariance, 9);
  ReadVector3(&cdr, "angular_velocity", &imu->angular_velocity);
  cdr.Float64Array("angular_velocity_covariance", covariance, 9);
  ReadVector3(&cdr, "linear_acceleration", &imu->linear_acceleration);
  cdr.Float64Array("linear_acceleration_covariance", covariance, 9);
  return Done(cdr, why);
}

bool DecodeTfMessage(const std::uint8_t* data, std::size_t size, RosTfMessage* tf,
                     std::string* why) {
  CdrReader cdr(data, size);
  std::uint32_t count = 0;
  tf->transforms.clear();
  if (cdr.SequenceLength("transforms", kMinTransformBytes, &count)) {
    tf->transforms.resize(count);
    for (RosTransform& t : tf->transforms) {
      if (!(ReadHeader(&cdr, &t.header) && cdr.String("child_frame_id", &t.child_frame_id) &&
            ReadVector3(&cdr, "transform.translation", &t.translation) &&
            ReadQuaternion(&cdr, "transform.rotation", &t.rotation)))
        break;
    }
  }
  return Done(cdr, why);
}

}  // namespace hslam::bag
