#pragma once
// Friction policies (eqs. 16-18): none (no spins are integrated), or Coulomb friction k_f F_n
// against the sliding velocity at the contact point (lever arms: see add_contact_forces).
//
// Regularisation at zero sliding: the friction force is min(k_f F_n, (2/7) M |v_t| / τ_stop),
// where (2/7) M |v_t| / τ_stop is the force that stops the sliding of two homogeneous spheres in
// τ_stop (spins included: the sliding speed responds to a tangential force f as 7/2 f/M).
// Below that sliding speed the force is viscous, so v_t decays smoothly to zero instead of
// flipping sign every step; τ_stop is a few steps, so the model tends to exact Coulomb
// sticking as dt → 0.

namespace ringsim {

struct NoFriction {
  static constexpr bool spins = false;
};

struct CoulombFriction {
  static constexpr bool spins = true;
  static constexpr double stop_steps = 5.0;  // τ_stop in RK4 steps
  double k_f;        // 1
  double stop_rate;  // s^-1, 1/τ_stop
  double force(double normal_force, double reduced_mass, double sliding_speed) const {
    const double coulomb = k_f * normal_force;
    const double stopping = (2.0 / 7.0) * reduced_mass * sliding_speed * stop_rate;
    return coulomb < stopping ? coulomb : stopping;
  }
};

}  // namespace ringsim
