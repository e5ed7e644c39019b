#pragma once
// A scene as the user states it (SceneConfig, physical units) and as the core runs it
// (Setup: validated, enums resolved, numerical steps and box derived).

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "units.hpp"

namespace ringsim {

struct SizeConfig {
  std::string law = "identical";  // "identical" | "power_law" (dN/dr ∝ r^-q, eq. 22)
  double radius = 1.0;            // m, identical particles
  double r_min = 0.5;             // m, power law
  double r_max = 5.0;             // m, power law
  double q = 3.0;                 // power-law index, 1
};

struct GravityConfig {
  bool enabled = true;
  double r_grav = 30.0;              // m, direct-summation cut-off radius (eq. 11)
  double dt_orbits = 0.001;          // ΔT, orbital periods between gravity refreshes
  std::string expansion = "linear";  // "constant" | "linear" (eq. 21, Appendix A)
  std::string precision = "double";  // "double" | "mixed" (pair terms in single precision, see gravity.hpp)
};

struct ImpactConfig {
  double omega0_over_omega = 400.0;   // ω0/Ω, spring frequency of eq. (14)-(15)
  std::string restitution = "bridges";  // "constant" | "bridges" (eq. 19)
  double eps_n = 0.5;                 // constant law: ε_n
  double v_c = 7.7e-5;                // m s^-1, Bridges law scale (0.0077 cm/s)
  double exponent = -0.234;           // Bridges law exponent
  double floor = 0.25;                // Bridges law lower bound of ε_n
};

struct FrictionConfig {
  bool enabled = false;  // integrates particle spins only when on
  double k_f = 0.0;      // friction coefficient of eq. (16)
};

struct SceneConfig {
  double planet_gm = units::saturn_gm;  // m^3 s^-2
  double a_km = 130000.0;               // km, distance of the box from the planet
  std::int64_t n_particles = 500;
  double density = 900.0;               // kg m^-3, internal density
  double tau = 0.25;                    // dynamical optical depth Σπr²/L²
  std::int64_t seed = 0;
  std::optional<double> c_init;         // m s^-1, initial velocity dispersion; default 2 r_max Ω
  std::string frame = "hill";           // "hill" (eqs. 7-9) | "inertial" (no tidal/Coriolis terms)
  double steps_per_impact = 50.0;       // RK4 steps per design impact duration π/ω0
  std::string stepping = "fast";        // "fast" (engine.hpp: free particles in one exact step per ΔT) | "paper"
  std::string integrator = "rk4_onset"; // "rk4_onset": onsets inside a step caught up at its end (onset.hpp) |
                                        // "rk4_split": RK4 steps split at damped contact onsets (Engine::step) | "rk4"
  SizeConfig sizes;
  GravityConfig gravity;
  ImpactConfig impacts;
  FrictionConfig friction;
};

enum class Frame { hill, inertial };
enum class Expansion { constant, linear };
enum class RestitutionLaw { constant, bridges };
enum class SizeLaw { identical, power_law };
enum class Stepping { paper, fast };
enum class GravityPrecision { double_, mixed };
enum class Integrator { rk4, rk4_split, rk4_onset };

// Particles supplied by the caller instead of drawn from the seed (N×3 row-major, SI, rotating frame).
struct InitialParticles {
  std::vector<double> positions;   // m
  std::vector<double> velocities;  // m s^-1
  std::vector<double> radii;       // m
  std::vector<double> spins;       // rad s^-1, inertial spin in rotating-frame axes; empty = zero
};

// Quantities of eqs. (4)-(6), (23)-(24) and the box; all SI.
struct Derived {
  double omega = 0;             // s^-1
  double period = 0;            // s
  double L = 0;                 // m, box side
  double sigma = 0;             // kg m^-2, surface density
  double r_p = 0;               // eq. (4)-(5) for two identical particles of the mean radius
  double r_p_extreme = 0;       // eq. (4)-(5) for the smallest and the largest particle
  double lambda_cr = 0;         // m, Toomre's critical wavelength (24)
  double L_over_lambda_cr = 0;  // 1
  double v_esc = 0;             // m s^-1, mutual escape speed of two mean particles
  double d_clump = 0;           // m, diameter of all particles packed into one sphere (eq. 11)
};

// Everything the engine needs, validated.
struct Setup {
  SceneConfig config;
  Frame frame = Frame::hill;
  Expansion expansion = Expansion::linear;
  RestitutionLaw restitution = RestitutionLaw::bridges;
  SizeLaw size_law = SizeLaw::identical;
  Stepping stepping = Stepping::paper;
  GravityPrecision gravity_precision = GravityPrecision::double_;
  Integrator integrator = Integrator::rk4_onset;
  double omega = 0;         // s^-1
  double period = 0;        // s
  double omega0 = 0;        // s^-1, spring frequency
  double dt = 0;            // s, RK4 step
  std::int64_t steps_per_gravity = 1;  // ΔT / dt (exact by construction)
  std::int64_t steps_per_orbit = 0;    // informative: period / dt rounded
  double c_init = 0;        // m s^-1
  std::vector<double> radii;  // m
  std::vector<double> masses; // kg
  Derived derived;
};

// Validates every parameter and derives the numerics; throws std::invalid_argument naming the
// parameter, its value and the allowed range.
Setup make_setup(const SceneConfig& config, const InitialParticles* particles = nullptr);

// r_p of eq. (4)-(5) for a pair with the given radii (m), density (kg m^-3) at a_km.
double hill_r_p(double planet_gm, double a_km, double r1, double r2, double density);

}  // namespace ringsim
