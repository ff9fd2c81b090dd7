// Reading a ROS 2 bag: LaserScan messages decoded from an in-memory MCAP file (records,
// chunk decompression, CDR, conversion to HybridSLAM's LaserScan), per beam count and
// chunk compression. Issue 22's target: at least 100 000 LaserScan messages per second.
// Run: build/bin/bag_decode_benchmark --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <zstd.h>

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "bag/mcap_reader.h"
#include "bag/ros_conversions.h"
#include "bag/ros_messages.h"

namespace hslam::bag {
namespace {

constexpr int kScans = 2000;
constexpr int kScansPerChunk = 100;

// Little-endian MCAP records, written by hand (the format in bag/mcap_reader.cpp).
class Bytes {
 public:
  template <typename T>
  void Put(T value) {
    for (std::size_t i = 0; i < sizeof(T); ++i)
      data_.push_back(char((std::uint64_t(value) >> (8 * i)) & 0xff));
  }
  void PutFloat(float value) {
    std::uint32_t bits;
    std::memcpy(&bits, &value, 4);
    Put(bits);
  }
  void PutString(const std::string& text) {
    Put<std::uint32_t>(text.size());
    data_ += text;
  }
  void Record(std::uint8_t opcode, const std::string& body) {
    data_.push_back(char(opcode));
    Put<std::uint64_t>(body.size());
    data_ += body;
  }
  void Raw(const std::string& bytes) { data_ += bytes; }
  void Align(std::size_t alignment) {  // CDR: from the end of its 4-byte header
    while ((data_.size() - 4) % alignment != 0) data_.push_back(0);
  }
  const std::string& str() const { return data_; }

 private:
  std::string data_;
};

std::string LaserScanCdr(int i, int beams) {
  Bytes cdr;
  cdr.Raw(std::string("\x00\x01\x00\x00", 4));  // CDR little endian
  cdr.Put<std::int32_t>(1000 + i / 10);
  cdr.Put<std::uint32_t>((i % 10) * 100000000u);
  cdr.PutString(std::string("laser") + '\0');
  cdr.Align(4);
  const float fov = beams == 181 ? float(M_PI) : float(1.5 * M_PI);
  cdr.PutFloat(-fov / 2);
  cdr.PutFloat(fov / 2);
  cdr.PutFloat(fov / (beams - 1));
  cdr.PutFloat(0.0f);
  cdr.PutFloat(0.1f);
  cdr.PutFloat(0.05f);
  cdr.PutFloat(30.0f);
  cdr.Put<std::uint32_t>(beams);
  for (int k = 0; k < beams; ++k) cdr.PutFloat(1.0f + 0.01f * float((k * 37 + i) % 900));
  cdr.Put<std::uint32_t>(beams);  // intensities
  for (int k = 0; k < beams; ++k) cdr.PutFloat(float(k % 100));
  return cdr.str();
}

// kScans LaserScans on /scan in chunks of kScansPerChunk, stored or zstd-compressed.
std::string MakeMcap(int beams, bool zstd) {
  Bytes file;
  file.Raw(std::string("\x89MCAP0\r\n", 8));
  Bytes header;
  header.PutString("ros2");
  header.PutString("bench");
  file.Record(0x01, header.str());
  Bytes schema;
  schema.Put<std::uint16_t>(1);
  schema.PutString("sensor_msgs/msg/LaserScan");
  schema.PutString("ros2msg");
  schema.PutString("");
  Bytes channel;
  channel.Put<std::uint16_t>(1);
  channel.Put<std::uint16_t>(1);
  channel.PutString("/scan");
  channel.PutString("cdr");
  channel.Put<std::uint32_t>(0);
  for (int first = 0; first < kScans; first += kScansPerChunk) {
    Bytes records;
    if (first == 0) {
      records.Record(0x03, schema.str());
      records.Record(0x04, channel.str());
    }
    for (int i = first; i < first + kScansPerChunk; ++i) {
      Bytes message;
      message.Put<std::uint16_t>(1);
      message.Put<std::uint32_t>(i);
      message.Put<std::uint64_t>(1000000000000ull + i * 100000000ull);
      message.Put<std::uint64_t>(1000000000000ull + i * 100000000ull);
      message.Raw(LaserScanCdr(i, beams));
      records.Record(0x05, message.str());
    }
    std::string stored = records.str();
    if (zstd) {
      std::string compressed(ZSTD_compressBound(stored.size()), '\0');
      compressed.resize(
          ZSTD_compress(compressed.data(), compressed.size(), stored.data(), stored.size(), 3));
      stored = compressed;
    }
    Bytes chunk;
    chunk.Put<std::uint64_t>(0);
    chunk.Put<std::uint64_t>(0);
    chunk.Put<std::uint64_t>(records.str().size());
    chunk.Put<std::uint32_t>(0);
    chunk.PutString(zstd ? "zstd" : "");
    chunk.Put<std::uint64_t>(stored.size());
    chunk.Raw(stored);
    file.Record(0x06, chunk.str());
  }
  file.Record(0x0F, std::string(4, '\0'));   // DataEnd
  file.Record(0x02, std::string(20, '\0'));  // Footer
  file.Raw(std::string("\x89MCAP0\r\n", 8));
  return file.str();
}

// state.range(0): beams; state.range(1): 1 for zstd chunks.
void BM_DecodeLaserScans(benchmark::State& state) {
  const std::string bytes = MakeMcap(int(state.range(0)), state.range(1) == 1);
  RosLaserScan ros;
  LaserScan scan;
  std::string why;
  double checksum = 0.0;
  for (auto _ : state) {
    std::unique_ptr<McapReader> reader;
    if (!McapReader::FromMemory("bench.mcap", bytes, &reader).ok()) {
      state.SkipWithError("cannot open");
      return;
    }
    McapMessage message;
    int scans = 0;
    while (reader->Next(&message)) {
      if (!DecodeLaserScan(message.data, message.size, &ros, &why) ||
          !ToLaserScan(ros, MessageTime(ros.header, message.log_time_ns), Pose2(), &scan, &why)) {
        state.SkipWithError(why.c_str());
        return;
      }
      checksum += scan.ranges_m[1];
      ++scans;
    }
    if (scans != kScans) state.SkipWithError("not every scan read");
  }
  benchmark::DoNotOptimize(checksum);
  state.SetItemsProcessed(state.iterations() * kScans);
  state.SetBytesProcessed(state.iterations() * std::int64_t(bytes.size()));
}
BENCHMARK(BM_DecodeLaserScans)
    ->ArgNames({"beams", "zstd"})
    ->Args({181, 0})
    ->Args({181, 1})
    ->Args({1081, 0})
    ->Args({1081, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace hslam::bag

BENCHMARK_MAIN();
