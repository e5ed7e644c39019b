#pragma once
// Fast mode's conservative gap test: can two particles touch within a horizon H?
//
// Their separation R(s) moves by at most |V0| H + |A0| H²/2 + |Ȧ| H³/6 (+ higher orders, (ΩH)^4 smaller),
// where A0 is the relative acceleration without contact forces (Hill terms and gravity's expansion) and
// Ȧ its rate: d/dt of the Hill terms is bounded by 2Ω|A| + 3Ω²|V|, and gravity contributes the jerk
// difference. A particle in contact may in addition change its velocity by up to dv (the caller's bound
// from its contacts); a pair is called able to touch when its gap is within `safety` times all that.

#include <cmath>

#include "state.hpp"

namespace ringsim {

struct GapTest {
  double horizon;  // s, H
  double omega;    // s^-1, Ω (0 in an inertial frame)
  static constexpr double safety = 2.0;

  // m: how far the pair may close its gap within H from its own motion.
  double closing(const Vec3& v0, const Vec3& a0, double jerk_difference) const {
    const double h = horizon, v = v0.norm(), a = a0.norm();
    const double rate = 2.0 * omega * a + 3.0 * omega * omega * v + jerk_difference;
    return v * h + 0.5 * a * h * h + rate * h * h * h / 6.0;
  }
  bool may_touch(double gap, double closing_own, double dv_sum) const {
    return gap <= safety * (closing_own + dv_sum * horizon);
  }
};

}  // namespace ringsim
