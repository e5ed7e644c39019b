#include "gravity.hpp"

#include <cmath>

#include "units.hpp"

namespace ringsim {

namespace {

template <bool WithJerk>
void pair_sum(GravityScratch& g, std::size_t n, const ShearingBox& box, double s, double r_grav) {
  const double L = box.L, half = box.half, shear = box.shear_velocity, rg2 = r_grav * r_grav;
  const double* x = g.x.data();
  const double* y = g.y.data();
  const double* z = g.z.data();
  const double* vx = g.vx.data();
  const double* vy = g.vy.data();
  const double* vz = g.vz.data();
  const double* m = g.m.data();
  const double* r = g.r.data();
  double* ax = g.ax.data();
  double* ay = g.ay.data();
  double* az = g.az.data();
  double* jx = g.jx.data();
  double* jy = g.jy.data();
  double* jz = g.jz.data();
  for (std::size_t i = 0; i < n; ++i) {
    const double xi = x[i], yi = y[i], zi = z[i], vxi = vx[i], vyi = vy[i], vzi = vz[i], mi = m[i], ri = r[i];
    double sax = 0, say = 0, saz = 0, sjx = 0, sjy = 0, sjz = 0;
#pragma omp simd reduction(+ : sax, say, saz, sjx, sjy, sjz)
    for (std::size_t j = i + 1; j < n; ++j) {
      double dx = xi - x[j], dy = yi - y[j], dvy = vyi - vy[j];
      const double dz = zi - z[j], dvx = vxi - vx[j], dvz = vzi - vz[j];
      ShearingBox::nearest(L, half, s, shear, dx, dy, dvy);
      const double r2 = dx * dx + dy * dy + dz * dz;
      const double reach = ri + r[j];
      const bool inside = r2 < reach * reach;
      const double inv_r3 = inside ? 1.0 / (reach * reach * reach) : 1.0 / (r2 * std::sqrt(r2));
      const double w = r2 < rg2 ? units::G * inv_r3 : 0.0;
      // a_i = −G m_j R_ij/r³, a_j = +G m_i R_ij/r³ (R_ij = R_i − R_j)
      const double wi = -w * m[j], wj = w * mi;
      sax += wi * dx;
      say += wi * dy;
      saz += wi * dz;
      ax[j] += wj * dx;
      ay[j] += wj * dy;
      az[j] += wj * dz;
      if constexpr (WithJerk) {
        // eq. (A.5): d/dt (R/r³) = (V − 3 (R·V) R / r²)/r³; inside the sphere the force is linear in R.
        const double radial = inside ? 0.0 : 3.0 * (dx * dvx + dy * dvy + dz * dvz) / r2;
        const double ex = dvx - radial * dx, ey = dvy - radial * dy, ez = dvz - radial * dz;
        sjx += wi * ex;
        sjy += wi * ey;
        sjz += wi * ez;
        jx[j] += wj * ex;
        jy[j] += wj * ey;
        jz[j] += wj * ez;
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
}

void load(GravityScratch& g, const ParticleState& st) {
  const auto n = static_cast<std::size_t>(st.size());
  for (auto* v : {&g.x, &g.y, &g.z, &g.vx, &g.vy, &g.vz, &g.m, &g.r}) v->resize(n);
  for (auto* v : {&g.ax, &g.ay, &g.az, &g.jx, &g.jy, &g.jz}) v->assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    g.x[i] = st.pos(k, 0);
    g.y[i] = st.pos(k, 1);
    g.z[i] = st.pos(k, 2);
    g.vx[i] = st.vel(k, 0);
    g.vy[i] = st.vel(k, 1);
    g.vz[i] = st.vel(k, 2);
    g.m[i] = st.mass(k);
    g.r[i] = st.radius(k);
  }
}

}  // namespace

std::int64_t direct_gravity(const ParticleState& st, const ShearingBox& box, double t, double r_grav, bool with_jerk,
                            GravityScratch& g, Vec3Array& acc, Vec3Array& jerk) {
  const auto n = static_cast<std::size_t>(st.size());
  load(g, st);
  const double s = box.offset(t);
  if (with_jerk)
    pair_sum<true>(g, n, box, s, r_grav);
  else
    pair_sum<false>(g, n, box, s, r_grav);
  acc.resize(st.size(), 3);
  for (std::size_t i = 0; i < n; ++i) acc.row(static_cast<Eigen::Index>(i)) << g.ax[i], g.ay[i], g.az[i];
  if (with_jerk) {
    jerk.resize(st.size(), 3);
    for (std::size_t i = 0; i < n; ++i) jerk.row(static_cast<Eigen::Index>(i)) << g.jx[i], g.jy[i], g.jz[i];
  }
  return static_cast<std::int64_t>(n * (n - 1) / 2);
}

double gravity_potential(const ParticleState& st, const ShearingBox& box, double t, double r_grav) {
  const double s = box.offset(t);
  double energy = 0.0;
  for (Eigen::Index i = 0; i < st.size(); ++i)
    for (Eigen::Index j = i + 1; j < st.size(); ++j) {
      double dx = st.pos(i, 0) - st.pos(j, 0), dy = st.pos(i, 1) - st.pos(j, 1), dvy = 0.0;
      const double dz = st.pos(i, 2) - st.pos(j, 2);
      box.nearest(s, dx, dy, dvy);
      const double r2 = dx * dx + dy * dy + dz * dz;
      if (!(r2 < r_grav * r_grav)) continue;
      const double reach = st.radius(i) + st.radius(j), gmm = units::G * st.mass(i) * st.mass(j);
      energy -= r2 < reach * reach ? gmm * (3.0 * reach * reach - r2) / (2.0 * reach * reach * reach) : gmm / std::sqrt(r2);
    }
  return energy;
}

}  // namespace ringsim
