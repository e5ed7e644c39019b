#include "gravity.hpp"

#include <algorithm>
#include <cmath>

#include "units.hpp"

namespace ringsim {

// One per instruction set (gravity_isa_*.cpp); only base exists where the others are not compiled.
std::int64_t gravity_pairs_base(GravityScratch&, std::size_t, const ShearingBox&, double, double, bool, bool);
#if defined(RINGSIM_GRAVITY_ISA)
std::int64_t gravity_pairs_avx2(GravityScratch&, std::size_t, const ShearingBox&, double, double, bool, bool);
std::int64_t gravity_pairs_avx512(GravityScratch&, std::size_t, const ShearingBox&, double, double, bool, bool);
#endif

namespace {

using PairSums = std::int64_t (*)(GravityScratch&, std::size_t, const ShearingBox&, double, double, bool, bool);

PairSums pair_sums_for_this_cpu(const char** name) {
#if defined(RINGSIM_GRAVITY_ISA)
  if (__builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl")) {
    *name = "avx512";
    return gravity_pairs_avx512;
  }
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) {
    *name = "avx2";
    return gravity_pairs_avx2;
  }
#endif
  *name = "base";
  return gravity_pairs_base;
}

// The state in the pair loop's order, ascending x (see gravity_kernel.hpp).
template <class Real>
void load(GravitySoa<Real>& g, const ParticleState& st, std::vector<Eigen::Index>& order) {
  const auto n = static_cast<std::size_t>(st.size());
  order.resize(n);
  for (std::size_t i = 0; i < n; ++i) order[i] = static_cast<Eigen::Index>(i);
  std::sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return st.pos(a, 0) < st.pos(b, 0) || (st.pos(a, 0) == st.pos(b, 0) && a < b);
  });
  for (auto* v : {&g.x, &g.y, &g.z, &g.vx, &g.vy, &g.vz, &g.m, &g.r}) v->resize(n);
  for (auto* v : {&g.ax, &g.ay, &g.az, &g.jx, &g.jy, &g.jz}) v->assign(n, Real(0));
  for (std::size_t i = 0; i < n; ++i) {
    const auto k = order[i];
    g.x[i] = static_cast<Real>(st.pos(k, 0));
    g.y[i] = static_cast<Real>(st.pos(k, 1));
    g.z[i] = static_cast<Real>(st.pos(k, 2));
    g.vx[i] = static_cast<Real>(st.vel(k, 0));
    g.vy[i] = static_cast<Real>(st.vel(k, 1));
    g.vz[i] = static_cast<Real>(st.vel(k, 2));
    g.m[i] = static_cast<Real>(st.mass(k));
    g.r[i] = static_cast<Real>(st.radius(k));
  }
}

template <class Real>
void store(const GravitySoa<Real>& g, const std::vector<Eigen::Index>& order, bool with_jerk, Vec3Array& acc,
           Vec3Array& jerk) {
  const auto n = g.x.size();
  acc.resize(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i) acc.row(order[i]) << g.ax[i], g.ay[i], g.az[i];
  if (!with_jerk) return;
  jerk.resize(static_cast<Eigen::Index>(n), 3);
  for (std::size_t i = 0; i < n; ++i) jerk.row(order[i]) << g.jx[i], g.jy[i], g.jz[i];
}

}  // namespace

const char* gravity_instruction_set() {
  const char* name = nullptr;
  pair_sums_for_this_cpu(&name);
  return name;
}

std::int64_t direct_gravity(const ParticleState& st, const ShearingBox& box, double t, double r_grav, bool with_jerk,
                            bool mixed, GravityScratch& g, Vec3Array& acc, Vec3Array& jerk) {
  const auto n = static_cast<std::size_t>(st.size());
  const char* isa = nullptr;
  const PairSums pair_sums = pair_sums_for_this_cpu(&isa);
  if (mixed)
    load(g.single, st, g.order);
  else
    load(g.full, st, g.order);
  const std::int64_t examined = pair_sums(g, n, box, box.offset(t), r_grav, with_jerk, mixed);
  if (mixed)
    store(g.single, g.order, with_jerk, acc, jerk);
  else
    store(g.full, g.order, with_jerk, acc, jerk);
  return examined;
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
