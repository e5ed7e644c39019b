#pragma once
// Self-gravity by direct summation within R_grav over nearest images (eq. 10), with the jerk
// of eq. (A.5) for the linear expansion F(t) = F(t0) + Ḟ (t − t0) of eq. (21).
//
// Overlapping spheres (centre distance r < r_i + r_j = R) attract like a point mass inside a
// uniform sphere of radius R: force ∝ r/R³, continuous at contact and finite at r = 0. Real
// overlaps are ~1e-4 R, where this differs from 1/r² by ~3e-4.
//
// The pair loop itself is in gravity_kernel.hpp, compiled for AVX-512, AVX2 and plain x86-64 (or the
// build's own target elsewhere) and picked at run time from what the CPU supports.

#include <cstdint>
#include <vector>

#include "box.hpp"
#include "state.hpp"

namespace ringsim {

template <class Real>
struct GravitySoa {  // structure-of-arrays copy of the state for the pair loop
  std::vector<Real> x, y, z, vx, vy, vz, m, r, ax, ay, az, jx, jy, jz;
};

struct GravityScratch {
  GravitySoa<double> full;          // double precision
  GravitySoa<float> single;         // mixed precision
  std::vector<Eigen::Index> order;  // particle of each row (ascending x)
};

// Accelerations (m s^-2) and their time derivatives (m s^-3) at time t; jerk untouched when
// with_jerk is false; `mixed`: pair terms in single precision. Requires positions inside the box (wrapped)
// and r_grav < L/2. Returns the number of pairs examined.
std::int64_t direct_gravity(const ParticleState& st, const ShearingBox& box, double t, double r_grav, bool with_jerk,
                            bool mixed, GravityScratch& scratch, Vec3Array& acc, Vec3Array& jerk);

// The instruction set the pair loop runs with on this CPU: "avx512", "avx2" or "base".
const char* gravity_instruction_set();

// Potential energy (J) of the same pair interaction, for the energy integral (A.1).
double gravity_potential(const ParticleState& st, const ShearingBox& box, double t, double r_grav);

}  // namespace ringsim
