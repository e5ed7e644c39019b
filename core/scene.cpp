#include "scene.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <type_traits>
#include <utility>

#include "box.hpp"
#include "initial_conditions.hpp"
#include "validation.hpp"

namespace ringsim {

namespace {

constexpr double pi = units::pi;

double sphere_mass(double r, double density) { return density * 4.0 / 3.0 * pi * r * r * r; }

// A validated choice's enum (the table in parameters.hpp says which values are allowed).
template <class Enum, std::size_t N>
Enum to_enum(const std::string& value, const std::pair<const char*, Enum> (&names)[N]) {
  for (const auto& [name, e] : names)
    if (value == name) return e;
  throw std::logic_error("choice '" + value + "' has no enum value");
}

constexpr double max_grid_bytes = 1 << 30;  // the contact search's cell grid (neighbours.cpp): refused above 1 GiB

// A refusal's note: the unit and the table's doc, which says what the parameter is and why its bounds are there.
std::string note(const ParameterSpec& p) {
  const std::string unit = p.unit == std::string("1") ? "" : p.unit;
  return unit.empty() ? p.doc : unit + "; " + p.doc;
}

// The table's allowed values (parameters.hpp), checked on one parameter's value.
void check_allowed(const ParameterSpec& p, double v) {
  require_range(p.name, v, p.allowed.lo, p.allowed.hi, p.allowed.lo_closed, p.allowed.hi_closed, note(p));
}
void check_allowed(const ParameterSpec& p, std::int64_t v) {
  const auto value = static_cast<double>(v);
  if (value < p.allowed.lo || value > p.allowed.hi)
    refuse(p.name, std::to_string(v),
           "must be an integer with " + show(p.allowed.lo) + " <= " + p.name + " <= " + show(p.allowed.hi) + " (" +
               note(p) + ")");
}
void check_allowed(const ParameterSpec& p, const std::optional<double>& v) {
  if (v) check_allowed(p, *v);
}
void check_allowed(const ParameterSpec& p, const std::string& v) {
  const auto values = choice_list(p.allowed);
  if (std::find(values.begin(), values.end(), v) != values.end()) return;
  std::string allowed = "must be one of";
  for (std::size_t k = 0; k < values.size(); ++k) allowed += std::string(k ? ", '" : " '") + values[k] + "'";
  refuse(p.name, "'" + v + "'", allowed);
}

// Every parameter within its allowed values where it is live, and at its default where its switch makes it inert.
// The switches are checked first: whether a parameter is live depends on them.
void validate_table(const SceneConfig& c) {
  const SceneConfig defaults;
  std::map<std::string, std::string> choice_values;  // every choice by dotted name: the switches' values
  visit_parameters(
      [&](const ParameterSpec& p, const auto& v) {
        if constexpr (std::is_same_v<std::decay_t<decltype(v)>, std::string>) {
          check_allowed(p, v);
          choice_values[p.name] = v;
        }
      },
      c);
  visit_parameters(
      [&](const ParameterSpec& p, const auto& v, const auto& fallback) {
        const std::string switch_name = p.live.switch_name;
        if (switch_name.empty()) return check_allowed(p, v);
        const std::string& on = choice_values.at(switch_name);
        if (on == p.live.value) return check_allowed(p, v);
        if (!(v == fallback))
          refuse(p.name, show_value(v),
                 "has no effect with " + switch_name + " = '" + on + "': leave it unset (default " +
                     show_value(fallback) + ") or set " + switch_name + " = '" + p.live.value + "'");
      },
      c, defaults);
}

void validate_physics(const SceneConfig& c) {
  validate_table(c);
  const auto& s = c.sizes;
  if (s.law == "power_law" && !(s.r_max > s.r_min))
    refuse("sizes.r_max", show(s.r_max) + " m", "must exceed sizes.r_min = " + show(s.r_min) + " m");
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
    require_range("radii[" + std::to_string(i) + "]", p.radii[i], min_radius, max_radius, true, true, "m");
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
  s.frame = to_enum<Frame>(c.frame, {{"hill", Frame::hill}, {"inertial", Frame::inertial}});
  s.expansion = to_enum<Expansion>(c.gravity.expansion, {{"constant", Expansion::constant}, {"linear", Expansion::linear}});
  s.stepping = to_enum<Stepping>(c.stepping, {{"paper", Stepping::paper}, {"fast", Stepping::fast}});
  s.integrator = to_enum<Integrator>(
      c.integrator, {{"rk4_split", Integrator::rk4_split}, {"rk4_onset", Integrator::rk4_onset}, {"rk4", Integrator::rk4}});
  s.gravity_precision = to_enum<GravityPrecision>(
      c.gravity.precision, {{"double", GravityPrecision::double_}, {"mixed", GravityPrecision::mixed}});
  s.restitution = to_enum<RestitutionLaw>(c.impacts.restitution,
                                          {{"constant", RestitutionLaw::constant}, {"bridges", RestitutionLaw::bridges}});
  s.size_law = to_enum<SizeLaw>(c.sizes.law, {{"identical", SizeLaw::identical}, {"power_law", SizeLaw::power_law}});
  s.gravity_law = to_enum<GravityLaw>(c.gravity.law, {{"direct", GravityLaw::direct}, {"none", GravityLaw::none}});
  s.friction_law = to_enum<FrictionLaw>(c.friction.law, {{"coulomb", FrictionLaw::coulomb}, {"none", FrictionLaw::none}});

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
  if (s.gravity_law == GravityLaw::direct) {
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
