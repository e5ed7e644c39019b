#pragma once
// Checkpoints of the engine: everything a run needs to continue bit for bit (simulation.hpp's Checkpoint) taken
// from the engine and given back to it.
// Member definitions of Engine (engine.hpp, which includes this file after the class).

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine.hpp"

namespace ringsim {

template <class Frame, class Gravity, class Restitution, class Friction>
Checkpoint Engine<Frame, Gravity, Restitution, Friction>::checkpoint() const {
  Checkpoint c;
  c.step = step_;
  c.pos = st_.pos;
  c.vel = st_.vel;
  c.spin = st_.spin;
  for (const auto& p : neighbours_.pairs)
    if (p.active || p.pending || std::isfinite(p.widest_d2)) c.contacts.push_back(p);
  if constexpr (Gravity::enabled) {
    c.gravity_valid = !gravity_stale_;
    c.gravity_t0 = gravity_.t0;
    c.gravity_acc = gravity_.acc0;
    c.gravity_jerk = gravity_.jerk;
  }
  c.impacts = impact_log_;
  c.paper_until = paper_until_;
  c.paper_span = paper_span_;
  c.counters = counters_;
  return c;
}

template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::restore(const Checkpoint& c) {
  const auto n = st_.size();
  auto fits = [n](const Vec3Array& a) { return a.rows() == n; };
  if (!fits(c.pos) || !fits(c.vel) || !fits(c.spin) || c.step < 0)
    throw std::invalid_argument("checkpoint does not fit this scene: it holds " + std::to_string(c.pos.rows()) +
                                " particles, the scene " + std::to_string(n));
  for (const auto& p : c.contacts)
    if (p.i >= p.j || p.j >= n) throw std::invalid_argument("checkpoint holds a contact of unknown particles");
  if (c.paper_span < paper_intervals_min || c.paper_span > paper_intervals_max)
    throw std::invalid_argument("checkpoint paper_span = " + std::to_string(c.paper_span) +
                                " is not allowed: must be " + std::to_string(paper_intervals_min) + " to " +
                                std::to_string(paper_intervals_max));
  if constexpr (Gravity::enabled) {
    if (c.gravity_valid && (!fits(c.gravity_acc) || (gravity_.linear && !fits(c.gravity_jerk))))
      throw std::invalid_argument("checkpoint gravity terms do not fit this scene");
    gravity_stale_ = !c.gravity_valid;
    gravity_.t0 = c.gravity_t0;
    gravity_.acc0 = c.gravity_acc;
    gravity_.jerk = c.gravity_jerk;
  }
  step_ = c.step;
  st_.pos = c.pos;
  st_.vel = c.vel;
  st_.spin = c.spin;
  // The next step rebuilds the list around this history; forces sum over overlapping pairs in
  // (i, j) order whatever the list holds besides, so the run continues bit for bit.
  neighbours_.pairs = c.contacts;
  std::sort(neighbours_.pairs.begin(), neighbours_.pairs.end(), pair_order);
  neighbours_.valid = false;
  impact_log_ = c.impacts;
  paper_until_ = c.paper_until;
  paper_span_ = c.paper_span;
  counters_ = c.counters;
}

}  // namespace ringsim
