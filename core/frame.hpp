#pragma once
// Frame policies: the external (tidal and Coriolis) terms of Hill's equations (7)-(9), or none.

#include "state.hpp"

namespace ringsim {

// Linearised Hill's equations: ẍ = 2Ωẏ + 3Ω²x, ÿ = −2Ωẋ, z̈ = −Ω²z (per unit mass).
struct HillFrame {
  double omega;  // s^-1
  static constexpr bool rotating = true;
  void add_acceleration(const Vec3Array& p, const Vec3Array& v, Vec3Array& a) const {
    const double o2 = omega * omega;
    a.col(0).array() += 2.0 * omega * v.col(1).array() + 3.0 * o2 * p.col(0).array();
    a.col(1).array() -= 2.0 * omega * v.col(0).array();
    a.col(2).array() -= o2 * p.col(2).array();
  }
  // Spins are inertial vectors in rotating axes: their components turn at −Ω (dω/dt = −Ω × ω).
  void add_spin_rotation(const Vec3Array& w, Vec3Array& dw) const {
    dw.col(0).array() += omega * w.col(1).array();
    dw.col(1).array() -= omega * w.col(0).array();
  }
  double frame_spin() const { return omega; }    // s^-1, Ω along z
  double shear_rate() const { return 1.5 * omega; }  // s^-1, ẏ = −(3/2)Ωx
};

// Free space: no external field, a plain periodic box; for two-body checks.
struct InertialFrame {
  static constexpr bool rotating = false;
  void add_acceleration(const Vec3Array&, const Vec3Array&, Vec3Array&) const {}
  void add_spin_rotation(const Vec3Array&, Vec3Array&) const {}
  double frame_spin() const { return 0.0; }
  double shear_rate() const { return 0.0; }
};

}  // namespace ringsim
