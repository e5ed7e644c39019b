// A head-on impact of two particles in free space (no tidal terms, no gravity): the contact force realises the
// constant law's epsilon_n, and the spring's overlap and the momentum behave as the closed forms say.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <string>

#include "restitution.hpp"
#include "scene.hpp"
#include "simulation.hpp"

namespace {

struct HeadOn {
  double eps;          // realised post/pre normal speed ratio
  double momentum_x;   // m/s: the velocity sum after (identical masses; zero before)
  double max_overlap;  // largest overlap seen, over the undamped spring's 2v/omega0
};

HeadOn head_on(double eps_target, const std::string& integrator) {
  ringsim::SceneConfig scene;
  scene.n_particles = 2;
  scene.frame = "inertial";
  scene.tau = 1e-4;  // a box of ~250 m: the pair meets no image
  scene.integrator = integrator;
  scene.gravity.law = "none";
  scene.impacts.restitution = "constant";
  scene.impacts.eps_n = eps_target;
  const double v = 1e-3;  // m/s each, a typical ring impact speed
  ringsim::InitialParticles particles{{-1.05, 0, 0, 1.05, 0, 0}, {v, 0, 0, -v, 0, 0}, {1.0, 1.0}, {}};
  auto sim = ringsim::make_simulation(scene, &particles);
  double before = 2 * v, max_overlap = 0;
  for (int k = 0; k < 200000; ++k) {
    sim->advance(1);
    const auto& st = sim->state();
    const double gap = st.pos(1, 0) - st.pos(0, 0) - 2.0;
    max_overlap = std::max(max_overlap, -gap);  // m
    if (max_overlap > 0.0 && gap > 0.01) break;  // touched, then separated: flying apart freely
  }
  const auto& st = sim->state();
  const double undamped = before / sim->setup().omega0;  // m: the peak overlap of an undamped linear spring
  return {(st.vel(1, 0) - st.vel(0, 0)) / before, st.vel(0, 0) + st.vel(1, 0), max_overlap / undamped};
}

// The peak of xi'' + 2 g xi' + xi = 0, xi(0) = 0, xi'(0) = 1 (time in 1/omega0), over the undamped peak 1: the
// closed forms of the under-, critically and overdamped oscillator, maximised on a fine grid of the first 4 units.
double damped_peak(double g) {
  auto xi = [g](double t) {
    if (g < 1.0) {
      const double w = std::sqrt(1.0 - g * g);
      return std::exp(-g * t) * std::sin(w * t) / w;
    }
    if (g == 1.0) return t * std::exp(-t);
    const double s = std::sqrt(g * g - 1.0);
    return (std::exp((-g + s) * t) - std::exp((-g - s) * t)) / (2.0 * s);
  };
  double peak = 0.0;
  for (int k = 1; k <= 400000; ++k) peak = std::max(peak, xi(k * 1e-5));
  return peak;
}

}  // namespace

TEST_CASE("a head-on impact realises the constant law's restitution") {
  for (const char* integrator : {"rk4_onset", "rk4_split"}) {
    for (double eps : {0.9, 0.5, 0.1}) {
      const HeadOn hit = head_on(eps, integrator);
      INFO(std::string(integrator), " eps_n = ", eps, ": realised ", hit.eps, ", peak overlap ", hit.max_overlap);
      // RK4 at 50 steps per impact: measured 4e-5 relative at eps_n = 0.9, less below
      CHECK(hit.eps == doctest::Approx(eps).epsilon(2e-4));
      CHECK(std::abs(hit.momentum_x) < 1e-15);  // equal and opposite forces
      // the compression phase is the damped oscillator's (the dashpot pushes until the peak); steps of
      // (pi/omega0)/50 sample its peak to within 1 - (pi/50)^2/8 = 5e-4
      CHECK(hit.max_overlap == doctest::Approx(damped_peak(ringsim::damping_for_restitution(eps))).epsilon(1e-3));
    }
  }
}

// The Hill energy that decides whether a pair parts bound (one impact, contacts.hpp) is the Jacobi integral of
// Hill's equations for the relative motion: conserved along a free trajectory of them, so it is checked against a
// closed form at three states: at rest at contact it is the pair's potential alone, radially the tide lowers it by
// (3/2)Ω²x², vertically the vertical restoring force raises it by ½Ω²z²; a relative speed adds ½v².
TEST_CASE("hill_energy: the Jacobi integral of a pair's relative motion") {
  using ringsim::Vec3;
  const double omega = 1.5e-4, gm = 6.674e-11 * 7540.0, d = 2.0;  // two 1 m ice spheres at contact
  CHECK(ringsim::hill_energy(Vec3(d, 0, 0), Vec3::Zero(), 0.0, gm) == doctest::Approx(-gm / d).epsilon(1e-15));
  CHECK(ringsim::hill_energy(Vec3(d, 0, 0), Vec3::Zero(), omega, gm) ==
        doctest::Approx(-gm / d - 1.5 * omega * omega * d * d).epsilon(1e-15));
  CHECK(ringsim::hill_energy(Vec3(0, 0, d), Vec3(0, 3e-4, 4e-4), omega, gm) ==
        doctest::Approx(0.5 * 25e-8 + 0.5 * omega * omega * d * d - gm / d).epsilon(1e-15));
  // escape speed at contact: just below it the pair is bound, just above it is not (no tide)
  const double v_esc = std::sqrt(2.0 * gm / d);
  CHECK(ringsim::hill_energy(Vec3(d, 0, 0), Vec3(0.999 * v_esc, 0, 0), 0.0, gm) < 0.0);
  CHECK(ringsim::hill_energy(Vec3(d, 0, 0), Vec3(1.001 * v_esc, 0, 0), 0.0, gm) > 0.0);
}
