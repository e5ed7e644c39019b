#include "initial_conditions.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "box.hpp"
#include "units.hpp"

namespace ringsim {

namespace {
// Independent streams for radii and for positions/velocities, so that a size draw never shifts
// the positions of another scene with the same seed.
constexpr std::uint64_t placement_stream = 0x9E3779B97F4A7C15ull;
}  // namespace

std::vector<double> draw_radii(const SceneConfig& c) {
  const auto n = static_cast<std::size_t>(c.n_particles);
  if (c.sizes.law == "identical") return std::vector<double>(n, c.sizes.radius);
  Rng rng(static_cast<std::uint64_t>(c.seed));
  const double q = c.sizes.q, lo = c.sizes.r_min, hi = c.sizes.r_max;
  std::vector<double> r(n);
  for (auto& ri : r) {
    const double u = rng.uniform();
    if (std::fabs(q - 1.0) < 1e-12) {
      ri = lo * std::pow(hi / lo, u);
    } else {  // inverse of the CDF of dN/dr ∝ r^-q
      const double e = 1.0 - q;
      ri = std::pow(std::pow(lo, e) + u * (std::pow(hi, e) - std::pow(lo, e)), 1.0 / e);
    }
    ri = std::clamp(ri, lo, hi);
  }
  return r;
}

double box_side(const std::vector<double>& radii, double tau) {
  double area = 0.0;
  for (double r : radii) area += units::pi * r * r;
  return std::sqrt(area / tau);
}

ParticleState place_particles(const Setup& s) {
  const auto n = static_cast<Eigen::Index>(s.radii.size());
  const double L = s.derived.L, half = 0.5 * L;
  ParticleState st;
  st.pos.setZero(n, 3);
  st.vel.setZero(n, 3);
  st.spin.setZero(n, 3);
  st.radius = Eigen::Map<const Eigen::VectorXd>(s.radii.data(), n);
  st.mass = Eigen::Map<const Eigen::VectorXd>(s.masses.data(), n);

  double volume = 0.0;
  for (double r : s.radii) volume += 4.0 / 3.0 * units::pi * r * r * r;
  const double r_max = st.radius.maxCoeff();
  const double layer = std::max({volume / (0.1 * L * L) / 2.0, 2.0 * r_max, s.c_init / s.omega});  // half thickness, m

  // Place the largest particles first (they are the hardest to fit); a 2-D grid of cells at
  // least one largest diameter wide keeps each overlap test local.
  std::vector<Eigen::Index> order(static_cast<std::size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return s.radii[a] > s.radii[b]; });
  const int cells = std::max(1, static_cast<int>(L / (2.0 * r_max)));
  const double cell = L / cells;
  std::vector<std::vector<Eigen::Index>> grid(static_cast<std::size_t>(cells) * cells);
  auto cell_of = [&](double c) { return std::clamp(static_cast<int>((c + half) / cell), 0, cells - 1); };
  const ShearingBox box(L, 0.0);

  Rng rng(static_cast<std::uint64_t>(s.config.seed) ^ placement_stream);
  constexpr int max_tries = 100000;
  for (Eigen::Index i : order) {
    const double ri = s.radii[i];
    bool placed = false;
    for (int attempt = 0; attempt < max_tries && !placed; ++attempt) {
      const double x = rng.uniform(-half, half), y = rng.uniform(-half, half), z = rng.uniform(-layer, layer);
      const int cx = cell_of(x), cy = cell_of(y);
      placed = true;
      for (int ox = -1; ox <= 1 && placed; ++ox)
        for (int oy = -1; oy <= 1 && placed; ++oy) {
          const int gx = (cx + ox + cells) % cells, gy = (cy + oy + cells) % cells;
          for (Eigen::Index j : grid[static_cast<std::size_t>(gx) * cells + gy]) {
            double dx = x - st.pos(j, 0), dy = y - st.pos(j, 1), dz = z - st.pos(j, 2), dvy = 0.0;
            box.nearest(0.0, dx, dy, dvy);
            const double reach = ri + s.radii[j];
            if (dx * dx + dy * dy + dz * dz < reach * reach) {
              placed = false;
              break;
            }
          }
        }
      if (placed) {
        st.pos.row(i) << x, y, z;
        grid[static_cast<std::size_t>(cx) * cells + cy].push_back(i);
      }
    }
    if (!placed) throw std::runtime_error("could not place particle " + std::to_string(i) + " without overlap");
  }
  const double shear = s.frame == Frame::hill ? 1.5 * s.omega : 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) st.vel(i, k) = s.c_init * rng.normal();
    st.vel(i, 1) -= shear * st.pos(i, 0);
  }
  return st;
}

ParticleState particles_from(const Setup& s, const InitialParticles& p) {
  const auto n = static_cast<Eigen::Index>(s.radii.size());
  ParticleState st;
  st.pos = Eigen::Map<const Vec3Array>(p.positions.data(), n, 3);
  st.vel = Eigen::Map<const Vec3Array>(p.velocities.data(), n, 3);
  st.spin = p.spins.empty() ? Vec3Array::Zero(n, 3) : Vec3Array(Eigen::Map<const Vec3Array>(p.spins.data(), n, 3));
  st.radius = Eigen::Map<const Eigen::VectorXd>(s.radii.data(), n);
  st.mass = Eigen::Map<const Eigen::VectorXd>(s.masses.data(), n);
  return st;
}

}  // namespace ringsim
