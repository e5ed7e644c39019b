// The gravity kernel (double and mixed, every instruction set the CPU has) against a scalar reference written
// here from eq. (10) and (A.5): all pairs within R_grav through the nearest sheared image, the inside-sphere
// softening r/R^3 for overlapping particles.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <random>
#include <string>

#include "box.hpp"
#include "gravity.hpp"
#include "units.hpp"

namespace {

void reference(const ringsim::ParticleState& st, const ringsim::ShearingBox& box, double t, double r_grav,
               ringsim::Vec3Array& acc, ringsim::Vec3Array& jerk) {
  const auto n = st.size();
  acc.setZero(n, 3);
  jerk.setZero(n, 3);
  const double s = box.offset(t);
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j < n; ++j) {
      if (i == j) continue;
      double dx = st.pos(i, 0) - st.pos(j, 0), dy = st.pos(i, 1) - st.pos(j, 1), dz = st.pos(i, 2) - st.pos(j, 2);
      double dvx = st.vel(i, 0) - st.vel(j, 0), dvy = st.vel(i, 1) - st.vel(j, 1), dvz = st.vel(i, 2) - st.vel(j, 2);
      const double n_img = (dx > box.half) - (dx < -box.half);
      dx -= n_img * box.L;
      dy += n_img * s;
      dvy += n_img * box.shear_velocity;
      dy -= box.L * ((dy > box.half) - (dy < -box.half));
      const double r = std::sqrt(dx * dx + dy * dy + dz * dz), reach = st.radius(i) + st.radius(j);
      if (r >= r_grav) continue;
      const double d = std::max(r, reach), w = ringsim::units::G * st.mass(j) / (d * d * d);
      const double q = r < reach ? 0.0 : 1.0 / (r * r);
      const double radial = 3.0 * (dx * dvx + dy * dvy + dz * dvz) * q;
      acc.row(i) -= w * Eigen::RowVector3d(dx, dy, dz);
      jerk.row(i) -= w * Eigen::RowVector3d(dvx - radial * dx, dvy - radial * dy, dvz - radial * dz);
    }
}

double worst_relative(const ringsim::Vec3Array& a, const ringsim::Vec3Array& b) {
  double worst = 0;
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    worst = std::max(worst, (a.row(i) - b.row(i)).norm() / b.row(i).norm());
  return worst;
}

}  // namespace

TEST_CASE("the gravity pair sums match a scalar reference, double and mixed") {
  for (int n : {60, 500}) {
    const double L = std::sqrt(n * M_PI / 0.25), r_grav = n == 60 ? 0.45 * L : 30.0;
    ringsim::ShearingBox box(L, 1.5 * 2e-4 * L);
    ringsim::ParticleState st;
    std::mt19937_64 rng(7 + n);
    std::uniform_real_distribution<double> u(-0.5, 0.5);
    st.pos.resize(n, 3);
    st.vel.resize(n, 3);
    st.spin.setZero(n, 3);
    st.radius.setConstant(n, 1.0);
    st.mass.setConstant(n, 900.0 * 4.0 / 3.0 * M_PI);
    for (int i = 0; i < n; ++i) {
      st.pos.row(i) << u(rng) * L, u(rng) * L, u(rng) * 3.0;
      st.vel.row(i) << u(rng) * 1e-3, -1.5 * 2e-4 * st.pos(i, 0) + u(rng) * 1e-3, u(rng) * 1e-3;
    }
    st.pos.row(0) << 0.0, 0.0, 0.0;  // an overlapping pair: the softened force
    st.pos.row(1) << 1.5, 0.0, 0.0;
    const double t = 1234.5;
    ringsim::Vec3Array ref_acc, ref_jerk;
    reference(st, box, t, r_grav, ref_acc, ref_jerk);
    for (bool mixed : {false, true}) {
      ringsim::GravityScratch scratch;
      ringsim::Vec3Array acc, jerk;
      acc.setZero(n, 3);
      jerk.setZero(n, 3);
      const auto examined = ringsim::direct_gravity(st, box, t, r_grav, true, mixed, scratch, acc, jerk);
      INFO("N = ", n, mixed ? " mixed" : " double", " on ", std::string(ringsim::gravity_instruction_set()));
      CHECK(examined >= 1);
      CHECK(examined <= static_cast<std::int64_t>(n) * (n - 1) / 2);
      // double: the same terms summed in another order (measured 4e-15); mixed: single-precision pair terms
      // (measured 5e-6 force, 1.3e-5 jerk; the bound for the force is 2e-5)
      CHECK(worst_relative(acc, ref_acc) < (mixed ? 2e-5 : 1e-13));
      CHECK(worst_relative(jerk, ref_jerk) < (mixed ? 5e-5 : 1e-13));
    }
  }
}
