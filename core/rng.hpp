#pragma once
// Portable random numbers: std::mt19937_64 is fully specified by the standard; the uniform and
// normal transforms are written out so that a seed gives the same draws with any standard library.

#include <cmath>
#include <cstdint>
#include <random>

namespace ringsim {

struct Rng {
  std::mt19937_64 engine;
  explicit Rng(std::uint64_t seed) : engine(seed) {}
  double uniform() { return static_cast<double>(engine() >> 11) * 0x1.0p-53; }  // [0, 1)
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() {  // Box–Muller, one draw per call
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
  }
};

}  // namespace ringsim
