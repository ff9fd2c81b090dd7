#include "backend/scan_alignment.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "core/builtin_worlds.h"
#include "core/simulator.h"

namespace hslam::backend {
namespace {

// Simulated scans along a path through room B1 of the office, at their true poses and at
// poses with independent noise (what a laser track between keyframes leaves).
struct Drive {
  std::vector<LaserScan> scans;
  std::vector<const LaserScan*> scan_pointers;
  Trajectory truth;
  Trajectory noisy;
};

Drive MakeDrive() {
  Drive drive;
  BuiltinWorld office;
  EXPECT_TRUE(MakeBuiltinWorld("office", &office).ok());
  const LaserOptions laser;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise_m(0.0, 0.02), noise_rad(0.0, 0.005);
  constexpr int kScans = 60;
  drive.scans.resize(kScans);
  for (int i = 0; i < kScans; ++i) {
    const Pose2 pose(1.5 + 0.1 * i, 2.0 + 0.05 * i, 0.4 + 0.01 * i);
    SimulateLaserScan(office.world, laser, pose, rng, &drive.scans[i]);
    drive.truth.push_back({0.1 * i, pose});
    drive.noisy.push_back({0.1 * i, pose * Pose2(noise_m(rng), noise_m(rng), noise_rad(rng))});
  }
  for (const LaserScan& scan : drive.scans) drive.scan_pointers.push_back(&scan);
  return drive;
}

// Mean error of the motions between consecutive scans (metres).
double MeanStepError(const Trajectory& estimate, const Trajectory& truth) {
  double sum = 0.0;
  for (std::size_t i = 1; i < truth.size(); ++i) {
    const Pose2 true_step = truth[i - 1].pose.Inverse() * truth[i].pose;
    const Pose2 step = estimate[i - 1].pose.Inverse() * estimate[i].pose;
    sum += (true_step.Inverse() * step).Norm();
  }
  return sum / (truth.size() - 1);
}

TEST(ScanAlignmentTest, ShrinksTheNoiseBetweenNeighbouringScans) {
  const Drive drive = MakeDrive();
  Trajectory trajectory = drive.noisy;
  ScanAlignmentStats stats;
  AlignScansToNeighbours(drive.scan_pointers, ScanAlignmentOptions(), &trajectory, &stats);
  EXPECT_GT(stats.aligned, 50);
  const double before = MeanStepError(drive.noisy, drive.truth);
  const double after = MeanStepError(trajectory, drive.truth);
  EXPECT_LT(after, 0.7 * before) << "before " << before << " after " << after;
}

TEST(ScanAlignmentTest, DisabledOrEmptyLeavesTheTrajectory) {
  const Drive drive = MakeDrive();
  ScanAlignmentOptions options;
  options.enabled = false;
  Trajectory trajectory = drive.noisy;
  AlignScansToNeighbours(drive.scan_pointers, options, &trajectory);
  for (std::size_t i = 0; i < trajectory.size(); ++i) {
    EXPECT_EQ(trajectory[i].pose.x, drive.noisy[i].pose.x);
    EXPECT_EQ(trajectory[i].pose.yaw, drive.noisy[i].pose.yaw);
  }
  Trajectory empty;
  AlignScansToNeighbours({}, ScanAlignmentOptions(), &empty);
  EXPECT_TRUE(empty.empty());
}

TEST(ScanAlignmentTest, ValidatesOptions) {
  EXPECT_TRUE(ScanAlignmentOptions().IsValid(nullptr));
  ScanAlignmentOptions options;
  options.cell_m = 0.0;
  std::string why;
  EXPECT_FALSE(options.IsValid(&why));
  EXPECT_NE(why.find("cell_m"), std::string::npos);
}

}  // namespace
}  // namespace hslam::backend
