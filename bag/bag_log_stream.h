#ifndef HSLAM_BAG_BAG_LOG_STREAM_H_
#define HSLAM_BAG_BAG_LOG_STREAM_H_

#include <memory>
#include <string>

#include "bag/bag_contents.h"
#include "bag/bag_reader_options.h"
#include "core/log_source.h"
#include "core/sensor_data.h"
#include "core/status.h"

namespace hslam::bag {

// A ROS 2 bag (MCAP) as a LogSource, as CarmenLogStream is a CARMEN log: read again on
// each replay and put in ReadBagLog's time order by a MessageReorderer, so memory is one
// chunk of the file plus the messages in flight, whatever the bag's length. Open() reads
// the file twice for what the replays need: the topics and their choice
// (ListBagTopics), then the counts, the span and how far messages stray from time order.
class BagLogStream final : public RecordedLog {
 public:
  // Errors as ReadBagLog's.
  static Status Open(const std::string& path, const BagReaderOptions& options,
                     std::unique_ptr<BagLogStream>* stream);

  const Counts& counts() const override { return counts_; }
  Status Replay(const LogVisitor& visit) const override;

  // All that ReadBagLog gives but the messages: message counts per topic, the truncation
  // warning, reordered messages.
  const SensorLog& summary() const override { return summary_; }
  // From the first message to the last.
  double duration_s() const override { return duration_s_; }
  // The largest lateness of a message in the file (seconds; 0 when in time order).
  double reorder_window_s() const { return window_s_; }
  // The topics and the choice made.
  const BagContents& contents() const { return contents_; }

 private:
  BagLogStream() = default;

  BagContents contents_;
  Counts counts_;
  SensorLog summary_;
  double duration_s_ = 0.0;
  double window_s_ = 0.0;
};

}  // namespace hslam::bag

#endif  // HSLAM_BAG_BAG_LOG_STREAM_H_
