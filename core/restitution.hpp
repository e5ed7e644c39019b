#pragma once
// Normal coefficient of restitution of the linear spring-dashpot (eq. 14) and the laws of ε_n.
//
// The normal force is F_n = max(0, kξ + βξ̇): the dashpot never pulls the particles together,
// so a contact ends when F_n reaches zero, and the pair then separates freely. With k/M = ω0²
// and β/M = 2γ, the free two-body impact has a closed form (underdamped, critical or overdamped);
// damping_for_restitution() inverts it, so the realised ε_n is the target exactly, down to
// ε_n → 0 (ε_n < e⁻² needs γ > ω0). The contact lasts π/ω0 for ε_n → 1 and up to ~1.4 π/ω0 at
// ε_n = 0.1 (see clipped_dashpot()).

#include <cmath>

namespace ringsim {

struct DashpotImpact {
  double eps;       // post/pre normal speed ratio, 1
  double duration;  // contact duration in units of 1/ω0 (π for an undamped spring)
};

// Free two-body impact with damping ratio g = γ/ω0 ≥ 0.
DashpotImpact clipped_dashpot(double g);

// The g = γ/ω0 that gives restitution eps ∈ (0, 1]; exact to ~1e-14.
double damping_for_restitution(double eps);

// Bridges et al. (1984) law (19): ε_n = max((v_n/v_c)^exponent, floor) above v_c, 1 below.
struct BridgesLaw {
  double v_c;       // m s^-1
  double exponent;  // 1, negative
  double floor;     // 1
  double eps(double v_n) const {
    if (!(v_n > v_c)) return 1.0;
    return std::fmax(std::pow(v_n / v_c, exponent), floor);
  }
};

// Restitution policies: the damping rate γ (s^-1) for a contact that starts at normal speed v_n, and whether it
// is nonzero.
struct ConstantRestitution {
  double gamma;  // s^-1
  double gamma_at_onset(double /*v_n*/) const { return gamma; }
  bool damped_at_onset(double /*v_n*/) const { return gamma > 0.0; }
};

struct BridgesRestitution {
  BridgesLaw law;
  double omega0;  // s^-1
  double gamma_at_onset(double v_n) const { return omega0 * damping_for_restitution(law.eps(v_n)); }
  // gamma_at_onset(v_n) > 0, without its root search
  bool damped_at_onset(double v_n) const { return law.eps(v_n) < 1.0; }
};

}  // namespace ringsim
