#ifndef HSLAM_TESTS_CORE_SIMULATION_HELPERS_H_
#define HSLAM_TESTS_CORE_SIMULATION_HELPERS_H_

#include <gtest/gtest.h>

#include <string>

#include "core/builtin_worlds.h"
#include "core/simulator.h"

// The simulator tests' shared set-up: options without noise, and one drive of a built-in
// world.
namespace hslam {

inline SimulatorOptions NoiseFree() {
  SimulatorOptions options;
  options.laser.range_noise_m = 0.0;
  options.laser.dropout_probability = 0.0;
  options.laser.spurious_max_range_probability = 0.0;
  options.odometry_error = 0.0;
  options.encoder_noise_fraction = 0.0;
  return options;
}

inline SimulationResult SimulateBuiltin(const std::string& world_name,
                                        const SimulatorOptions& options) {
  BuiltinWorld world;
  EXPECT_TRUE(MakeBuiltinWorld(world_name, &world).ok());
  SimulationResult result;
  const Status status = Simulate(world, options, &result);
  EXPECT_TRUE(status.ok()) << status.message();
  return result;
}

}  // namespace hslam

#endif  // HSLAM_TESTS_CORE_SIMULATION_HELPERS_H_
