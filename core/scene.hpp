#pragma once
// A scene as the user states it (SceneConfig, physical units: parameters.hpp) and as the core runs it
// (Setup: validated, enums resolved, numerical steps and box derived).

#include <cstdint>
#include <string>
#include <vector>

#include "parameters.hpp"

namespace ringsim {

enum class Frame { hill, inertial };
enum class Expansion { constant, linear };
enum class RestitutionLaw { constant, bridges };
enum class SizeLaw { identical, power_law };
enum class Stepping { paper, fast };
enum class GravityPrecision { double_, mixed };
enum class Integrator { rk4, rk4_split, rk4_onset };
enum class GravityLaw { none, direct };
enum class FrictionLaw { none, coulomb };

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
  GravityLaw gravity_law = GravityLaw::direct;
  FrictionLaw friction_law = FrictionLaw::none;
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
