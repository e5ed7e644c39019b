#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

#include "box.hpp"
#include "initial_conditions.hpp"
#include "validation.hpp"

namespace ringsim {

namespace {

constexpr double pi = units::pi;

double sphere_mass(double r, double density) { return density * 4.0 / 3.0 * pi * r * r * r; }

template <class Enum, std::size_t N>
Enum parse_choice(const std::string& name, const std::string& value, const char* const (&names)[N],
                  const Enum (&values)[N]) {
  std::string allowed = "must be one of";
  for (std::size_t k = 0; k < N; ++k) {
    if (value == names[k]) return values[k];
    allowed += std::string(k ? ", '" : " '") + names[k] + "'";
  }
  refuse(name, "'" + value + "'", allowed);
}

constexpr double max_a_km = 1e7;      // km: Saturn's Hill sphere is ~6e7 km; beyond ~10^7 km the Sun's tide matters
constexpr double min_radius = 1e-3;   // m: below a millimetre the model's ice spheres have no meaning
constexpr double max_grid_bytes = 1 << 30;  // the contact search's cell grid (neighbours.cpp): refused above 1 GiB

// A parameter that the switch `switch_name` = `switch_value` makes inert must keep its default: a value set there
// would be recorded, given its own survey identity and ignored.
template <class T>
void require_inert(const std::string& name, const T& value, const T& fallback, const std::string& switch_name,
                   const std::string& switch_value) {
  if (value == fallback) return;
  refuse(name, show_value(value),
         "has no effect with " + switch_name + " = " + switch_value + ": leave it unset (default " +
             show_value(fallback) + ") or change " + switch_name);
}

void validate_inert(const SceneConfig& c) {
  const SizeConfig sizes;
  if (c.sizes.law == "identical") {
    require_inert("sizes.r_min", c.sizes.r_min, sizes.r_min, "sizes.law", "'identical'");
    require_inert("sizes.r_max", c.sizes.r_max, sizes.r_max, "sizes.law", "'identical'");
    require_inert("sizes.q", c.sizes.q, sizes.q, "sizes.law", "'identical'");
  } else {
    require_inert("sizes.radius", c.sizes.radius, sizes.radius, "sizes.law", "'" + c.sizes.law + "'");
  }
  const ImpactConfig impacts;
  if (c.impacts.restitution == "bridges") {
    require_inert("impacts.eps_n", c.impacts.eps_n, impacts.eps_n, "impacts.restitution", "'bridges'");
  } else {
    const std::string law = "'" + c.impacts.restitution + "'";
    require_inert("impacts.v_c", c.impacts.v_c, impacts.v_c, "impacts.restitution", law);
    require_inert("impacts.exponent", c.impacts.exponent, impacts.exponent, "impacts.restitution", law);
    require_inert("impacts.floor", c.impacts.floor, impacts.floor, "impacts.restitution", law);
  }
  if (!c.friction.enabled)
    require_inert("friction.k_f", c.friction.k_f, FrictionConfig{}.k_f, "friction.enabled", "false");
  if (!c.gravity.enabled) {
    const GravityConfig gravity;  // dt_orbits stays live: the RK4 step divides ΔT with gravity on or off
    require_inert("gravity.r_grav", c.gravity.r_grav, gravity.r_grav, "gravity.enabled", "false");
    require_inert("gravity.expansion", c.gravity.expansion, gravity.expansion, "gravity.enabled", "false");
    require_inert("gravity.precision", c.gravity.precision, gravity.precision, "gravity.enabled", "false");
  }
}

void validate_physics(const SceneConfig& c) {
  require_range("planet_gm", c.planet_gm, 0.0, 1e22, false, true, "m^3 s^-2");
  require_range("a_km", c.a_km, units::saturn_radius_km, max_a_km, false, true,
                "km: outside Saturn's equatorial radius, and where its tide still dominates a local box");
  if (c.n_particles < 2 || c.n_particles > 1000000)
    refuse("n_particles", std::to_string(c.n_particles), "must be an integer with 2 <= n_particles <= 1000000");
  if (c.seed < 0) refuse("seed", std::to_string(c.seed), "must be an integer >= 0");
  require_range("density", c.density, 1.0, 1e5, true, true, "kg m^-3");
  require_range("tau", c.tau, 0.0, 2.0, false, true, "dynamical optical depth; denser layers cannot be placed");
  if (c.c_init) require_range("c_init", *c.c_init, 0.0, 1.0, true, true, "m s^-1");
  require_range("steps_per_impact", c.steps_per_impact, 10.0, 1e5, true, true,
                "RK4 steps per impact duration; fewer than 10 cannot resolve an impact");
  const auto& s = c.sizes;
  if (s.law == "identical") {
    require_range("sizes.radius", s.radius, min_radius, 1e4, true, true, "m");
  } else if (s.law == "power_law") {
    require_range("sizes.r_min", s.r_min, min_radius, 1e4, true, true, "m");
    require_range("sizes.r_max", s.r_max, s.r_min, 1e4, false, true, "m, above sizes.r_min");
    require_range("sizes.q", s.q, -10.0, 10.0, true, true);
  } else {
    refuse("sizes.law", "'" + s.law + "'", "must be one of 'identical', 'power_law'");
  }
  const auto& im = c.impacts;
  require_range("impacts.omega0_over_omega", im.omega0_over_omega, 10.0, 1e6, true, true,
                "an impact must be short against the orbital period");
  if (im.restitution == "constant") {
    require_range("impacts.eps_n", im.eps_n, 0.01, 1.0, true, true);
  } else if (im.restitution == "bridges") {
    require_range("impacts.v_c", im.v_c, 0.0, 1.0, false, true, "m s^-1");
    require_range("impacts.exponent", im.exponent, -5.0, 0.0, true, false);
    require_range("impacts.floor", im.floor, 0.01, 1.0, true, true);
  } else {
    refuse("impacts.restitution", "'" + im.restitution + "'", "must be one of 'constant', 'bridges'");
  }
  require_range("friction.k_f", c.friction.k_f, 0.0, 2.0, true, true);
  require_range("gravity.dt_orbits", c.gravity.dt_orbits, 0.0, 0.05, false, true, "orbital periods");
  validate_inert(c);
}

void validate_particles(const SceneConfig& c, const InitialParticles& p) {
  const auto n = static_cast<std::size_t>(c.n_particles);
  auto need = [&](const char* name, std::size_t got, std::size_t want) {
    if (got != want)
      refuse(name, std::to_string(got) + " numbers",
             "must hold " + std::to_string(want) + " numbers for n_particles = " + std::to_string(n));
  };
  need("radii", p.radii.size(), n);
  need("positions", p.positions.size(), 3 * n);
  need("velocities", p.velocities.size(), 3 * n);
  if (!p.spins.empty()) need("spins", p.spins.size(), 3 * n);
  for (std::size_t i = 0; i < n; ++i)
    require_range("radii[" + std::to_string(i) + "]", p.radii[i], min_radius, 1e4, true, true, "m");
  auto finite = [](const std::vector<double>& v, const char* name) {
    for (std::size_t k = 0; k < v.size(); ++k)
      if (!std::isfinite(v[k])) refuse(std::string(name) + "[" + std::to_string(k / 3) + "]", show(v[k]), "must be finite");
  };
  finite(p.positions, "positions");
  finite(p.velocities, "velocities");
  finite(p.spins, "spins");
}

}  // namespace

double hill_r_p(double planet_gm, double a_km, double r1, double r2, double density) {
  const double planet_mass = planet_gm / units::G;  // kg
  const double m12 = sphere_mass(r1, density) + sphere_mass(r2, density);
  const double r_hill = a_km * units::km * std::cbrt(m12 / (3.0 * planet_mass));  // eq. (5), m
  return (r1 + r2) / r_hill;                                                       // eq. (4)
}

Setup make_setup(const SceneConfig& c, const InitialParticles* particles) {
  validate_physics(c);
  Setup s;
  s.config = c;
  s.frame = parse_choice<Frame>("frame", c.frame, {"hill", "inertial"}, {Frame::hill, Frame::inertial});
  s.expansion = parse_choice<Expansion>("gravity.expansion", c.gravity.expansion, {"constant", "linear"},
                                        {Expansion::constant, Expansion::linear});
  s.stepping = parse_choice<Stepping>("stepping", c.stepping, {"paper", "fast"}, {Stepping::paper, Stepping::fast});
  s.integrator = parse_choice<Integrator>("integrator", c.integrator, {"rk4_split", "rk4_onset", "rk4"},
                                          {Integrator::rk4_split, Integrator::rk4_onset, Integrator::rk4});
  s.gravity_precision = parse_choice<GravityPrecision>("gravity.precision", c.gravity.precision, {"double", "mixed"},
                                                       {GravityPrecision::double_, GravityPrecision::mixed});
  s.restitution = c.impacts.restitution == "constant" ? RestitutionLaw::constant : RestitutionLaw::bridges;
  s.size_law = c.sizes.law == "identical" ? SizeLaw::identical : SizeLaw::power_law;

  s.omega = std::sqrt(c.planet_gm / std::pow(c.a_km * units::km, 3));
  s.period = 2.0 * pi / s.omega;
  s.omega0 = c.impacts.omega0_over_omega * s.omega;
  // The step divides ΔT exactly (gravity refreshes fall on step boundaries) and is the same
  // whether gravity is on or off, so switching gravity off changes nothing else.
  const double dt_max = pi / s.omega0 / c.steps_per_impact;
  const double gravity_interval = c.gravity.dt_orbits * s.period;
  s.steps_per_gravity = static_cast<std::int64_t>(std::ceil(gravity_interval / dt_max * (1.0 - 1e-12)));
  s.dt = gravity_interval / static_cast<double>(s.steps_per_gravity);
  s.steps_per_orbit = static_cast<std::int64_t>(std::llround(s.period / s.dt));

  if (particles) {
    validate_particles(c, *particles);
    s.radii = particles->radii;
  } else {
    s.radii = draw_radii(c);
  }
  s.masses.resize(s.radii.size());
  std::transform(s.radii.begin(), s.radii.end(), s.masses.begin(), [&](double r) { return sphere_mass(r, c.density); });
  const double r_max = *std::max_element(s.radii.begin(), s.radii.end());
  const double r_min = *std::min_element(s.radii.begin(), s.radii.end());
  s.c_init = c.c_init.value_or(2.0 * r_max * s.omega);

  Derived& d = s.derived;
  const double n = static_cast<double>(s.radii.size());
  d.omega = s.omega;
  d.period = s.period;
  d.L = box_side(s.radii, c.tau);
  if (d.L <= 8.0 * r_max)
    refuse("tau", show(c.tau),
           "gives a box side L = " + show(d.L) + " m, which must exceed 8 r_max = " + show(8 * r_max) +
               " m so that each contact sees one image");
  // The contact search bins the box in cells of side 2 r_max (neighbours.cpp): a sparse layer in a huge box would
  // need more memory than any machine has, so it is refused here, before the engine allocates.
  const double cells_per_row = std::floor(d.L / (2.0 * r_max));
  const double grid_bytes = cells_per_row * cells_per_row * static_cast<double>(sizeof(int));
  if (grid_bytes > max_grid_bytes)
    refuse("tau", show(c.tau),
           "gives a box side L = " + show(d.L) + " m, whose contact grid of " + show(cells_per_row) + "^2 cells of 2 r_max = " +
               show(2 * r_max) + " m would need " + show(grid_bytes / (1 << 20)) + " MiB (at most " +
               show(max_grid_bytes / (1 << 20)) + " MiB): raise tau or n_particles");
  d.sigma = std::accumulate(s.masses.begin(), s.masses.end(), 0.0) / (d.L * d.L);
  const double r_mean = std::accumulate(s.radii.begin(), s.radii.end(), 0.0) / n;
  d.r_p = hill_r_p(c.planet_gm, c.a_km, r_mean, r_mean, c.density);
  d.r_p_extreme = hill_r_p(c.planet_gm, c.a_km, r_min, r_max, c.density);
  d.lambda_cr = 4.0 * pi * pi * units::G * d.sigma / (s.omega * s.omega);  // eq. (24), κ = Ω
  d.L_over_lambda_cr = d.L / d.lambda_cr;
  d.v_esc = std::sqrt(2.0 * units::G * sphere_mass(r_mean, c.density) / r_mean);  // mutual, two mean spheres
  double volume = 0.0;
  for (double r : s.radii) volume += r * r * r;
  d.d_clump = 2.0 * std::cbrt(volume / 0.6);  // all particles packed at filling factor 0.6

  const std::pair<const char*, double> finite_derived[] = {
      {"r_p", d.r_p}, {"r_p_extreme", d.r_p_extreme}, {"lambda_cr", d.lambda_cr}, {"v_esc", d.v_esc}, {"dt", s.dt}};
  for (const auto& [what, value] : finite_derived)
    if (!(std::isfinite(value) && value > 0))
      refuse("a_km, density, sizes",
             show(c.a_km) + " km, " + show(c.density) + " kg m^-3, radii " + show(r_min) + "-" + show(r_max) + " m",
             std::string("give ") + what + " = " + show(value) + ", which must be finite and > 0");
  if (c.gravity.enabled) {
    const double hi = std::min(0.5 * d.L, d.L - d.d_clump);
    if (!(c.gravity.r_grav > d.d_clump && c.gravity.r_grav < hi))
      refuse("gravity.r_grav", show(c.gravity.r_grav) + " m",
             "eq. (11) requires D_clump = " + show(d.d_clump) + " m < r_grav < min(L/2, L - D_clump) = " + show(hi) +
                 " m (L = " + show(d.L) + " m)");
  }
  if (particles) {
    const double half = 0.5 * d.L;
    const auto& p = particles->positions;
    for (std::size_t i = 0; i < s.radii.size(); ++i)
      for (int k = 0; k < 2; ++k)
        if (p[3 * i + k] < -half || p[3 * i + k] >= half)
          refuse("positions[" + std::to_string(i) + "]", show(p[3 * i + k]) + " m",
                 std::string(k ? "y" : "x") + " must lie in [-L/2, L/2) = [" + show(-half) + ", " + show(half) + ")");
    const ShearingBox box(d.L, 0.0);
    for (std::size_t i = 0; i < s.radii.size(); ++i)
      for (std::size_t j = i + 1; j < s.radii.size(); ++j) {
        double dx = p[3 * i] - p[3 * j], dy = p[3 * i + 1] - p[3 * j + 1], dz = p[3 * i + 2] - p[3 * j + 2], dvy = 0;
        box.nearest(0.0, dx, dy, dvy);
        const double reach = s.radii[i] + s.radii[j];
        if (dx * dx + dy * dy + dz * dz < reach * reach)
          refuse("positions", "particles " + std::to_string(i) + " and " + std::to_string(j),
                 "initial particles must not overlap (centre distance " + show(std::sqrt(dx * dx + dy * dy + dz * dz)) +
                     " m < r_i + r_j = " + show(reach) + " m)");
      }
  }
  return s;
}

}  // namespace ringsim
