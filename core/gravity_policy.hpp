#pragma once
// The engine's self-gravity policies: none, or direct summation within r_grav (gravity.hpp) refreshed every ΔT
// and expanded linearly between refreshes (eq. 21). A policy that is off compiles to nothing in the step.

#include "gravity.hpp"
#include "state.hpp"

namespace ringsim {

struct NoGravity {
  static constexpr bool enabled = false;
};

struct DirectGravity {
  static constexpr bool enabled = true;
  double r_grav;   // m
  bool linear;     // expansion F + Ḟ (t − t0), else constant F
  bool mixed;      // pair terms in single precision
  double t0 = 0;   // s, time of the last refresh
  Vec3Array acc0;  // m s^-2 at t0
  Vec3Array jerk;  // m s^-3 at t0
  GravityScratch scratch;
};

}  // namespace ringsim
