#pragma once
// The gravity pair loop, included by one translation unit per instruction set (gravity_isa_*.cpp) so that a
// portable build still runs AVX2/AVX-512 code where the CPU has it (gravity.cpp picks at run time).
//
// Pairs are summed once (i < j) in an inner loop free of branches and of writes to i, so it vectorises
// (#pragma omp simd). The sum over j runs in vector lanes, so the last bits of a result depend on the
// instruction set picked (the same on one machine, run after run).
//
// Real = double, or float for the mixed precision: positions relative to the box centre (|x| ≤ L/2, so
// a separation of 2 m carries ~1e-6 relative rounding at L = 250 m) and the pair terms in single precision,
// twice the vector lanes; the sums are returned in double (relative force error ~1e-6, bounded in
// tests/test_gravity.py).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "box.hpp"
#include "gravity.hpp"
#include "units.hpp"

// Internal linkage on purpose: each instruction-set unit must keep its own copy (one inline template
// shared by name across the units would be merged by the linker into a single, arbitrary one).
namespace ringsim::gravity_kernel {
namespace {

// Particles come sorted by x (gravity.cpp), so the partners j > i within R_grav in x form two runs: those
// just to the right of i, and, through the sheared image, those near the right edge when i is near the left
// one (R_grav < L/2 keeps the runs apart). Pairs outside both runs are farther than R_grav and are skipped;
// returns the number of pairs examined.
template <bool WithJerk, class Real>
std::int64_t pair_sum(GravitySoa<Real>& g, std::size_t n, const ShearingBox& box, double s, double r_grav) {
  const Real L = static_cast<Real>(box.L), half = static_cast<Real>(box.half),
             shear = static_cast<Real>(box.shear_velocity), sh = static_cast<Real>(s);
  const Real rg2 = static_cast<Real>(r_grav * r_grav), G = static_cast<Real>(units::G);
  const Real* x = g.x.data();
  const Real* y = g.y.data();
  const Real* z = g.z.data();
  const Real* vx = g.vx.data();
  const Real* vy = g.vy.data();
  const Real* vz = g.vz.data();
  const Real* m = g.m.data();
  const Real* r = g.r.data();
  Real* ax = g.ax.data();
  Real* ay = g.ay.data();
  Real* az = g.az.data();
  Real* jx = g.jx.data();
  Real* jy = g.jy.data();
  Real* jz = g.jz.data();
  const Real reach_x = static_cast<Real>(r_grav);
  std::int64_t examined = 0;
  std::size_t near_end = 0, image_start = 0;  // first j with x_j > x_i + R_grav, first with x_j ≥ x_i + L − R_grav
  for (std::size_t i = 0; i < n; ++i) {
    const Real xi = x[i], yi = y[i], zi = z[i], vxi = vx[i], vyi = vy[i], vzi = vz[i], mi = m[i], ri = r[i];
    Real sax = 0, say = 0, saz = 0, sjx = 0, sjy = 0, sjz = 0;
    near_end = std::max(near_end, i + 1);
    while (near_end < n && x[near_end] - xi <= reach_x) ++near_end;
    while (image_start < n && x[image_start] - xi < L - reach_x) ++image_start;
    const std::size_t runs[2][2] = {{i + 1, near_end}, {std::max(near_end, image_start), n}};
    for (const auto& run : runs) {
    examined += static_cast<std::int64_t>(run[1] - run[0]);
#pragma omp simd reduction(+ : sax, say, saz, sjx, sjy, sjz)
    for (std::size_t j = run[0]; j < run[1]; ++j) {
      Real dx = xi - x[j], dy = yi - y[j], dvy = vyi - vy[j];
      const Real dz = zi - z[j], dvx = vxi - vx[j], dvz = vzi - vz[j];
      ShearingBox::nearest(L, half, sh, shear, dx, dy, dvy);
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real reach = ri + r[j];
      const bool inside = r2 < reach * reach;
      // Inside the sphere the force goes as R/reach³: the distance is taken as max(r, reach), so one square
      // root and one division serve both cases (and the jerk's 1/r²).
      const Real inv = Real(1) / std::max(std::sqrt(r2), reach);
      const Real inv_r3 = inv * inv * inv;
      const Real w = r2 < rg2 ? G * inv_r3 : Real(0);
      // a_i = −G m_j R_ij/r³, a_j = +G m_i R_ij/r³ (R_ij = R_i − R_j)
      const Real wi = -w * m[j], wj = w * mi;
      sax += wi * dx;
      say += wi * dy;
      saz += wi * dz;
      ax[j] += wj * dx;
      ay[j] += wj * dy;
      az[j] += wj * dz;
      if constexpr (WithJerk) {
        // eq. (A.5): d/dt (R/r³) = (V − 3 (R·V) R / r²)/r³; inside the sphere the force is linear in R.
        const Real radial = inside ? Real(0) : Real(3) * (dx * dvx + dy * dvy + dz * dvz) * (inv * inv);
        const Real ex = dvx - radial * dx, ey = dvy - radial * dy, ez = dvz - radial * dz;
        sjx += wi * ex;
        sjy += wi * ey;
        sjz += wi * ez;
        jx[j] += wj * ex;
        jy[j] += wj * ey;
        jz[j] += wj * ez;
      }
    }
    }
    ax[i] += sax;
    ay[i] += say;
    az[i] += saz;
    if constexpr (WithJerk) {
      jx[i] += sjx;
      jy[i] += sjy;
      jz[i] += sjz;
    }
  }
  return examined;
}

std::int64_t pair_sums(GravityScratch& g, std::size_t n, const ShearingBox& box, double s, double r_grav,
                       bool with_jerk, bool mixed) {
  if (mixed)
    return with_jerk ? pair_sum<true>(g.single, n, box, s, r_grav) : pair_sum<false>(g.single, n, box, s, r_grav);
  return with_jerk ? pair_sum<true>(g.full, n, box, s, r_grav) : pair_sum<false>(g.full, n, box, s, r_grav);
}

}  // namespace
}  // namespace ringsim::gravity_kernel
