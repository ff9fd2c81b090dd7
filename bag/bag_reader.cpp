#include "bag/bag_reader.h"

#include <algorithm>
#include <limits>
#include <memory>
#include <vector>

#include "bag/mcap_reader.h"
#include "bag/ros_messages.h"
#include "bag/transform_tree.h"
#include "core/text_parsing.h"

namespace hslam::bag {
namespace {

// A one-line InvalidInput: the file's own strings (topics, types, frame ids) may hold
// control characters, shown escaped.
Status Bad(const std::string& message) { return Status::InvalidInput(PrintableText(message)); }

// What a channel's messages become.
enum class Role : std::uint8_t { kUnknown, kIgnored, kScan, kOdometry, kImu, kTfOdometry };

Role RoleOf(const McapChannel& channel, const BagContents& contents) {
  const std::string& topic = channel.topic;
  if (topic == contents.scan_topic) return Role::kScan;
  if (!contents.odom_topic.empty() && topic == contents.odom_topic) return Role::kOdometry;
  if (!contents.imu_topic.empty() && topic == contents.imu_topic) return Role::kImu;
  if (contents.odometry_from_tf && topic == "/tf" && channel.message_encoding == "cdr" &&
      RosTypeOf(channel.schema_name) == RosType::kTfMessage)
    return Role::kTfOdometry;
  return Role::kIgnored;
}

bool Finite(bool finite, const char* type, std::string* why) {
  if (!finite) *why = std::string(type) + " holds a value that is not finite (NaN or inf)";
  return finite;
}

// Decodes the chosen topics' messages one at a time and hands them on.
class MessageDecoder {
 public:
  MessageDecoder(const BagContents& contents, const CarmenVisitor& visit, SensorLog* summary)
      : contents_(contents), visit_(visit), summary_(summary), roles_(1 << 16, Role::kUnknown) {}

  Status Decode(const McapReader& reader, const McapMessage& message) {
    Role& role = roles_[message.channel->id];
    if (role == Role::kUnknown) role = RoleOf(*message.channel, contents_);
    std::string why;
    bool decoded = true;
    switch (role) {
      case Role::kScan:
        decoded = DecodeLaserScan(message.data, message.size, &ros_scan_, &why) &&
                  ToLaserScan(ros_scan_, MessageTime(ros_scan_.header, message.log_time_ns),
                              contents_.T_base_laser, &scan_, &why);
        if (decoded) {
          Stamp(0, scan_.time_s);
          if (visit_.scan) visit_.scan(scan_);
        }
        break;
      case Role::kOdometry:
        decoded = DecodeOdometry(message.data, message.size, &ros_odometry_, &why) &&
                  Finite(IsFinite(ros_odometry_), "nav_msgs/Odometry", &why);
        if (decoded)
          Odometry({MessageTime(ros_odometry_.header, message.log_time_ns),
                    PlanarPose(ros_odometry_.position, ros_odometry_.orientation),
                    ros_odometry_.linear_velocity.x, ros_odometry_.angular_velocity.z});
        break;
      case Role::kImu:
        decoded = DecodeImu(message.data, message.size, &ros_imu_, &why) &&
                  Finite(IsFinite(ros_imu_), "sensor_msgs/Imu", &why);
        if (decoded) {
          const ImuReading imu{MessageTime(ros_imu_.header, message.log_time_ns),
                               ros_imu_.angular_velocity.z, ros_imu_.linear_acceleration.x,
                               ros_imu_.linear_acceleration.y};
          Stamp(2, imu.time_s);
          if (visit_.imu) visit_.imu(imu);
        }
        break;
      case Role::kTfOdometry:
        decoded = DecodeTfMessage(message.data, message.size, &tf_, &why);
        for (const RosTransform& t : tf_.transforms)
          if (decoded && TransformTree::Normalized(t.header.frame_id) == contents_.odom_frame &&
              TransformTree::Normalized(t.child_frame_id) == contents_.base_frame)
            Odometry({MessageTime(t.header, message.log_time_ns),
                      PlanarPose(t.translation, t.rotation), 0.0, 0.0});
        break;
      case Role::kUnknown:
      case Role::kIgnored:
        break;
    }
    if (!decoded) return Bad(reader.Where(message) + " on " + message.channel->topic + ": " + why);
    return Status::Ok();
  }

 private:
  void Odometry(const OdometryReading& reading) {
    Stamp(1, reading.time_s);
    if (visit_.odometry) visit_.odometry(reading);
  }
  // Counts the steps back in time of one kind, as the CARMEN reader does.
  void Stamp(int kind, double time_s) {
    summary_->reordered_messages += time_s < last_s_[kind];
    last_s_[kind] = time_s;
  }

  const BagContents& contents_;
  const CarmenVisitor& visit_;
  SensorLog* summary_;
  std::vector<Role> roles_;  // by channel id
  double last_s_[3] = {-std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity(),
                       -std::numeric_limits<double>::infinity()};
  RosLaserScan ros_scan_;  // kept between messages: their buffers are reused
  LaserScan scan_;
  RosOdometry ros_odometry_;
  RosImu ros_imu_;
  RosTfMessage tf_;
};

}  // namespace

Status DecodeBagTopics(const BagContents& contents, const CarmenVisitor& visit, SensorLog* summary,
                       const bool* stop) {
  *summary = SensorLog();
  for (const BagTopic& topic : contents.topics)
    summary->message_counts[topic.topic] =
        static_cast<int>(std::min<std::int64_t>(topic.count, std::numeric_limits<int>::max()));
  summary->warnings = contents.warnings;

  std::unique_ptr<McapReader> reader;
  if (Status s = McapReader::Open(contents.path, &reader); !s.ok()) return s;
  MessageDecoder decoder(contents, visit, summary);
  McapMessage message;
  while ((stop == nullptr || !*stop) && reader->Next(&message))
    if (Status s = decoder.Decode(*reader, message); !s.ok()) return s;
  return reader->status();
}

Status ScanBagLog(const std::string& path, const BagReaderOptions& options,
                  const CarmenVisitor& visit, SensorLog* summary, BagContents* contents_out) {
  BagContents contents;
  if (Status s = ListBagTopics(path, options, &contents); !s.ok()) return s;
  if (!contents.selection.ok()) return contents.selection;
  if (Status s = DecodeBagTopics(contents, visit, summary); !s.ok()) return s;
  if (contents_out != nullptr) *contents_out = std::move(contents);
  return Status::Ok();
}

Status ReadBagLog(const std::string& path, const BagReaderOptions& options, SensorLog* log) {
  SensorLog read;
  CarmenVisitor visit;
  visit.scan = [&](const LaserScan& scan) { read.scans.push_back(scan); };
  visit.odometry = [&](const OdometryReading& reading) { read.odometry.push_back(reading); };
  visit.imu = [&](const ImuReading& reading) { read.imu.push_back(reading); };
  SensorLog summary;
  if (Status s = ScanBagLog(path, options, visit, &summary); !s.ok()) return s;
  summary.scans = std::move(read.scans);
  summary.odometry = std::move(read.odometry);
  summary.imu = std::move(read.imu);
  const auto by_time = [](const auto& a, const auto& b) { return a.time_s < b.time_s; };
  std::stable_sort(summary.scans.begin(), summary.scans.end(), by_time);
  std::stable_sort(summary.odometry.begin(), summary.odometry.end(), by_time);
  std::stable_sort(summary.imu.begin(), summary.imu.end(), by_time);
  summary.BuildEventStream();
  *log = std::move(summary);
  return Status::Ok();
}

}  // namespace hslam::bag
