#ifndef HSLAM_TESTS_BACKEND_OFFICE_KEYFRAMES_H_
#define HSLAM_TESTS_BACKEND_OFFICE_KEYFRAMES_H_

#include <gtest/gtest.h>

#include <vector>

#include "backend/keyframe.h"
#include "core/builtin_worlds.h"
#include "core/simulator.h"

// A drive through the simulated office (seed 3) and its keyframes at the true poses: the
// loop-closure and back-end tests' scene.
namespace hslam::backend {

inline const SimulationResult& OfficeDrive() {
  static const SimulationResult* const result = [] {
    auto* sim = new SimulationResult;
    BuiltinWorld world;
    EXPECT_TRUE(MakeBuiltinWorld("office", &world).ok());
    SimulatorOptions options;
    options.seed = 3;
    EXPECT_TRUE(Simulate(world, options, sim).ok());
    return sim;
  }();
  return *result;
}

// Keyframes every 0.5 m of the true path, at their true poses.
inline void OfficeKeyframes(std::vector<Keyframe>* keyframes, std::vector<Pose2>* poses) {
  const SimulationResult& sim = OfficeDrive();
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
    keyframe.scan = scans[s];
    keyframe.travelled_m = travelled;
    keyframes->push_back(keyframe);
    poses->push_back(truth);
  }
}

}  // namespace hslam::backend

#endif  // HSLAM_TESTS_BACKEND_OFFICE_KEYFRAMES_H_
