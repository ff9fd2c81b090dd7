#ifndef HSLAM_TESTS_BACKEND_SIMULATED_KEYFRAMES_H_
#define HSLAM_TESTS_BACKEND_SIMULATED_KEYFRAMES_H_

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "backend/keyframe.h"
#include "core/builtin_worlds.h"
#include "core/simulator.h"

// Drives through the simulated worlds and their keyframes at the true poses: the
// loop-closure and back-end tests' scenes.
namespace hslam::backend {

// One drive of a built-in world, simulated once per process.
inline SimulationResult* SimulateDrive(const std::string& world_name, int seed) {
  auto* sim = new SimulationResult;
  BuiltinWorld world;
  EXPECT_TRUE(MakeBuiltinWorld(world_name, &world).ok());
  SimulatorOptions options;
  options.seed = seed;
  EXPECT_TRUE(Simulate(world, options, sim).ok());
  return sim;
}

inline const SimulationResult& OfficeDrive() {
  static const SimulationResult* const result = SimulateDrive("office", 3);
  return *result;
}

// A lap of the corridor-loop building: 180 m of 2.2 m wide corridors with doors.
inline const SimulationResult& CorridorLoopDrive() {
  static const SimulationResult* const result = SimulateDrive("corridor-loop", 1);
  return *result;
}

// Keyframes every 0.5 m of the true path of `sim`, at their true poses.
inline void DriveKeyframes(const SimulationResult& sim, std::vector<Keyframe>* keyframes,
                           std::vector<Pose2>* poses) {
  const std::vector<const LaserScan*> scans = sim.log.ScansOf(0);
  double travelled = 0.0;
  for (std::size_t s = 0; s < scans.size(); ++s) {
    const Pose2& truth = sim.groundtruth[s].pose;
    if (!poses->empty()) {
      const double step = (poses->back().Inverse() * truth).Norm();
      if (step < 0.5) continue;
      travelled += step;
    }
    Keyframe keyframe;
    keyframe.id = static_cast<int>(keyframes->size());
    keyframe.scan_index = static_cast<int>(s);
    keyframe.time_s = scans[s]->time_s;
    keyframe.scan = std::make_shared<const LaserScan>(*scans[s]);
    keyframe.travelled_m = travelled;
    keyframes->push_back(keyframe);
    poses->push_back(truth);
  }
}

inline void OfficeKeyframes(std::vector<Keyframe>* keyframes, std::vector<Pose2>* poses) {
  DriveKeyframes(OfficeDrive(), keyframes, poses);
}

}  // namespace hslam::backend

#endif  // HSLAM_TESTS_BACKEND_SIMULATED_KEYFRAMES_H_
