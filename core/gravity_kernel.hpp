#pragma once
// The gravity pair loop, included by one translation unit per instruction set (gravity_isa_*.cpp) so that a
// portable build still runs AVX2/AVX-512 code where the CPU has it (gravity.cpp picks at run time).
//
// Each pair is summed once, over runs of rows (gravity.hpp's strips), in an inner loop free of branches and of
// writes to i, so it vectorises (#pragma omp simd). The sum over j runs in vector lanes, so the last bits of a
// result depend on the instruction set picked (the same on one machine, run after run).
//
// Real = double, or float for the mixed precision: positions relative to the box centre (|x| ≤ L/2, so
// a separation of 2 m carries ~1e-6 relative rounding at L = 250 m) and the pair terms in single precision,
// twice the vector lanes; the sums are returned in double (relative force error ~1e-6, bounded in
// tests/test_gravity.py).

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "box.hpp"
#include "gravity.hpp"
#include "units.hpp"

// Internal linkage on purpose: each instruction-set unit must keep its own copy (one inline template
// shared by name across the units would be merged by the linker into a single, arbitrary one).
namespace ringsim::gravity_kernel {
namespace {

// Rows between two runs that are evaluated rather than starting a new run: a run's start and end cost the vector
// loop's reductions and remainder, a row outside R_grav only its masked lanes.
constexpr std::size_t merge_gap = 16;
// Consecutive rows of a strip that share one set of runs (the windows are found once per block).
constexpr std::size_t block_rows = 8;

// Real lanes of one vector in the instruction set this unit is compiled for.
template <class Real>
constexpr std::size_t vector_lanes() {
#if defined(__AVX512F__)
  return 64 / sizeof(Real);
#elif defined(__AVX__)
  return 32 / sizeof(Real);
#else
  return 16 / sizeof(Real);
#endif
}
static_assert(vector_lanes<float>() <= GravitySoa<float>::tail_rows, "a padded run stays within the columns");

// Which x image a run's rows are seen through: found per pair (any), or known for the whole run, which spares
// the loop its comparisons in x: none, or j's image at x_j − L (left).
enum class XImage { any, none, left };

// The runs of rows of one strip, [begin, end), within a y window [centre − half_width, centre + half_width]
// (periodic in y), appended to `runs` as (begin, end, x image) triples in ascending order, merged across gaps of
// up to merge_gap rows between runs of one x image: every row in a gap is farther than R_grav from the block, so
// the mask ignores it. `image`: the x image of every row of the strip seen from the block, or any.
template <class Real>
void add_window(const Real* y, std::size_t begin, std::size_t end, double centre, double half_width,
                const ShearingBox& box, XImage image, std::vector<std::size_t>& runs) {
  const auto kind = static_cast<std::size_t>(image);
  auto run = [&](double lo, double hi) {
    const Real* first = std::lower_bound(y + begin, y + end, lo, [](Real v, double bound) { return v < bound; });
    const Real* last = std::upper_bound(first, y + end, hi, [](double bound, Real v) { return bound < v; });
    if (first == last) return;
    const auto b = static_cast<std::size_t>(first - y), e = static_cast<std::size_t>(last - y);
    const std::size_t n = runs.size();
    if (n && runs[n - 1] == kind && b <= runs[n - 2] + merge_gap) {
      runs[n - 2] = e;
    } else {
      runs.insert(runs.end(), {b, e, kind});
    }
  };
  if (2.0 * half_width >= box.L) return run(-box.L, box.L);
  centre -= box.L * std::floor((centre + box.half) / box.L);
  const double lo = centre - half_width, hi = centre + half_width;
  if (lo < -box.half) {
    run(-box.L, hi);
    run(lo + box.L, box.L);
  } else if (hi >= box.half) {
    run(-box.L, hi - box.L);
    run(lo, box.L);
  } else {
    run(lo, hi);
  }
}

// The box and cut-off in the pair loop's precision.
template <class Real>
struct PairConstants {
  Real L, half, shear, sh, rg2, G;
  PairConstants(const ShearingBox& box, double s, double r_grav)
      : L(static_cast<Real>(box.L)), half(static_cast<Real>(box.half)), shear(static_cast<Real>(box.shear_velocity)),
        sh(static_cast<Real>(s)), rg2(static_cast<Real>(r_grav * r_grav)), G(static_cast<Real>(units::G)) {}
};

// The columns a pair loop reads (rows j's state) and adds to (their sums), as local pointers.
template <class Real>
struct Columns {
  const Real *x, *y, *z, *vx, *vy, *vz, *m, *r;
  Real *ax, *ay, *az, *jx, *jy, *jz;
};
template <class Real>
Columns<Real> columns(GravitySoa<Real>& g) {
  return {g.x.data(),  g.y.data(),  g.z.data(),  g.vx.data(), g.vy.data(), g.vz.data(), g.m.data(),
          g.r.data(),  g.ax.data(), g.ay.data(), g.az.data(), g.jx.data(), g.jy.data(), g.jz.data()};
}

// Row i's constants and its sums over the rows of its runs.
template <class Real>
struct RowSum {
  Real xi, yi, zi, vxi, vyi, vzi, mi, ri;
  Real ax = 0, ay = 0, az = 0, jx = 0, jy = 0, jz = 0;
  RowSum(const GravitySoa<Real>& g, std::size_t i)
      : xi(g.x[i]), yi(g.y[i]), zi(g.z[i]), vxi(g.vx[i]), vyi(g.vy[i]), vzi(g.vz[i]), mi(g.m[i]), ri(g.r[i]) {}
};

// Adds the pairs (i, j), j in [begin, end), to row i's sums and to the rows j. Two loops, the geometry of each
// pair (into g's pair buffers) and then the sums: one loop holding all of it keeps more values live than AVX2 has
// registers (measured: 0.84 of the one loop's time on Zen 3), the same operations in the same order either way;
// double on AVX-512 takes the one loop (below).
template <bool WithJerk, XImage Image, class Real>
void sum_run(GravitySoa<Real>& g, const PairConstants<Real>& c, RowSum<Real>& row, std::size_t begin,
             std::size_t end) {
  const Real L = c.L, half = c.half, shear = c.shear, sh = c.sh, rg2 = c.rg2, G = c.G;
  const auto [x, y, z, vx, vy, vz, m, r, ax, ay, az, jx, jy, jz] = columns(g);
  Real* pdx = g.pair_dx.data();
  Real* pdy = g.pair_dy.data();
  Real* pdz = g.pair_dz.data();
  Real* pw = g.pair_w.data();
  Real* pq = g.pair_q.data();
  Real* pn = g.pair_n.data();
  // Mixed precision: the run padded to whole vectors, the extra lanes' weights zero (they add ±0 to every sum),
  // so that no pair goes through the scalar remainder loop (AVX2: up to 7 of a run's pairs, 15 % of the float
  // loop's time). Double keeps its remainder loop, and so its results bit for bit.
  constexpr std::size_t lanes = std::is_same_v<Real, float> ? vector_lanes<Real>() : 1;
  const std::size_t stop = begin + (end - begin + lanes - 1) / lanes * lanes;
#if defined(__AVX512F__)
  // Double on AVX-512, whose 32 vector registers hold a whole pair: one loop, the same operations in the same order
  // as the two below (so the same bits), without the pair buffers' stores and loads: 0.85 of their time at N = 5000
  // (AMD EPYC, Zen 4). Mixed precision, with twice the lanes, stays as fast in two loops. The loop repeats the two
  // loops' lines on purpose: the pair's geometry and sums factored into inline functions shared by both forms gave
  // the same bits but slowed the mixed loops to 1.2-1.3 ns a pair from 1.0.
  if constexpr (std::is_same_v<Real, double>) {
    const Real xi = row.xi, yi = row.yi, zi = row.zi, ri = row.ri;
    const Real vxi = row.vxi, vyi = row.vyi, vzi = row.vzi, mi = row.mi;
    Real sax = row.ax, say = row.ay, saz = row.az, sjx = row.jx, sjy = row.jy, sjz = row.jz;
#pragma omp simd reduction(+ : sax, say, saz, sjx, sjy, sjz)
    for (std::size_t j = begin; j < stop; ++j) {
      Real dx = xi - x[j], dy = yi - y[j];
      const Real dz = zi - z[j];
      Real image_dvy = 0;
      if constexpr (Image == XImage::any) {
        image_dvy = ShearingBox::nearest_image(L, half, sh, dx, dy) * shear;
      } else {
        if constexpr (Image == XImage::left) {
          dx += L;
          dy -= sh;
        }
        ShearingBox::nearest_in_y(L, half, dy);
      }
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real reach = ri + r[j];
      const Real inv = Real(1) / std::max(std::sqrt(r2), reach);
      const Real inv_r3 = inv * inv * inv;
      const Real w = r2 < rg2 ? G * inv_r3 : Real(0);
      const Real wi = -w * m[j], wj = w * mi;
      sax += wi * dx;
      say += wi * dy;
      saz += wi * dz;
      ax[j] += wj * dx;
      ay[j] += wj * dy;
      az[j] += wj * dz;
      if constexpr (WithJerk) {
        const Real q = r2 < reach * reach ? Real(0) : inv * inv;
        Real dvy = vyi - vy[j];
        if constexpr (Image == XImage::any) dvy += image_dvy;
        if constexpr (Image == XImage::left) dvy -= shear;
        const Real dvx = vxi - vx[j], dvz = vzi - vz[j];
        const Real radial = Real(3) * (dx * dvx + dy * dvy + dz * dvz) * q;
        const Real ex = dvx - radial * dx, ey = dvy - radial * dy, ez = dvz - radial * dz;
        sjx += wi * ex;
        sjy += wi * ey;
        sjz += wi * ez;
        jx[j] += wj * ex;
        jy[j] += wj * ey;
        jz[j] += wj * ez;
      }
    }
    row.ax = sax, row.ay = say, row.az = saz, row.jx = sjx, row.jy = sjy, row.jz = sjz;
    return;
  }
#endif
  {
    const Real xi = row.xi, yi = row.yi, zi = row.zi, ri = row.ri;
#pragma omp simd
    for (std::size_t j = begin; j < stop; ++j) {
      Real dx = xi - x[j], dy = yi - y[j];
      const Real dz = zi - z[j];
      if constexpr (Image == XImage::any) {
        pn[j] = ShearingBox::nearest_image(L, half, sh, dx, dy) * shear;  // dvy's image term: n (3/2)ΩL
      } else {
        if constexpr (Image == XImage::left) {  // nearest_image()'s steps with n = −1, so the same bits
          dx += L;
          dy -= sh;
        }
        ShearingBox::nearest_in_y(L, half, dy);
      }
      const Real r2 = dx * dx + dy * dy + dz * dz;
      const Real reach = ri + r[j];
      // Inside the sphere the force goes as R/reach³: the distance is taken as max(r, reach), so one square
      // root and one division serve both cases (and the jerk's 1/r²).
      const Real inv = Real(1) / std::max(std::sqrt(r2), reach);
      const Real inv_r3 = inv * inv * inv;
      pdx[j] = dx;
      pdy[j] = dy;
      pdz[j] = dz;
      pw[j] = r2 < rg2 ? G * inv_r3 : Real(0);
      // eq. (A.5)'s 1/r², zero inside the sphere, where the force is linear in R
      if constexpr (WithJerk) pq[j] = r2 < reach * reach ? Real(0) : inv * inv;
    }
    std::fill(pw + end, pw + stop, Real(0));
  }
  const Real vxi = row.vxi, vyi = row.vyi, vzi = row.vzi, mi = row.mi;
  Real sax = row.ax, say = row.ay, saz = row.az, sjx = row.jx, sjy = row.jy, sjz = row.jz;
#pragma omp simd reduction(+ : sax, say, saz, sjx, sjy, sjz)
  for (std::size_t j = begin; j < stop; ++j) {
    const Real dx = pdx[j], dy = pdy[j], dz = pdz[j], w = pw[j];
    // a_i = −G m_j R_ij/r³, a_j = +G m_i R_ij/r³ (R_ij = R_i − R_j)
    const Real wi = -w * m[j], wj = w * mi;
    sax += wi * dx;
    say += wi * dy;
    saz += wi * dz;
    ax[j] += wj * dx;
    ay[j] += wj * dy;
    az[j] += wj * dz;
    if constexpr (WithJerk) {
      Real dvy = vyi - vy[j];
      if constexpr (Image == XImage::any) dvy += pn[j];
      if constexpr (Image == XImage::left) dvy -= shear;
      const Real dvx = vxi - vx[j], dvz = vzi - vz[j];
      // eq. (A.5): d/dt (R/r³) = (V − 3 (R·V) R / r²)/r³
      const Real radial = Real(3) * (dx * dvx + dy * dvy + dz * dvz) * pq[j];
      const Real ex = dvx - radial * dx, ey = dvy - radial * dy, ez = dvz - radial * dz;
      sjx += wi * ex;
      sjy += wi * ey;
      sjz += wi * ez;
      jx[j] += wj * ex;
      jy[j] += wj * ey;
      jz[j] += wj * ez;
    }
  }
  row.ax = sax, row.ay = say, row.az = saz, row.jx = sjx, row.jy = sjy, row.jz = sjz;
}

// Two rows a and b against the rows [begin, end) above both, in one loop that reads each j's columns and adds to
// its sums once for the two rows (the reference kernels' "2 rows per pass"), and with half the runs' start-up and
// reductions of one row at a time: mixed precision on AVX-512 (strip_pairs). Lanes past `end` (the run padded to
// whole vectors) are masked to zero weight. The pair's geometry repeats sum_run's lines, as its fused double loop
// does, for the reason given there.
template <bool WithJerk, XImage Image, class Real>
void sum_run_pair(GravitySoa<Real>& g, const PairConstants<Real>& c, RowSum<Real>& a, RowSum<Real>& b,
                  std::size_t begin, std::size_t end) {
  static_assert(std::is_same_v<Real, float>, "two rows per pass in mixed precision only");
  const Real L = c.L, half = c.half, shear = c.shear, sh = c.sh, rg2 = c.rg2, G = c.G;
  const Columns<Real> col = columns(g);  // named in full: a lambda cannot capture structured bindings in C++17
  constexpr std::size_t lanes = vector_lanes<Real>();
  const std::size_t stop = begin + (end - begin + lanes - 1) / lanes * lanes;
  const Real xa = a.xi, ya = a.yi, za = a.zi, ra = a.ri, vxa = a.vxi, vya = a.vyi, vza = a.vzi, ma = a.mi;
  const Real xb = b.xi, yb = b.yi, zb = b.zi, rb = b.ri, vxb = b.vxi, vyb = b.vyi, vzb = b.vzi, mb = b.mi;
  Real sax = a.ax, say = a.ay, saz = a.az, sjx = a.jx, sjy = a.jy, sjz = a.jz;
  Real tax = b.ax, tay = b.ay, taz = b.az, tjx = b.jx, tjy = b.jy, tjz = b.jz;
  // One row's pair with j: separation, weight G/r³ (0 beyond R_grav or past the run) and, with the jerk, the
  // bracket of eq. (A.5).
  struct Pair {
    Real dx, dy, dz, w, ex, ey, ez;
  };
  auto pair = [&](std::size_t j, Real xi, Real yi, Real zi, Real ri, Real vxi, Real vyi, Real vzi) {
    Pair p{};
    Real dx = xi - col.x[j], dy = yi - col.y[j];
    const Real dz = zi - col.z[j];
    Real image_dvy = 0;
    if constexpr (Image == XImage::any) {
      image_dvy = ShearingBox::nearest_image(L, half, sh, dx, dy) * shear;
    } else {
      if constexpr (Image == XImage::left) {
        dx += L;
        dy -= sh;
      }
      ShearingBox::nearest_in_y(L, half, dy);
    }
    const Real r2 = dx * dx + dy * dy + dz * dz;
    const Real reach = ri + col.r[j];
    const Real inv = Real(1) / std::max(std::sqrt(r2), reach);
    p.dx = dx, p.dy = dy, p.dz = dz;
    p.w = r2 < rg2 && j < end ? G * inv * inv * inv : Real(0);
    if constexpr (WithJerk) {
      const Real q = r2 < reach * reach ? Real(0) : inv * inv;
      Real dvy = vyi - col.vy[j];
      if constexpr (Image == XImage::any) dvy += image_dvy;
      if constexpr (Image == XImage::left) dvy -= shear;
      const Real dvx = vxi - col.vx[j], dvz = vzi - col.vz[j];
      const Real radial = Real(3) * (dx * dvx + dy * dvy + dz * dvz) * q;
      p.ex = dvx - radial * dx, p.ey = dvy - radial * dy, p.ez = dvz - radial * dz;
    }
    return p;
  };
#pragma omp simd reduction(+ : sax, say, saz, sjx, sjy, sjz, tax, tay, taz, tjx, tjy, tjz)
  for (std::size_t j = begin; j < stop; ++j) {
    const Pair p = pair(j, xa, ya, za, ra, vxa, vya, vza);
    const Pair q = pair(j, xb, yb, zb, rb, vxb, vyb, vzb);
    const Real pi = -p.w * col.m[j], pj = p.w * ma, qi = -q.w * col.m[j], qj = q.w * mb;
    sax += pi * p.dx;
    say += pi * p.dy;
    saz += pi * p.dz;
    tax += qi * q.dx;
    tay += qi * q.dy;
    taz += qi * q.dz;
    col.ax[j] += pj * p.dx + qj * q.dx;
    col.ay[j] += pj * p.dy + qj * q.dy;
    col.az[j] += pj * p.dz + qj * q.dz;
    if constexpr (WithJerk) {
      sjx += pi * p.ex;
      sjy += pi * p.ey;
      sjz += pi * p.ez;
      tjx += qi * q.ex;
      tjy += qi * q.ey;
      tjz += qi * q.ez;
      col.jx[j] += pj * p.ex + qj * q.ex;
      col.jy[j] += pj * p.ey + qj * q.ey;
      col.jz[j] += pj * p.ez + qj * q.ez;
    }
  }
  a.ax = sax, a.ay = say, a.az = saz, a.jx = sjx, a.jy = sjy, a.jz = sjz;
  b.ax = tax, b.ay = tay, b.az = taz, b.jx = tjx, b.jy = tjy, b.jz = tjz;
}

// Row i's sums into its own rows.
template <bool WithJerk, class Real>
void finish_row(GravitySoa<Real>& g, const RowSum<Real>& row, std::size_t i) {
  g.ax[i] += row.ax;
  g.ay[i] += row.ay;
  g.az[i] += row.az;
  if constexpr (WithJerk) {
    g.jx[i] += row.jx;
    g.jy[i] += row.jy;
    g.jz[i] += row.jz;
  }
}

// Calls f with the run's x image as a compile-time constant (std::integral_constant<XImage, ...>).
template <class F>
void with_image(std::size_t image, F&& f) {
  switch (static_cast<XImage>(image)) {
    case XImage::none:
      return f(std::integral_constant<XImage, XImage::none>{});
    case XImage::left:
      return f(std::integral_constant<XImage, XImage::left>{});
    default:
      return f(std::integral_constant<XImage, XImage::any>{});
  }
}

// Sums row i against the rows of runs (add_window's triples, ascending) above i: each pair once, from its lower
// row. Returns the number of pairs examined.
template <bool WithJerk, class Real>
std::int64_t sum_row(GravitySoa<Real>& g, const PairConstants<Real>& c, std::size_t i, const std::vector<std::size_t>& runs) {
  RowSum<Real> row(g, i);
  std::int64_t examined = 0;
  for (std::size_t k = 0; k < runs.size(); k += 3) {
    const std::size_t run_begin = std::max(runs[k], i + 1), run_end = runs[k + 1];
    if (run_begin >= run_end) continue;
    examined += static_cast<std::int64_t>(run_end - run_begin);
    with_image(runs[k + 2],
               [&](auto image) { sum_run<WithJerk, decltype(image)::value>(g, c, row, run_begin, run_end); });
  }
  finish_row<WithJerk>(g, row, i);
  return examined;
}

// Rows i and i + 1 against the rows of runs above them, two rows per pass (sum_run_pair) where both reach, the pair
// (i, i + 1) with row i alone. Returns the number of pairs examined.
template <bool WithJerk, class Real>
std::int64_t sum_row_pair(GravitySoa<Real>& g, const PairConstants<Real>& c, std::size_t i,
                          const std::vector<std::size_t>& runs) {
  RowSum<Real> a(g, i), b(g, i + 1);
  std::int64_t examined = 0;
  for (std::size_t k = 0; k < runs.size(); k += 3) {
    const std::size_t run_begin = std::max(runs[k], i + 2), run_end = runs[k + 1];
    const bool pair_in_run = runs[k] <= i + 1 && i + 1 < runs[k + 1];
    with_image(runs[k + 2], [&](auto image) {
      constexpr XImage seen = decltype(image)::value;
      if (pair_in_run) sum_run<WithJerk, seen>(g, c, a, i + 1, i + 2);  // the pair (i, i + 1), row i's alone
      if (run_begin < run_end) sum_run_pair<WithJerk, seen>(g, c, a, b, run_begin, run_end);
    });
    examined += pair_in_run + (run_begin < run_end ? 2 * static_cast<std::int64_t>(run_end - run_begin) : 0);
  }
  finish_row<WithJerk>(g, a, i);
  finish_row<WithJerk>(g, b, i + 1);
  return examined;
}

// One strip (rows by ascending x): the partners of i within R_grav in x form two runs, those just to the right
// of i and, through the sheared image, those near the right edge when i is near the left one (R_grav < L/2
// keeps the runs apart).
template <bool WithJerk, class Real>
std::int64_t sorted_x_pairs(GravitySoa<Real>& g, const PairConstants<Real>& c, double r_grav) {
  const std::size_t n = g.x.size();
  const Real* x = g.x.data();
  const Real reach_x = static_cast<Real>(r_grav);
  std::int64_t examined = 0;
  std::size_t near_end = 0, image_start = 0;  // first j with x_j > x_i + R_grav, first with x_j ≥ x_i + L − R_grav
  for (std::size_t i = 0; i < n; ++i) {
    near_end = std::max(near_end, i + 1);
    while (near_end < n && x[near_end] - x[i] <= reach_x) ++near_end;
    while (image_start < n && x[image_start] - x[i] < c.L - reach_x) ++image_start;
    // Partners within R_grav of x_i directly (x_j − x_i ≤ R_grav < L/2) or through the image at x_j − L
    // (x_j − x_i ≥ L − R_grav > L/2): each run's x image is known.
    const std::size_t image_begin = std::max(near_end, image_start);
    RowSum<Real> row(g, i);
    sum_run<WithJerk, XImage::none>(g, c, row, i + 1, near_end);
    sum_run<WithJerk, XImage::left>(g, c, row, image_begin, n);
    finish_row<WithJerk>(g, row, i);
    examined += static_cast<std::int64_t>((near_end - i - 1) + (n - image_begin));
  }
  return examined;
}

// Strips of x, each by ascending y. For a block of rows of strip a (x from x0 to x1, y from y0 to y1), the
// partners within R_grav lie, in each strip b ≥ a within R_grav of x1, inside the y window of that distance's
// chord widened by the block's y extent; seen through the sheared x image, the strips at the right edge hold
// those of strips near the left edge (at y − s; narrow strips keep the two sets apart, see gravity.cpp). The
// runs are a superset of the pairs within R_grav (the mask decides).
template <bool WithJerk, class Real>
std::int64_t strip_pairs(GravitySoa<Real>& g, const PairConstants<Real>& c, const GravityStrips& strips,
                         std::vector<std::size_t>& runs, const ShearingBox& box, double s, double r_grav) {
  const Real* x = g.x.data();
  const Real* y = g.y.data();
  const std::size_t count = strips.count();
  const std::size_t* start = strips.start.data();
  const double margin = 1e-9 * box.L;  // m: rounding of strip edges and of the Real copies stays inside the runs
  const double image_room = 1e-6 * box.L;  // m, ≫ a float copy's rounding (3e-8 L)
  auto chord = [&](double distance) { return std::sqrt(std::max(0.0, r_grav * r_grav - distance * distance)); };
  auto edge = [&](std::size_t k) { return -box.half + static_cast<double>(k) * strips.width; };  // strip k's left
  std::int64_t examined = 0;
  for (std::size_t a = 0; a < count; ++a)
    for (std::size_t block = start[a]; block < start[a + 1]; block += block_rows) {
      const std::size_t block_end = std::min(block + block_rows, start[a + 1]);
      const double y0 = y[block], y1 = y[block_end - 1];
      double x0 = x[block], x1 = x[block];
      for (std::size_t i = block; i < block_end; ++i) {
        x0 = std::min<double>(x0, x[i]);
        x1 = std::max<double>(x1, x[i]);
      }
      const double centre = 0.5 * (y0 + y1), widening = 0.5 * (y1 - y0) + margin;
      // A strip whose every row lies within L/2 in x of every row of the block is seen directly (none), one whose
      // every row lies beyond L/2 to the right through the image (left); image_room covers the Real copies' rounding.
      auto direct = [&](std::size_t k) {
        return edge(k + 1) - x0 < box.half - image_room && x1 - edge(k) < box.half - image_room ? XImage::none
                                                                                                : XImage::any;
      };
      auto through_image = [&](std::size_t k) { return edge(k) - x1 > box.half + image_room ? XImage::left : XImage::any; };
      runs.clear();
      std::size_t b = a;
      for (; b < count; ++b) {
        const double distance = b == a ? 0.0 : std::max(0.0, edge(b) - x1 - margin);
        if (distance > r_grav) break;
        add_window(y, b == a ? block : start[b], start[b + 1], centre, chord(distance) + widening, box, direct(b), runs);
      }
      auto image_distance = [&](std::size_t c) { return std::max(0.0, x0 + box.L - edge(c + 1) - margin); };
      std::size_t first_image = count;
      while (first_image > b && image_distance(first_image - 1) <= r_grav) --first_image;
      for (std::size_t c = first_image; c < count; ++c)
        add_window(y, start[c], start[c + 1], centre - s, chord(image_distance(c)) + widening, box, through_image(c),
                   runs);
      std::size_t i = block;
#if defined(__AVX512F__)
      // Mixed precision on AVX-512 two rows at a time: at N = 5000 0.83 of the rows' time one by one (AMD EPYC,
      // docs/performance.md). Not in the one-strip order, where a row's runs are long and the pass paired was
      // slower (1.05x at N = 500), nor on AVX2, whose 16 registers cannot hold two rows' sums and pairs.
      if constexpr (std::is_same_v<Real, float>)
        for (; i + 1 < block_end; i += 2) examined += sum_row_pair<WithJerk>(g, c, i, runs);
#endif
      for (; i < block_end; ++i) examined += sum_row<WithJerk>(g, c, i, runs);
    }
  return examined;
}

template <bool WithJerk, class Real>
std::int64_t pair_sum(GravitySoa<Real>& g, GravityScratch& scratch, const ShearingBox& box, double s, double r_grav) {
  const PairConstants<Real> c(box, s, r_grav);
  if (scratch.strips.count() == 1) return sorted_x_pairs<WithJerk>(g, c, r_grav);
  return strip_pairs<WithJerk>(g, c, scratch.strips, scratch.runs, box, s, r_grav);
}

std::int64_t pair_sums(GravityScratch& g, const ShearingBox& box, double s, double r_grav, bool with_jerk, bool mixed) {
  if (mixed)
    return with_jerk ? pair_sum<true>(g.single, g, box, s, r_grav) : pair_sum<false>(g.single, g, box, s, r_grav);
  return with_jerk ? pair_sum<true>(g.full, g, box, s, r_grav) : pair_sum<false>(g.full, g, box, s, r_grav);
}

}  // namespace
}  // namespace ringsim::gravity_kernel
