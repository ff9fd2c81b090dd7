#ifndef HSLAM_CORE_MESSAGE_REORDERER_H_
#define HSLAM_CORE_MESSAGE_REORDERER_H_

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/log_source.h"
#include "core/sensor_data.h"

namespace hslam {

// Puts a log's messages, read in file order, into time order as they stream past, holding
// only those not yet due. `window_s` is the log's largest lateness: how far a message's
// stamp lies before the latest stamp read ahead of it in the file (a first pass measures
// it; 0 for a log already in order). A message is due once a stamp more than the window
// after its own was read, since no later message can then precede it. The order is the
// one ReadCarmenLog gives: by time; at equal times odometry, then IMU, then scans; then
// the file's order.
// What a first pass over a log measures for its replays, fed each stamp in file order:
// the span from the first stamp to the last, and the reorder window (the largest lateness
// of a stamp behind the latest one read before it) that MessageReorderer takes.
class StampWindow {
 public:
  void Add(double time_s) {
    first_s_ = std::min(first_s_, time_s);
    window_s_ = std::max(window_s_, latest_s_ - time_s);
    latest_s_ = std::max(latest_s_, time_s);
  }
  double window_s() const { return window_s_; }
  double duration_s() const { return latest_s_ > first_s_ ? latest_s_ - first_s_ : 0.0; }

 private:
  double first_s_ = std::numeric_limits<double>::infinity();
  double latest_s_ = -std::numeric_limits<double>::infinity();
  double window_s_ = 0.0;
};

class MessageReorderer {
 public:
  explicit MessageReorderer(double window_s) : window_s_(window_s) {}

  void Push(LaserScan&& scan);
  void Push(const OdometryReading& reading);
  void Push(const ImuReading& reading);

  // Hands the due messages (every message held, when `flush`) to `visit` in order; false
  // once a visitor's function returned false.
  bool Emit(const LogVisitor& visit, bool flush);

  // Messages held now.
  std::size_t held() const { return heap_.size(); }

 private:
  enum Rank : std::uint8_t { kOdometry = 0, kImu = 1, kScan = 2 };
  struct Entry {
    double time_s;
    Rank rank;
    std::uint64_t sequence;
    std::uint32_t slot;  // in the pool of its kind
  };
  // Messages of one kind held in reusable slots.
  template <typename Message>
  struct Pool {
    std::vector<Message> slots;
    std::vector<std::uint32_t> free;
    std::uint32_t Take(Message&& message);
  };

  void Insert(double time_s, Rank rank, std::uint32_t slot);

  const double window_s_;
  std::vector<Entry> heap_;  // a min-heap on (time, rank, sequence)
  Pool<LaserScan> scans_;
  Pool<OdometryReading> odometry_;
  Pool<ImuReading> imu_;
  std::uint64_t sequence_ = 0;
  double latest_s_ = -std::numeric_limits<double>::infinity();
};

}  // namespace hslam

#endif  // HSLAM_CORE_MESSAGE_REORDERER_H_
