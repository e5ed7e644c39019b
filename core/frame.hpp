#pragma once
// Frame policies: the external (tidal and Coriolis) terms of Hill's equations (7)-(9), or none.

#include <cmath>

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

  // The trigonometry of an exact step over h, shared by every particle.
  struct FreeStep {
    double h, c, s, one_minus_c;  // s, cos Ωh, sin Ωh, 1 − cos Ωh (from sin², no cancellation)
  };
  FreeStep free_step_over(double h) const {
    const double half_sin = std::sin(0.5 * omega * h);
    return {h, std::cos(omega * h), std::sin(omega * h), 2.0 * half_sin * half_sin};
  }
  // Exact motion over h under Hill's equations and a forcing a + j τ (gravity's linear expansion; τ from
  // the step start). Integrating ÿ once turns ẍ into x'' + Ω²x = C0 + C1 τ + C2 τ², solved by a quadratic
  // plus an epicycle; written as increments of the start values so nothing large cancels.
  void free_step(const FreeStep& f, Vec3& p, Vec3& v, const Vec3& a, const Vec3& j) const {
    const double o = omega, o2 = o * o, h = f.h, c = f.c, s = f.s, one_minus_c = f.one_minus_c;
    const double quad = o * j.y() / o2;                                       // C2/Ω²
    const double lin = (2.0 * o * a.y() + j.x()) / o2;                        // C1/Ω²
    const double x0 = p.x(), vx0 = v.x();
    const double lead = x0 - (2.0 * o * v.y() + 4.0 * o2 * x0 + a.x() - 2.0 * quad) / o2;  // x0 − A
    const double x = x0 - lead * one_minus_c + lin * h + quad * h * h + (vx0 - lin) * s / o;
    const double x_integral_excess =  // ∫(x − x0) dτ over h
        lead * (s / o - h) + 0.5 * lin * h * h + quad * h * h * h / 3.0 + (vx0 - lin) * one_minus_c / o2;
    const double z_rest = p.z() - a.z() / o2, vz_rest = v.z() - j.z() / o2;
    p.y() += v.y() * h - 2.0 * o * x_integral_excess + 0.5 * a.y() * h * h + j.y() * h * h * h / 6.0;
    v.y() += -2.0 * o * (x - x0) + a.y() * h + 0.5 * j.y() * h * h;
    p.x() = x;
    v.x() = vx0 * c + lin * one_minus_c + 2.0 * quad * h - lead * o * s;
    p.z() += -z_rest * one_minus_c + vz_rest * s / o + j.z() * h / o2;
    v.z() = v.z() * c + (j.z() / o2) * one_minus_c - z_rest * o * s;
  }
  // Spin components of a free particle turn at −Ω (add_spin_rotation), exactly.
  void free_spin(const FreeStep& f, Vec3& w) const {
    const double wx = w.x();
    w.x() = wx * f.c + w.y() * f.s;
    w.y() = w.y() * f.c - wx * f.s;
  }
};

// Free space: no external field, a plain periodic box; for two-body checks.
struct InertialFrame {
  static constexpr bool rotating = false;
  void add_acceleration(const Vec3Array&, const Vec3Array&, Vec3Array&) const {}
  void add_spin_rotation(const Vec3Array&, Vec3Array&) const {}
  double frame_spin() const { return 0.0; }
  double shear_rate() const { return 0.0; }
  struct FreeStep {
    double h;  // s
  };
  FreeStep free_step_over(double h) const { return {h}; }
  void free_step(const FreeStep& f, Vec3& p, Vec3& v, const Vec3& a, const Vec3& j) const {
    const double h = f.h;
    p += h * v + (0.5 * h * h) * a + (h * h * h / 6.0) * j;
    v += h * a + (0.5 * h * h) * j;
  }
  void free_spin(const FreeStep&, Vec3&) const {}
};

}  // namespace ringsim
