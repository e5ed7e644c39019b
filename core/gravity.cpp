#include "gravity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "units.hpp"

namespace ringsim {

// One per instruction set (gravity_isa_*.cpp); only base exists where the others are not compiled.
std::int64_t gravity_pairs_base(GravityScratch&, const ShearingBox&, double, double, bool, bool);
#if defined(RINGSIM_GRAVITY_ISA)
std::int64_t gravity_pairs_avx2(GravityScratch&, const ShearingBox&, double, double, bool, bool);
std::int64_t gravity_pairs_avx512(GravityScratch&, const ShearingBox&, double, double, bool, bool);
#endif

namespace {

using PairSums = std::int64_t (*)(GravityScratch&, const ShearingBox&, double, double, bool, bool);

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

// The rows in strips of x (GravityStrips), each strip by ascending y, or one strip by ascending x. Positions lie
// in the box (wrapped).
void arrange(const ParticleState& st, const ShearingBox& box, double r_grav, GravityScratch& g) {
  const auto n = static_cast<std::size_t>(st.size());
  auto& strips = g.strips;
  // Strips narrower than L − 2 R_grav, so that no strip within R_grav of a particle holds partners that are
  // within R_grav only through the x image (those are found in the image strips).
  const bool one_strip = box.L < GravityStrips::min_side_over_r_grav * r_grav;
  const auto count = one_strip ? std::size_t{1}
                               : static_cast<std::size_t>(
                                     std::max(std::floor(box.L / (r_grav / GravityStrips::per_r_grav)),
                                              std::ceil(box.L / (box.L - 2.0 * r_grav)) + 1.0));
  strips.width = box.L / static_cast<double>(count);
  g.strip_of.resize(n);
  strips.start.assign(count + 1, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const double k = std::floor((st.pos(static_cast<Eigen::Index>(i), 0) + box.half) / strips.width);
    g.strip_of[i] = static_cast<int>(std::clamp(k, 0.0, static_cast<double>(count - 1)));
    ++strips.start[static_cast<std::size_t>(g.strip_of[i]) + 1];
  }
  for (std::size_t k = 0; k < count; ++k) strips.start[k + 1] += strips.start[k];
  const int axis = one_strip ? 0 : 1;  // within a strip
  auto before = [&](Eigen::Index a, Eigen::Index b) {
    const int sa = g.strip_of[static_cast<std::size_t>(a)], sb = g.strip_of[static_cast<std::size_t>(b)];
    if (sa != sb) return sa < sb;
    return st.pos(a, axis) < st.pos(b, axis) || (st.pos(a, axis) == st.pos(b, axis) && a < b);
  };
  // The keys are distinct, so any sort gives the one order. Over a gravity interval few particles change places:
  // the last order, sorted by insertion, costs ~N where a full sort costs N log N (a new state: the full sort).
  if (g.order.size() == n) {
    std::size_t moves = 0;
    const std::size_t affordable = 16 * n;
    for (std::size_t k = 1; k < n && moves <= affordable; ++k) {
      const Eigen::Index moving = g.order[k];
      std::size_t at = k;
      for (; at > 0 && before(moving, g.order[at - 1]); --at) g.order[at] = g.order[at - 1];
      g.order[at] = moving;
      moves += k - at;
    }
    if (moves <= affordable) return;
  }
  g.order.resize(n);
  for (std::size_t i = 0; i < n; ++i) g.order[i] = static_cast<Eigen::Index>(i);
  std::sort(g.order.begin(), g.order.end(), before);
}

template <class Real>
void load(GravitySoa<Real>& g, const ParticleState& st, const std::vector<Eigen::Index>& order) {
  const auto n = static_cast<std::size_t>(st.size());
  if (g.x.size() != n) g.resize(n);
  for (auto* v : {&g.ax, &g.ay, &g.az, &g.jx, &g.jy, &g.jz}) std::fill_n(v->data(), n, Real(0));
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
  const char* isa = nullptr;
  const PairSums pair_sums = pair_sums_for_this_cpu(&isa);
  // A value finite in double but beyond single precision's range would be inf in the single copy and turn every
  // partner's field into NaN, hiding which particle blew up: such a state takes the double loop.
  constexpr double single_max = std::numeric_limits<float>::max();
  mixed = mixed && (st.pos.array().abs() <= single_max).all() && (st.vel.array().abs() <= single_max).all();
  arrange(st, box, r_grav, g);
  if (mixed)
    load(g.single, st, g.order);
  else
    load(g.full, st, g.order);
  const std::int64_t examined = pair_sums(g, box, box.offset(t), r_grav, with_jerk, mixed);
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
