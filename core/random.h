#ifndef HSLAM_CORE_RANDOM_H_
#define HSLAM_CORE_RANDOM_H_

#include <algorithm>
#include <cstddef>
#include <random>

// Draws that give the same numbers on every standard library (the std distributions are
// implementation-defined), so that a seed gives the same run everywhere.

namespace hslam {

// Uniform in [0, 1): the top 53 bits of a 64-bit draw, times 2^-53 (exact).
inline double UniformUnit(std::mt19937_64& rng) {
  constexpr double kTwoToMinus53 = 1.0 / 9007199254740992.0;
  return static_cast<double>(rng() >> 11) * kTwoToMinus53;
}

// Uniform in [0, n), n >= 1.
inline std::size_t UniformIndex(std::mt19937_64& rng, std::size_t n) {
  return std::min(n - 1, static_cast<std::size_t>(UniformUnit(rng) * static_cast<double>(n)));
}

}  // namespace hslam

#endif  // HSLAM_CORE_RANDOM_H_
