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

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <vector>

#include "box.hpp"
#include "state.hpp"

namespace ringsim {

// n values of one quantity, one per row, inside GravitySoa's buffer.
template <class Real>
struct Column {
  Real* values = nullptr;
  std::size_t count = 0;
  Real* data() { return values; }
  const Real* data() const { return values; }
  std::size_t size() const { return count; }
  Real& operator[](std::size_t i) { return values[i]; }
  const Real& operator[](std::size_t i) const { return values[i]; }
};

// Structure-of-arrays copy of the state for the pair loop, its sums and one row's pair terms: scratch, rewritten
// by every refresh (a copy is laid out afresh and holds no values).
//
// Where each column starts within a 4 KiB page is chosen, not left to the allocator: a load whose address
// matches an earlier, still pending store's in its low 12 bits waits for it (4K aliasing), and columns that
// share those bits share L1 sets. With n = 512 doubles, separate vectors lay every column 4 KiB apart and the
// pair loop ran at 13.9 ns a pair against 3.8 at n = 500 (AMD EPYC, AVX2); at n = 500 the columns sat 4016 B
// apart, so ay[j] matched the store of ax[j − 10], 2.5 vector steps back.
template <class Real>
struct GravitySoa {
  Column<Real> x, y, z, vx, vy, vz, m, r, ax, ay, az, jx, jy, jz;
  // One row's pairs, by partner row: separation, G/r³ (0 beyond R_grav), 1/r² of the jerk (0 inside the
  // sphere), and the x image's term of the relative ẏ (runs whose image is found per pair).
  Column<Real> pair_dx, pair_dy, pair_dz, pair_w, pair_q, pair_n;

  // Rows past n in every column, zero (finite), that a run padded to whole vectors reads and adds ±0 to.
  static constexpr std::size_t tail_rows = 16;

  GravitySoa() = default;
  GravitySoa(const GravitySoa& other) { resize(other.x.size()); }
  GravitySoa& operator=(const GravitySoa& other) {
    if (this != &other) resize(other.x.size());
    return *this;
  }
  GravitySoa(GravitySoa&&) noexcept = default;  // the buffer moves with its columns
  GravitySoa& operator=(GravitySoa&&) noexcept = default;

  // Lays out n rows per column (values undefined).
  void resize(std::size_t n) {
    static_assert(std::size(layout) == 20 && spread(8), "GravitySoa's column layout");
    if (n == 0) {
      *this = GravitySoa();
      return;
    }
    constexpr std::size_t page = 4096 / sizeof(Real), line = 64 / sizeof(Real);  // values per page, per line
    // n rounded up to pages, and one for the offset (≤ 55 lines, which leaves ≥ 72 rows past n for the tail)
    const std::size_t room = (n + page - 1) / page * page + page;
    storage_.assign(std::size(layout) * room + page, Real(0));
    const auto misalign = reinterpret_cast<std::uintptr_t>(storage_.data()) / sizeof(Real) % page;
    Real* pages = storage_.data() + (page - misalign) % page;  // the first page boundary in the buffer
    for (std::size_t k = 0; k < std::size(layout); ++k)
      this->*layout[k].column = {pages + k * room + layout[k].line * line, n};
  }

 private:
  // Where each column starts within its page, in 64-byte lines. The sums (read and written in one loop) lie 10-11
  // lines apart, each pair-term column (written in the geometry loop, read in the sums loop) one line above a sum,
  // the state after it: every column a loop reads lies ≥ 8 lines (512 B, 16 AVX2 vector steps) below
  // every other column that loop writes (cyclically), beyond the stores a core keeps pending.
  enum class Use { geometry_input, pair_term, sums_input, sum };  // x y z r; pair_*; m vx vy vz; ax … jz
  struct Placed {
    Column<Real> GravitySoa::*column;
    std::size_t line;
    Use use;
  };
  static constexpr Placed layout[] = {
      {&GravitySoa::ax, 0, Use::sum},  {&GravitySoa::pair_dx, 1, Use::pair_term},
      {&GravitySoa::x, 2, Use::geometry_input}, {&GravitySoa::y, 3, Use::geometry_input},
      {&GravitySoa::ay, 11, Use::sum}, {&GravitySoa::pair_dy, 12, Use::pair_term},
      {&GravitySoa::z, 13, Use::geometry_input}, {&GravitySoa::r, 14, Use::geometry_input},
      {&GravitySoa::az, 21, Use::sum}, {&GravitySoa::pair_dz, 22, Use::pair_term},
      {&GravitySoa::m, 23, Use::sums_input},
      {&GravitySoa::jx, 32, Use::sum}, {&GravitySoa::pair_w, 33, Use::pair_term},
      {&GravitySoa::vx, 34, Use::sums_input},
      {&GravitySoa::jy, 43, Use::sum}, {&GravitySoa::pair_q, 44, Use::pair_term},
      {&GravitySoa::vy, 45, Use::sums_input},
      {&GravitySoa::jz, 53, Use::sum}, {&GravitySoa::pair_n, 54, Use::pair_term},
      {&GravitySoa::vz, 55, Use::sums_input},
  };
  // The layout's promise, checked when compiled: distinct lines, and each read column ≥ min_lines below (mod 64)
  // every other column written by the same loop.
  static constexpr bool spread(std::size_t min_lines) {
    auto geometry_reads = [](Use u) { return u == Use::geometry_input; };
    auto geometry_writes = [](Use u) { return u == Use::pair_term; };
    auto sums_reads = [](Use u) { return u != Use::geometry_input; };
    auto sums_writes = [](Use u) { return u == Use::sum; };
    for (const Placed& a : layout)
      for (const Placed& b : layout) {
        if (a.column == b.column) continue;
        const std::size_t below = (b.line + 64 - a.line) % 64;  // a below b by this many lines
        if (below == 0) return false;
        const bool same_loop =
            (geometry_reads(a.use) && geometry_writes(b.use)) || (sums_reads(a.use) && sums_writes(b.use));
        if (same_loop && below < min_lines) return false;
      }
    return true;
  }
  std::vector<Real> storage_;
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
