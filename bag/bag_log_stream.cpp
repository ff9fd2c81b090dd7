#include "bag/bag_log_stream.h"

#include <algorithm>
#include <limits>
#include <utility>

#include "bag/bag_reader.h"
#include "core/message_reorderer.h"

namespace hslam::bag {

Status BagLogStream::Open(const std::string& path, const BagReaderOptions& options,
                          std::unique_ptr<BagLogStream>* stream) {
  std::unique_ptr<BagLogStream> opened(new BagLogStream());
  if (Status s = ListBagTopics(path, options, &opened->contents_); !s.ok()) return s;
  if (!opened->contents_.selection.ok()) return opened->contents_.selection;
  // The pass that measures: counts, span, and each message's lateness behind the latest
  // stamp read before it in the file (MessageReorderer's window).
  Counts& counts = opened->counts_;
  StampWindow stamps;
  const auto seen = [&stamps](double time_s) { stamps.Add(time_s); };
  CarmenVisitor visit;
  visit.scan = [&](const LaserScan& scan) {
    ++counts.front_scans;
    seen(scan.time_s);
  };
  visit.odometry = [&](const OdometryReading& reading) {
    ++counts.odometry;
    seen(reading.time_s);
  };
  visit.imu = [&](const ImuReading& reading) {
    ++counts.imu;
    seen(reading.time_s);
  };
  if (Status s = DecodeBagTopics(opened->contents_, visit, &opened->summary_); !s.ok()) return s;
  opened->window_s_ = stamps.window_s();
  opened->duration_s_ = stamps.duration_s();
  *stream = std::move(opened);
  return Status::Ok();
}

Status BagLogStream::Replay(const LogVisitor& visit) const {
  MessageReorderer reorderer(window_s_);
  bool stop = false;
  const auto emit = [&] { stop = stop || !reorderer.Emit(visit, false); };
  CarmenVisitor read;
  read.scan = [&](const LaserScan& scan) {
    LaserScan copy = scan;
    reorderer.Push(std::move(copy));
    emit();
  };
  read.odometry = [&](const OdometryReading& reading) {
    reorderer.Push(reading);
    emit();
  };
  read.imu = [&](const ImuReading& reading) {
    reorderer.Push(reading);
    emit();
  };
  SensorLog summary;
  if (Status s = DecodeBagTopics(contents_, read, &summary, &stop); !s.ok()) return s;
  if (!stop) reorderer.Emit(visit, true);
  return Status::Ok();
}

}  // namespace hslam::bag
