#pragma once
// The shearing box: square L × L, shear-periodic in x, periodic in y, open in z.
// The image of a particle at x + L has y shifted by −s(t) and ẏ by −(3/2)ΩL (it orbits slower).

#include <cmath>

#include "state.hpp"

namespace ringsim {

struct ShearingBox {
  double L;               // m
  double half;            // m, L/2
  double shear_velocity;  // m s^-1, (3/2)ΩL; 0 in an inertial (plain periodic) box

  ShearingBox(double side, double shear_vel) : L(side), half(0.5 * side), shear_velocity(shear_vel) {}

  // y offset s(t) of the +L image, reduced to [−L/2, L/2).
  double offset(double t) const {
    double s = std::fmod(shear_velocity * t, L);
    if (s >= half) s -= L;
    if (s < -half) s += L;
    return s;
  }

  // Turns R_i − R_j into the separation from j's nearest image (and V_i − V_j into the relative
  // velocity of that image). Branch-free so that pair loops vectorise; positions may lie slightly
  // outside the box within an RK4 step.
  template <class Real>
  static inline void nearest(Real L, Real half, Real s, Real shear_velocity, Real& dx, Real& dy, Real& dvy) {
    dvy += nearest_image(L, half, s, dx, dy) * shear_velocity;
  }
  // nearest()'s separation part; returns the x image n (−1, 0 or 1), whose relative ẏ is n (3/2)ΩL.
  template <class Real>
  static inline Real nearest_image(Real L, Real half, Real s, Real& dx, Real& dy) {
    const Real n = static_cast<Real>(dx > half) - static_cast<Real>(dx < -half);
    dx -= n * L;
    dy += n * s;
    nearest_in_y(L, half, dy);
    return n;
  }
  // The y period's part: dy to the nearest period.
  template <class Real>
  static inline void nearest_in_y(Real L, Real half, Real& dy) {
    dy -= L * (static_cast<Real>(dy > half) - static_cast<Real>(dy < -half));
  }
  void nearest(double s, double& dx, double& dy, double& dvy) const {
    nearest(L, half, s, shear_velocity, dx, dy, dvy);
  }

  // Replace particles that left the box by their images inside it (an exact symmetry of
  // Hill's equations, so it may happen between any two steps).
  // A particle that crossed n boxes at once (only absurd speeds do) takes n image shifts.
  void wrap(ParticleState& st, double t) const {
    const double s = offset(t);
    for (Eigen::Index i = 0; i < st.size(); ++i) {
      double& x = st.pos(i, 0);
      double& y = st.pos(i, 1);
      if (x >= half || x < -half) {
        const double n = std::floor((x + half) / L);
        x -= n * L;
        y += n * s;
        st.vel(i, 1) += n * shear_velocity;
      }
      y -= L * std::floor((y + half) / L);
    }
  }
};

}  // namespace ringsim
