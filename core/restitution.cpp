#include "restitution.hpp"

#include <limits>

namespace ringsim {

DashpotImpact clipped_dashpot(double g) {
  // ξ(t) solves ξ'' + 2gξ' + ξ = 0 with ξ(0) = 0, ξ'(0) = 1 (time in 1/ω0, speed in v0).
  // The force ξ + 2gξ' first vanishes at t* (where ξ'' = 0); after it the pair moves freely.
  if (g <= 0.0) return {1.0, 3.14159265358979323846};
  // (1 − g)(1 + g) keeps 1 − g² exact near critical damping, where both branches below stay
  // accurate (they depend smoothly on w² and s²); only w² = 0 itself needs its own limit.
  const double w2 = (1.0 - g) * (1.0 + g);
  double t_star, xi, xi_dot;
  if (w2 == 0.0) {
    t_star = 2.0;
    xi = t_star * std::exp(-t_star);
    xi_dot = (1.0 - t_star) * std::exp(-t_star);
  } else if (w2 > 0.0) {
    const double w = std::sqrt(w2);
    const double phase = std::atan2(2.0 * g * w, g * g - w * w);
    t_star = phase / w;
    const double decay = std::exp(-g * t_star);
    xi = decay * std::sin(phase) / w;
    xi_dot = decay * (std::cos(phase) - g / w * std::sin(phase));
  } else {
    const double s = std::sqrt(-w2);
    t_star = std::atanh(2.0 * g * s / (g * g + s * s)) / s;
    const double decay = std::exp(-g * t_star);
    xi = decay * std::sinh(s * t_star) / s;
    xi_dot = decay * (std::cosh(s * t_star) - g / s * std::sinh(s * t_star));
  }
  const double eps = -xi_dot;
  return {eps, t_star + xi / eps};
}

double damping_for_restitution(double eps) {
  if (eps >= 1.0) return 0.0;
  // ε(g) decreases monotonically from 1 (g = 0) to 0 (g → ∞): bracket, then bisect.
  double lo = 0.0, hi = 1.0;
  while (clipped_dashpot(hi).eps > eps && hi < 1e8) {
    lo = hi;
    hi *= 2.0;
  }
  for (int it = 0; it < 200 && hi - lo > 4 * std::numeric_limits<double>::epsilon() * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (clipped_dashpot(mid).eps > eps ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace ringsim
