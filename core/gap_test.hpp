#pragma once
// Fast mode's conservative gap test: can two particles touch within a horizon H?
//
// Their separation R(s) departs from the straight line R0 + V0 s by at most |A0| H²/2 + |Ȧ| H³/6 (+ higher
// orders, (ΩH)^4 smaller), where A0 is the relative acceleration without contact forces (Hill terms and
// gravity's expansion) and Ȧ its rate: d/dt of the Hill terms is bounded by 2Ω|A| + 3Ω²|V|, and gravity
// contributes the jerk difference. A particle in contact may in addition change its velocity by up to dv (the
// caller's bound from its contacts). A pair is called able to touch when the line's closest approach within H
// leaves a gap within `safety` times all that.

#include <algorithm>
#include <cmath>

#include "state.hpp"

namespace ringsim {

struct GapTest {
  double horizon;  // s, H
  double omega;    // s^-1, Ω (0 in an inertial frame)
  static constexpr double safety = 2.0;

  // m: how far the pair's path may depart within H from the straight line R0 + V0 s.
  double curving(const Vec3& v0, const Vec3& a0, double jerk_difference) const {
    const double h = horizon, a = a0.norm();
    const double rate = 2.0 * omega * a + 3.0 * omega * omega * v0.norm() + jerk_difference;
    return 0.5 * a * h * h + rate * h * h * h / 6.0;
  }
  // m: the smallest gap |R0 + V0 s| − reach on the straight line over s in [0, H] (exact: the line's nearest
  // point to the origin, clamped to the horizon). Most close neighbours in a sheared layer pass side by side, and
  // their |V0| H, mostly shear along y, closes little of their gap.
  double straight_gap(const Vec3& r0, const Vec3& v0, double reach) const {
    const double vv = v0.squaredNorm();
    const double s = vv > 0.0 ? std::clamp(-r0.dot(v0) / vv, 0.0, horizon) : 0.0;
    return (r0 + s * v0).norm() - reach;
  }
  // gap: straight_gap(); curve: curving() (m); dv_sum: the pair's velocity changes from contacts (m s^-1).
  bool may_touch(double gap, double curve, double dv_sum) const {
    return gap <= safety * (curve + dv_sum * horizon);
  }
};

// GapTest::may_touch from a pair's centre distance d alone, for passing over most pairs cheaply. With u_max, a_max
// and j_max the largest speed relative to the shear flow, acceleration and jerk of any particle: |V0| ≤ 2 u_max +
// shear d, |A0| ≤ 2 a_max, the jerk difference ≤ 2 j_max; the straight line's closest approach leaves a gap of at
// least d − reach − |V0| H, and curving() grows with |V0|, |A0| and the jerk, so it is at most C0 + d shear Ω² H³/2.
// A pair with d (1 − shear H − safety shear Ω² H³/2) > reach + 2 u_max H + safety (C0 + dv H), with 5 % and 1e-9
// of room for rounding, is one that the test lets go too. The onset prediction's test, "gap > |V0| h + |A0| h²/2",
// is this bound's with safety 1 and Ω = 0 and no jerk.
struct FarBound {
  double straight;      // m, the straight line's closing bound at d = 0
  double curve;         // m, curving()'s bound at d = 0
  double per_distance;  // 1, their growth with d
  double horizon;       // s
  double safety;        // 1
  FarBound(const GapTest& test, double u_max, double a_max, double j_max, double shear, double safety_factor)
      : straight(2.0 * u_max * test.horizon),
        curve(test.curving(Vec3(2.0 * u_max, 0.0, 0.0), Vec3(2.0 * a_max, 0.0, 0.0), 2.0 * j_max)),
        per_distance(shear * (test.horizon +
                              safety_factor * 0.5 * test.omega * test.omega * std::pow(test.horizon, 3))),
        horizon(test.horizon),
        safety(safety_factor) {}
  bool holds(double separation_sq, double reach, double dv_sum) const {
    const double beyond = (1.0 + 1e-9) * reach + 1.05 * (straight + safety * (curve + dv_sum * horizon));
    const double kept = 1.0 - 1.05 * per_distance;
    return kept > 0.0 && separation_sq * kept * kept > beyond * beyond;
  }
};

}  // namespace ringsim
