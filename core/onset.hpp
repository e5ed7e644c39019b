#pragma once
// Contacts that begin inside an RK4 step, caught up at its end (integrator rk4_onset).
//
// The step is taken without the new contact's force (Stage::deferred), and the pair's motion is then corrected
// for the part of the step after the touch. So the contact starts at its touch, as with a split step, but the
// step is taken once: a split re-steps every particle of the target (in an aggregate, all of them) once more per
// onset, the catch-up moves two.
//
// Without the new force the pair's relative motion over the step is the cubic Hermite curve through its start
// and end (position and velocity, error O(h⁴)); the touch is where that curve first reaches r_i + r_j. From there
// the deviation the contact force makes (relative position and velocity, both spins) is integrated to the step's
// end by RK4 over `catch_up_substeps` sub-steps, against the same curve (spins interpolated linearly), and each
// particle takes its mass share (momentum and angular momentum kept). What the catch-up leaves out is the new
// force's effect on the pair's other contacts within the step: second order in the part of the step after the
// touch.

#include <cmath>
#include <limits>

#include "contacts.hpp"
#include "state.hpp"

namespace ringsim {

// The relative motion (i − j, nearest image) of a pair at the start (0) and end (h) of a step: position (m)
// and velocity (m s^-1).
struct PairPath {
  Vec3 r0, v0, r1, v1;
  double h;  // s

  Vec3 position(double s) const {
    const double x = s / h, x2 = x * x, x3 = x2 * x;
    return (2.0 * x3 - 3.0 * x2 + 1.0) * r0 + ((x3 - 2.0 * x2 + x) * h) * v0 + (3.0 * x2 - 2.0 * x3) * r1 +
           ((x3 - x2) * h) * v1;
  }
  Vec3 velocity(double s) const {
    const double x = s / h, x2 = x * x;
    return ((6.0 * x2 - 6.0 * x) / h) * (r0 - r1) + (3.0 * x2 - 4.0 * x + 1.0) * v0 + (3.0 * x2 - 2.0 * x) * v1;
  }
};

// Time s ∈ [0, h] at which the path reaches |r| = reach, for |r0| ≥ reach > |r1|: Newton's method on
// g(s) = |r(s)|² − reach² from the chord's root, inside the bracket it shrinks (a bisection wherever Newton would
// leave it, e.g. at a grazing touch), until g is at its rounding (4 ulps of reach²: no s does better) or the
// bracket is below 1e-15 h.
inline double path_touch(const PairPath& path, double reach) {
  const double reach2 = reach * reach, g0 = path.r0.squaredNorm() - reach2, g1 = path.r1.squaredNorm() - reach2;
  const double converged = 4.0 * std::numeric_limits<double>::epsilon() * reach2;
  double lo = 0.0, hi = path.h;
  double s = g0 > 0.0 ? path.h * g0 / (g0 - g1) : 0.0;
  for (int it = 0; it < 100; ++it) {
    const Vec3 r = path.position(s);
    const double g = r.squaredNorm() - reach2;
    if (std::abs(g) <= converged) break;
    (g > 0.0 ? lo : hi) = s;
    if (hi - lo <= 1e-15 * path.h) break;
    s -= g / (2.0 * r.dot(path.velocity(s)));
    if (!(s > lo && s < hi)) s = 0.5 * (lo + hi);
  }
  return s;
}

// The pair's bodies: radii (m), masses (kg), spins at the step's start and end (rad s^-1, inertial, rotating-frame
// axes).
struct PairBodies {
  double r_i, r_j, m_i, m_j;
  Vec3 w_i0, w_i1, w_j0, w_j1;
};

// What the contact begun at s does by the step's end: relative position and velocity (m, m s^-1) and the spins
// of i and j (rad s^-1).
struct OnsetCorrection {
  Vec3 dr = Vec3::Zero(), dv = Vec3::Zero(), dw_i = Vec3::Zero(), dw_j = Vec3::Zero();
};

inline constexpr int catch_up_substeps = 4;  // RK4 sub-steps over at most one step: ω0 h ≤ π/50, error ~1e-11

// The contact's force (eqs. 14-18, γ fixed at the onset) integrated from s to the step's end along the path.
template <class Friction>
OnsetCorrection catch_up(const PairPath& path, double s, const PairBodies& b, double omega0_sq, double gamma,
                         const Friction& friction, double frame_spin) {
  const double reach = b.r_i + b.r_j, total = b.m_i + b.m_j, reduced = b.m_i * b.m_j / total;
  // d/dt of the correction at time u: (dr', dv', dw_i', dw_j') = (dv, contact acceleration, spin rates).
  auto rate = [&](double u, const OnsetCorrection& y) {
    OnsetCorrection d;
    d.dr = y.dv;
    const Vec3 r = path.position(u) + y.dr, v = path.velocity(u) + y.dv;
    const double dist = r.norm();
    const Vec3 c = r / dist;
    const double fn_per_mass = omega0_sq * (reach - dist) - 2.0 * gamma * v.dot(c);
    if (!(fn_per_mass > 0.0)) return d;
    d.dv = fn_per_mass * c;
    if constexpr (Friction::spins) {
      const double x = u / path.h;
      const Vec3 w_i = (1.0 - x) * b.w_i0 + x * b.w_i1 + y.dw_i, w_j = (1.0 - x) * b.w_j0 + x * b.w_j1 + y.dw_j;
      const ContactFriction fr =
          contact_friction(friction, c, v, dist, reach, b.r_i, b.r_j, w_i, w_j, frame_spin, reduced * fn_per_mass,
                           reduced);
      if (fr.sliding) {
        d.dv -= (fr.force / reduced) * fr.ct;
        d.dw_i = (2.5 * fr.force * fr.arm_i / (b.m_i * b.r_i * b.r_i)) * fr.axis;
        d.dw_j = (2.5 * fr.force * fr.arm_j / (b.m_j * b.r_j * b.r_j)) * fr.axis;
      }
    }
    return d;
  };
  auto plus = [](const OnsetCorrection& y, double f, const OnsetCorrection& d) {
    return OnsetCorrection{y.dr + f * d.dr, y.dv + f * d.dv, y.dw_i + f * d.dw_i, y.dw_j + f * d.dw_j};
  };
  OnsetCorrection y;
  const double step = (path.h - s) / catch_up_substeps;
  for (int k = 0; k < catch_up_substeps; ++k) {
    const double u = s + k * step;
    const OnsetCorrection k1 = rate(u, y), k2 = rate(u + 0.5 * step, plus(y, 0.5 * step, k1));
    const OnsetCorrection k3 = rate(u + 0.5 * step, plus(y, 0.5 * step, k2)), k4 = rate(u + step, plus(y, step, k3));
    y = plus(plus(plus(plus(y, step / 6.0, k1), step / 3.0, k2), step / 3.0, k3), step / 6.0, k4);
  }
  return y;
}

}  // namespace ringsim
