#include "restitution.hpp"

#include <algorithm>
#include <cmath>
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

namespace {

// Below this ε the overdamped ε(g) is flat enough for its rounding to move the bisection's path: plain bisection.
constexpr double shortcut_floor = 1e-3;

// ε(g) − eps has a root in [lo, hi], where it is f_lo > 0 and f_hi ≤ 0: regula falsi with the Illinois rule,
// until a step moves by less than `resolution`. Returns the point evaluated whose ε came closest to eps.
double illinois_root(double eps, double lo, double hi, double f_lo, double f_hi, double resolution) {
  double best = f_lo < -f_hi ? lo : hi, best_f = std::min(f_lo, -f_hi);
  int kept = 0;  // the end kept by the last step: +1 hi, −1 lo (kept twice, its value is halved)
  double last = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 60; ++it) {
    const double g = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    if (!(g > lo && g < hi)) break;  // the bracket is at its rounding
    const double f = clipped_dashpot(g).eps - eps;
    if (std::abs(f) < best_f) {
      best = g;
      best_f = std::abs(f);
    }
    if (f == 0.0 || std::abs(g - last) < resolution) break;
    last = g;
    if (f > 0.0) {
      lo = g;
      f_lo = f;
      if (kept == 1) f_hi *= 0.5;
      kept = 1;
    } else {
      hi = g;
      f_hi = f;
      if (kept == -1) f_lo *= 0.5;
      kept = -1;
    }
  }
  return best;
}

}  // namespace

double damping_for_restitution(double eps) {
  if (eps >= 1.0) return 0.0;
  // ε(g) decreases monotonically from 1 (g = 0) to 0 (g → ∞): bracket, then bisect to 4 ulps of the bracket.
  double lo = 0.0, hi = 1.0, eps_lo = 1.0, eps_hi = clipped_dashpot(hi).eps;
  while (eps_hi > eps && hi < 1e8) {
    lo = hi;
    eps_lo = eps_hi;
    hi *= 2.0;
    eps_hi = clipped_dashpot(hi).eps;
  }
  // The bisection's answer, with ε evaluated only near the root: once ε is seen to cross eps within `band` of
  // the root that regula falsi finds first, a halving whose midpoint lies farther than twice that from it goes
  // the way the monotone ε sends it. The band makes ε change there by ≥ 1e-13, ~1000 times its rounding:
  // |dε/dg| hi ≥ min(0.3, 1.5 ε) for ε ≥ shortcut_floor (measured, e.g. 0.0020 at ε = 1e-3, 0.084 at 0.05, 0.32
  // at 0.2, 1.2 at 0.5). So the result is bit for bit the plain bisection's (checked on 1e6 values of ε), with
  // ~27 evaluations of ε where the bisection took ~52.
  double root = 0.0;
  double band = 0.0;
  bool known = false;
  if (eps >= shortcut_floor && !(eps_hi > eps)) {
    band = 1e-13 / std::min(0.3, 1.5 * eps) * hi;
    root = illinois_root(eps, lo, hi, eps_lo - eps, eps_hi - eps, 1e-3 * band);
    known = clipped_dashpot(root - band).eps > eps && !(clipped_dashpot(root + band).eps > eps);
  }
  for (int it = 0; it < 200 && hi - lo > 4 * std::numeric_limits<double>::epsilon() * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    bool below_root;  // ε(mid) > eps
    if (known && mid < root - 2.0 * band)
      below_root = true;
    else if (known && mid > root + 2.0 * band)
      below_root = false;
    else
      below_root = clipped_dashpot(mid).eps > eps;
    (below_root ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

}  // namespace ringsim
