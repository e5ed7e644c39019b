#pragma once
// The runtime face of a simulation: one scene, one state, advanced in RK4 steps. The factory
// picks the compile-time instantiation of the engine for the scene's effects.

#include <cstdint>
#include <memory>
#include <vector>

#include "contacts.hpp"
#include "counters.hpp"
#include "scene.hpp"
#include "state.hpp"

namespace ringsim {

// Everything a run needs to continue bit for bit: the particles, the contact history, the gravity
// expansion in use and the counters. (Random numbers are only drawn for the initial conditions.)
struct Checkpoint {
  std::int64_t step = 0;
  Vec3Array pos, vel, spin;
  std::vector<ContactPair> contacts;  // pairs with history: active, pending or touched since listed
  bool gravity_valid = false;         // false: refresh at the next step
  double gravity_t0 = 0.0;            // s
  Vec3Array gravity_acc, gravity_jerk;
  std::vector<ImpactEvent> impacts;   // onsets not yet drained
  std::int64_t paper_until = -1;      // fast mode: steps before this one are paper mode's (an aggregate holds most)
  static constexpr std::int64_t shortest_paper_span = 8;  // gravity intervals
  std::int64_t paper_span = shortest_paper_span;          // fast mode: gravity intervals of the next such span
  Counters counters;
};

// Which terms probe_acceleration() includes.
struct ForceTerms {
  bool frame = true;
  bool gravity = true;  // evaluated afresh at the current state, not from the expansion
  bool contacts = true;
};

class Simulation {
 public:
  virtual ~Simulation() = default;
  // Advances by `steps` RK4 steps; throws std::runtime_error, naming time and particle, if
  // the state stops being finite.
  virtual void advance(std::int64_t steps) = 0;
  virtual const ParticleState& state() const = 0;
  virtual const Setup& setup() const = 0;
  virtual const Counters& counters() const = 0;
  virtual std::int64_t step_index() const = 0;
  double time() const { return static_cast<double>(step_index()) * setup().dt; }  // s
  // Energy integral (A.1), J: kinetic in the rotating frame, tidal and vertical potential,
  // pair potential within R_grav. Constant without impacts, boundary crossings or pairs
  // crossing R_grav (exactly so only with ΔT → 0).
  virtual double energy() const = 0;
  // Acceleration (m s^-2) and spin derivative (rad s^-2) at the current state, history untouched.
  virtual void probe_acceleration(ForceTerms terms, Vec3Array& acc, Vec3Array& dspin) = 0;
  // Replaces positions, velocities and spins (N×3, SI) at the current time; particles outside the
  // box are replaced by their images. Contact history restarts and gravity is refreshed at once.
  virtual void set_state(const Vec3Array& pos, const Vec3Array& vel, const Vec3Array& spin) = 0;
  virtual Checkpoint checkpoint() const = 0;
  // Continues from a checkpoint of a simulation of the same scene; throws std::invalid_argument
  // when its shapes do not fit.
  virtual void restore(const Checkpoint& c) = 0;
  // The contact onsets since the last call (pair, normal speed), oldest first.
  virtual std::vector<ImpactEvent> drain_impacts() = 0;
  // Gravity acceleration (m s^-2) and jerk (m s^-3) at the current state (zero without gravity); returns the
  // pairs the sum examined (not counted in counters(): a probe, not a step).
  virtual std::int64_t gravity_field(Vec3Array& acc, Vec3Array& jerk) = 0;
  // Fast mode's audit, off unless asked (about twice fast mode's time): after every RK4 step of a fast step, the
  // listed pairs the gap test let go are checked at the free particles' exact positions, and at each attempt's end
  // every overlapping pair of particles (a cell grid) against the neighbour list (Counters::let_go_touches, once
  // per pair and attempt; missed_contacts: those of the attempts kept, i.e. contacts fast mode missed). Not part of
  // the state: a restored run is audited as its caller says; trajectories are the same either way.
  virtual void set_audit(bool on) = 0;
  virtual bool audit() const = 0;
};

std::unique_ptr<Simulation> make_simulation(const SceneConfig& config, const InitialParticles* particles = nullptr);

}  // namespace ringsim
