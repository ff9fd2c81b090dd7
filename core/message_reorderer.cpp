#include "core/message_reorderer.h"

#include <algorithm>
#include <limits>

namespace hslam {
namespace {

// std::push_heap builds a max-heap: "a after b" puts the earliest message on top.
struct Later {
  template <typename Entry>
  bool operator()(const Entry& a, const Entry& b) const {
    if (a.time_s != b.time_s) return a.time_s > b.time_s;
    if (a.rank != b.rank) return a.rank > b.rank;
    return a.sequence > b.sequence;
  }
};

}  // namespace

template <typename Message>
std::uint32_t MessageReorderer::Pool<Message>::Take(Message&& message) {
  if (free.empty()) {
    slots.push_back(std::move(message));
    return static_cast<std::uint32_t>(slots.size() - 1);
  }
  const std::uint32_t slot = free.back();
  free.pop_back();
  slots[slot] = std::move(message);
  return slot;
}

void MessageReorderer::Push(LaserScan&& scan) {
  const double time_s = scan.time_s;
  Insert(time_s, kScan, scans_.Take(std::move(scan)));
}

void MessageReorderer::Push(const OdometryReading& reading) {
  Insert(reading.time_s, kOdometry, odometry_.Take(OdometryReading(reading)));
}

void MessageReorderer::Push(const ImuReading& reading) {
  Insert(reading.time_s, kImu, imu_.Take(ImuReading(reading)));
}

void MessageReorderer::Insert(double time_s, Rank rank, std::uint32_t slot) {
  latest_s_ = std::max(latest_s_, time_s);
  heap_.push_back({time_s, rank, sequence_++, slot});
  std::push_heap(heap_.begin(), heap_.end(), Later());
}

bool MessageReorderer::Emit(const LogVisitor& visit, bool flush) {
  while (!heap_.empty() && (flush || heap_.front().time_s < latest_s_ - window_s_)) {
    std::pop_heap(heap_.begin(), heap_.end(), Later());
    const Entry entry = heap_.back();
    heap_.pop_back();
    bool go_on = true;
    switch (entry.rank) {
      case kScan:
        scans_.free.push_back(entry.slot);
        if (visit.scan) go_on = visit.scan(scans_.slots[entry.slot]);
        break;
      case kOdometry:
        odometry_.free.push_back(entry.slot);
        if (visit.odometry) go_on = visit.odometry(odometry_.slots[entry.slot]);
        break;
      case kImu:
        imu_.free.push_back(entry.slot);
        if (visit.imu) go_on = visit.imu(imu_.slots[entry.slot]);
        break;
    }
    if (!go_on) return false;
  }
  return true;
}

}  // namespace hslam
