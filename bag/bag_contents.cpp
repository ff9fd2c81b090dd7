#include "bag/bag_contents.h"

#include <algorithm>
#include <map>
#include <memory>

#include "bag/mcap_reader.h"
#include "bag/ros_messages.h"
#include "bag/transform_tree.h"
#include "core/text_parsing.h"

namespace hslam::bag {
namespace {

// A one-line InvalidInput: the file's own strings (topics, types, frame ids) may hold
// control characters, shown escaped.
Status Bad(const std::string& message) { return Status::InvalidInput(PrintableText(message)); }

constexpr std::size_t kMaxFrameIds = 8;

void NoteFrame(const std::string& frame, BagTopic* topic) {
  if (topic->frame_ids.size() < kMaxFrameIds &&
      std::find(topic->frame_ids.begin(), topic->frame_ids.end(), frame) == topic->frame_ids.end())
    topic->frame_ids.push_back(frame);
}

std::string List(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text.empty() ? "none" : text;
}

std::string TopicsOfKind(const BagContents& contents, RosType kind) {
  std::vector<std::string> names;
  for (const BagTopic& topic : contents.topics)
    if (topic.kind == kind) names.push_back(topic.topic);
  return List(names);
}

// Chooses the topic of one kind: the named one (checked), else the only one. `required`:
// none is an error. Returns false with the error in *status.
bool ChooseTopic(const BagContents& contents, RosType kind, const std::string& named,
                 const char* flag, bool required, std::string* chosen, Status* status) {
  const std::string& path = contents.path;
  const std::string type = RosTypeName(kind);
  if (named == "none" && !required) return true;
  if (!named.empty()) {
    const BagTopic* topic = contents.Find(named);
    if (topic == nullptr) {
      *status = Bad(path + ": no topic " + named + " (" + type +
                    " topics: " + TopicsOfKind(contents, kind) + ")");
      return false;
    }
    if (topic->kind != kind) {
      *status = Bad(path + ": topic " + named + " has type " + topic->type + ", not " + type +
                    " (" + type + " topics: " + TopicsOfKind(contents, kind) + ")");
      return false;
    }
    *chosen = named;
  } else {
    std::vector<std::string> candidates;
    for (const BagTopic& topic : contents.topics)
      if (topic.kind == kind) candidates.push_back(topic.topic);
    if (candidates.size() > 1) {
      *status = Bad(path + ": " + std::to_string(candidates.size()) + " " + type + " topics (" +
                    List(candidates) + "): choose one with " + flag);
      return false;
    }
    if (candidates.empty()) {
      if (!required) return true;
      std::vector<std::string> all;
      for (const BagTopic& topic : contents.topics) all.push_back(topic.topic + " " + topic.type);
      *status = Bad(path + ": no " + type + " topic (topics: " + List(all) + ")");
      return false;
    }
    *chosen = candidates.front();
  }
  const BagTopic* topic = contents.Find(*chosen);
  if (topic->message_encoding != "cdr") {
    *status = Bad(path + ": topic " + *chosen + " has message encoding '" +
                  topic->message_encoding + "', not cdr (ROS 2)");
    return false;
  }
  return true;
}

// What the pass over the file gathers besides the topics.
struct Transforms {
  TransformTree tree;
  // base_frame's parents on /tf, each with how many transforms onto base_frame it has.
  std::map<std::string, std::int64_t> base_parents;
};

Status Select(const BagReaderOptions& options, const Transforms& transforms,
              BagContents* contents) {
  Status status;
  const std::string& path = contents->path;
  if (!ChooseTopic(*contents, RosType::kLaserScan, options.scan_topic, "--scan-topic", true,
                   &contents->scan_topic, &status) ||
      !ChooseTopic(*contents, RosType::kOdometry, options.odom_topic, "--odom-topic", false,
                   &contents->odom_topic, &status) ||
      !ChooseTopic(*contents, RosType::kImu, options.imu_topic, "--imu-topic", false,
                   &contents->imu_topic, &status))
    return status;
  contents->base_frame = TransformTree::Normalized(options.base_frame);
  const BagTopic* scans = contents->Find(contents->scan_topic);
  contents->laser_frame =
      scans->frame_ids.empty() ? "" : TransformTree::Normalized(scans->frame_ids.front());
  if (options.laser_mount) {
    contents->T_base_laser = *options.laser_mount;
  } else if (contents->laser_frame == contents->base_frame || contents->laser_frame.empty()) {
    contents->T_base_laser = Pose2();
  } else if (const auto mount =
                 transforms.tree.Lookup(contents->base_frame, contents->laser_frame)) {
    contents->T_base_laser = *mount;
    contents->mount_from_tf = true;
  } else {
    return Bad(
        path + ": no transform " + contents->base_frame + " <- " + contents->laser_frame +
        " (the scans' frame) on /tf_static or /tf (transforms: " + List(transforms.tree.Edges()) +
        "): choose the robot frame with --base-frame or give the mounting with --laser-mount "
        "x,y,yaw");
  }
  if (!contents->odom_topic.empty() || options.odom_topic == "none") return Status::Ok();
  // No odometry topic: odom_frame -> base_frame on /tf, when there is one.
  std::string odom_frame = TransformTree::Normalized(options.odom_frame);
  if (odom_frame.empty()) {
    if (transforms.base_parents.size() > 1) {
      std::vector<std::string> parents;
      for (const auto& [parent, count] : transforms.base_parents) parents.push_back(parent);
      return Bad(path + ": " + contents->base_frame + " has " + std::to_string(parents.size()) +
                 " parents on /tf (" + List(parents) +
                 "): choose the odometry frame with --odom-frame");
    }
    if (transforms.base_parents.empty()) return Status::Ok();
    odom_frame = transforms.base_parents.begin()->first;
  }
  contents->odom_frame = odom_frame;
  const auto count = transforms.base_parents.find(odom_frame);
  contents->tf_odometry_count = count == transforms.base_parents.end() ? 0 : count->second;
  contents->odometry_from_tf = contents->tf_odometry_count > 0;
  return Status::Ok();
}

}  // namespace

double BagTopic::RateHz() const {
  return count > 1 && last_s > first_s ? (count - 1) / (last_s - first_s) : 0.0;
}

const BagTopic* BagContents::Find(const std::string& topic) const {
  for (const BagTopic& t : topics)
    if (t.topic == topic) return &t;
  return nullptr;
}

Status ListBagTopics(const std::string& path, const BagReaderOptions& options,
                     BagContents* contents) {
  *contents = BagContents();
  contents->path = path;
  if (std::string why; !options.IsValid(&why)) return Status::InvalidInput(why);
  std::unique_ptr<McapReader> reader;
  if (Status s = McapReader::Open(path, &reader); !s.ok()) return s;
  contents->profile = reader->profile();

  std::map<std::string, BagTopic> topics;
  Transforms transforms;
  const std::string base_frame = TransformTree::Normalized(options.base_frame);
  McapMessage message;
  RosHeader header;
  RosTfMessage tf;
  std::string why;
  while (reader->Next(&message)) {
    const McapChannel& channel = *message.channel;
    BagTopic& topic = topics[channel.topic];
    if (topic.count == 0) {
      topic.topic = channel.topic;
      topic.type = channel.schema_name;
      topic.message_encoding = channel.message_encoding;
      topic.kind = RosTypeOf(channel.schema_name);
      topic.first_s = topic.last_s = NanosecondsToSeconds(message.log_time_ns);
    }
    ++topic.count;
    const double time_s = NanosecondsToSeconds(message.log_time_ns);
    topic.first_s = std::min(topic.first_s, time_s);
    topic.last_s = std::max(topic.last_s, time_s);
    if (topic.kind == RosType::kOther || topic.message_encoding != "cdr") continue;
    if (topic.kind != RosType::kTfMessage) {
      if (!DecodeHeader(message.data, message.size, &header, &why))
        return Bad(reader->Where(message) + " on " + channel.topic + ": " + why);
      NoteFrame(header.frame_id, &topic);
      continue;
    }
    if (channel.topic != "/tf" && channel.topic != "/tf_static") continue;
    if (!DecodeTfMessage(message.data, message.size, &tf, &why))
      return Bad(reader->Where(message) + " on " + channel.topic + ": " + why);
    for (const RosTransform& t : tf.transforms) {
      if (!IsFinite(t))
        return Bad(reader->Where(message) + " on " + channel.topic + ": the transform " +
                   t.header.frame_id + " -> " + t.child_frame_id + " is not finite (NaN or inf)");
      NoteFrame(t.header.frame_id + " -> " + t.child_frame_id, &topic);
      transforms.tree.Set(t.header.frame_id, t.child_frame_id,
                          PlanarPose(t.translation, t.rotation));
      if (channel.topic == "/tf" && TransformTree::Normalized(t.child_frame_id) == base_frame) {
        ++transforms.base_parents[TransformTree::Normalized(t.header.frame_id)];
      }
    }
  }
  if (!reader->status().ok()) return reader->status();
  if (reader->truncated()) contents->warnings.push_back(reader->warning());
  for (auto& [name, topic] : topics) contents->topics.push_back(std::move(topic));
  contents->selection = Select(options, transforms, contents);
  return Status::Ok();
}

}  // namespace hslam::bag
