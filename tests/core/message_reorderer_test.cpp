#include "core/message_reorderer.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <tuple>
#include <vector>

namespace hslam {
namespace {

// A message as the test tracks it: (time, rank: odometry 0, IMU 1, scan 2, file position).
using Key = std::tuple<double, int, int>;

// Pushes `keys` in the given (file) order, emitting after each push as a stream does, and
// returns what came out, in order; `held` gets the most messages held at once.
std::vector<Key> Reorder(const std::vector<Key>& keys, double window_s, std::size_t* held,
                         std::size_t stop_after = 0) {
  MessageReorderer reorderer(window_s);
  std::vector<Key> out;
  const auto keep = [&](double time_s, int rank, int position) {
    out.emplace_back(time_s, rank, position);
    return stop_after == 0 || out.size() < stop_after;
  };
  LogVisitor visit;
  // The file position rides in a field each kind has to spare.
  visit.odometry = [&](const OdometryReading& r) { return keep(r.time_s, 0, int(r.tv_mps)); };
  visit.imu = [&](const ImuReading& r) { return keep(r.time_s, 1, int(r.gyro_z_radps)); };
  visit.scan = [&](const LaserScan& s) { return keep(s.time_s, 2, s.sensor_id); };
  *held = 0;
  for (const auto& [time_s, rank, position] : keys) {
    if (rank == 0) reorderer.Push(OdometryReading{time_s, Pose2(), double(position), 0.0});
    if (rank == 1) reorderer.Push(ImuReading{time_s, double(position), 0.0, 0.0});
    if (rank == 2) {
      LaserScan scan;
      scan.time_s = time_s;
      scan.sensor_id = position;
      scan.ranges_m.assign(5, 1.0f);
      reorderer.Push(std::move(scan));
    }
    *held = std::max(*held, reorderer.held());
    if (!reorderer.Emit(visit, false)) return out;
  }
  reorderer.Emit(visit, true);
  return out;
}

// Whatever the file order within the window, the output is the sort by (time, kind, file
// position), and only the window's messages are held.
TEST(MessageReordererTest, GivesTheSortedOrderHoldingOnlyTheWindow) {
  std::mt19937 rng(7);
  std::vector<Key> keys;
  for (int i = 0; i < 3000; ++i) {
    // Stamps on a 10 ms grid (so that many repeat), jittered back by up to 50 ms.
    const double time_s = 0.01 * (i / 3) - 0.01 * std::uniform_int_distribution<int>(0, 5)(rng);
    keys.emplace_back(time_s, std::uniform_int_distribution<int>(0, 2)(rng), i);
  }
  double window_s = 0.0, latest_s = -1e9;
  for (const Key& key : keys) {
    window_s = std::max(window_s, latest_s - std::get<0>(key));
    latest_s = std::max(latest_s, std::get<0>(key));
  }
  std::vector<Key> sorted = keys;
  std::sort(sorted.begin(), sorted.end());
  std::size_t held = 0;
  EXPECT_EQ(Reorder(keys, window_s, &held), sorted);
  EXPECT_LT(held, 40u);
  // A window one stamp too small lets a late message through out of order.
  EXPECT_NE(Reorder(keys, window_s - 0.011, &held), sorted);
}

TEST(MessageReordererTest, RepeatedStampsGoOdometryThenImuThenScans) {
  const std::vector<Key> keys = {{1.0, 2, 0}, {1.0, 1, 1}, {1.0, 0, 2}, {1.0, 2, 3}, {2.0, 0, 4}};
  std::size_t held = 0;
  const std::vector<Key> expected = {
      {1.0, 0, 2}, {1.0, 1, 1}, {1.0, 2, 0}, {1.0, 2, 3}, {2.0, 0, 4}};
  EXPECT_EQ(Reorder(keys, 0.0, &held), expected);
}

TEST(MessageReordererTest, AVisitorThatSaysStopEndsTheStream) {
  std::vector<Key> keys;
  for (int i = 0; i < 50; ++i) keys.emplace_back(i * 0.1, 2, i);
  std::size_t held = 0;
  EXPECT_EQ(Reorder(keys, 0.0, &held, 7).size(), 7u);
}

}  // namespace
}  // namespace hslam
