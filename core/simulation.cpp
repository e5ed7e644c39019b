#include "simulation.hpp"

#include "engine.hpp"
#include "initial_conditions.hpp"
#include "restitution.hpp"

namespace ringsim {

namespace {

// Each with_* function turns one runtime choice into a template argument.
template <class Frame, class Gravity, class Restitution>
std::unique_ptr<Simulation> with_friction(Setup s, ParticleState st, Frame f, Gravity g, Restitution r) {
  if (s.friction_law == FrictionLaw::coulomb) {
    const CoulombFriction friction{s.config.friction.k_f, 1.0 / (CoulombFriction::stop_steps * s.dt)};
    return std::make_unique<Engine<Frame, Gravity, Restitution, CoulombFriction>>(std::move(s), std::move(st), f,
                                                                                    std::move(g), r, friction);
  }
  return std::make_unique<Engine<Frame, Gravity, Restitution, NoFriction>>(std::move(s), std::move(st), f, std::move(g),
                                                                           r, NoFriction{});
}

template <class Frame, class Gravity>
std::unique_ptr<Simulation> with_restitution(Setup s, ParticleState st, Frame f, Gravity g) {
  const auto& im = s.config.impacts;
  if (s.restitution == RestitutionLaw::constant) {
    const ConstantRestitution r{s.omega0 * damping_for_restitution(im.eps_n)};
    return with_friction(std::move(s), std::move(st), f, std::move(g), r);
  }
  const BridgesRestitution r{BridgesLaw{im.v_c, im.exponent, im.floor}, s.omega0};
  return with_friction(std::move(s), std::move(st), f, std::move(g), r);
}

template <class Frame>
std::unique_ptr<Simulation> with_gravity(Setup s, ParticleState st, Frame f) {
  if (s.gravity_law == GravityLaw::direct) {
    DirectGravity g{s.config.gravity.r_grav, s.expansion == Expansion::linear,
                    s.gravity_precision == GravityPrecision::mixed, 0.0, {}, {}, {}};
    return with_restitution(std::move(s), std::move(st), f, std::move(g));
  }
  return with_restitution(std::move(s), std::move(st), f, NoGravity{});
}

}  // namespace

std::unique_ptr<Simulation> make_simulation(const SceneConfig& config, const InitialParticles* particles) {
  Setup s = make_setup(config, particles);
  ParticleState st = particles ? particles_from(s, *particles) : place_particles(s);
  if (s.frame == Frame::hill) {
    const HillFrame f{s.omega};
    return with_gravity(std::move(s), std::move(st), f);
  }
  return with_gravity(std::move(s), std::move(st), InertialFrame{});
}

}  // namespace ringsim
