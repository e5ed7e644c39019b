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
  // One row's pairs, by partner row: separation, G/r³ (0 beyond R_grav), 1/r² of the jerk (0 inside the
  // sphere), and the x image's term of the relative ẏ (runs whose image is found per pair).
  std::vector<Real> pair_dx, pair_dy, pair_dz, pair_w, pair_q, pair_n;
};

// The pair loop's order (gravity_kernel.hpp). Where R_grav's circle is a small part of the box, strips in x of a
// fraction of R_grav, each sorted by y, so that the partners of a particle within R_grav lie in a few runs of
// rows inside its circle's chords: the pairs examined grow as N R_grav², not N² R_grav / L. Where the circle
// spans most of the box, one strip sorted by x (pairs within R_grav in x; fewer, longer runs).
struct GravityStrips {
  // Measured (AVX2, double, a uniform layer): strips examine 0.63 of the sorted-x pairs in 0.69 of the instructions
  // at L = 3.6 R_grav (N = 5000), but 1.10 of the pairs in 1.17 of the instructions at L = 2.6 R_grav (N = 500).
  static constexpr double min_side_over_r_grav = 3.0;
  static constexpr int per_r_grav = 3;  // strips across R_grav: narrower ones fit the circle closer, at more runs
  double width = 0.0;                   // m, L / count
  std::vector<std::size_t> start;       // first row of each strip, and the row count last
  std::size_t count() const { return start.size() - 1; }
};

struct GravityScratch {
  GravitySoa<double> full;          // double precision
  GravitySoa<float> single;         // mixed precision
  std::vector<Eigen::Index> order;  // particle of each row (by strip, then ascending y; one strip: ascending x)
  std::vector<int> strip_of;        // strip of each particle
  GravityStrips strips;
  std::vector<std::size_t> runs;    // the pair loop's runs of rows for one block of rows: (begin, end, x image)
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
