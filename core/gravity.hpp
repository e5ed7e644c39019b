#pragma once
// Self-gravity by direct summation within R_grav over nearest images (eq. 10), with the jerk
// of eq. (A.5) for the linear expansion F(t) = F(t0) + Ḟ (t − t0) of eq. (21).
//
// Overlapping spheres (centre distance r < r_i + r_j = R) attract like a point mass inside a
// uniform sphere of radius R: force ∝ r/R³, continuous at contact and finite at r = 0. Real
// overlaps are ~1e-4 R, where this differs from 1/r² by ~3e-4.
//
// Pairs are summed once (i < j) in an inner loop free of branches and of writes to i, so the
// compiler vectorises it (#pragma omp simd, -fopenmp-simd); the result does not depend on the
// vector width, because each pair's terms are computed alike and summed in a fixed order.

#include <cstdint>
#include <vector>

#include "box.hpp"
#include "state.hpp"

namespace ringsim {

struct GravityScratch {  // structure-of-arrays copy of the state for the pair loop
  std::vector<double> x, y, z, vx, vy, vz, m, r, ax, ay, az, jx, jy, jz;
};

// Accelerations (m s^-2) and their time derivatives (m s^-3) at time t; jerk untouched when
// with_jerk is false. Returns the number of pairs examined.
std::int64_t direct_gravity(const ParticleState& st, const ShearingBox& box, double t, double r_grav, bool with_jerk,
                            GravityScratch& scratch, Vec3Array& acc, Vec3Array& jerk);

// Potential energy (J) of the same pair interaction, for the energy integral (A.1).
double gravity_potential(const ParticleState& st, const ShearingBox& box, double t, double r_grav);

}  // namespace ringsim
