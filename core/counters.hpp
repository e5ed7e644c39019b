#pragma once
// Work counters of one simulation (what accuracy costs).

#include <cstdint>

namespace ringsim {

struct Counters {
  std::int64_t steps = 0;
  std::int64_t impacts = 0;                    // onsets of pairs that had parted (contacts.hpp: one per approach)
  std::int64_t contacts = 0;                   // contact onsets, re-contacts within an impact included
  std::int64_t contact_pair_evaluations = 0;   // neighbour-list pairs examined, all RK4 stages
  std::int64_t gravity_pair_evaluations = 0;   // pairs examined by the gravity sum
  std::int64_t gravity_refreshes = 0;
  std::int64_t neighbour_rebuilds = 0;           // full rebuilds of the list
  std::int64_t neighbour_refreshes = 0;          // partial ones: the particles that moved most re-queried
  std::int64_t onset_splits = 0;               // steps split at a contact onset
  std::int64_t onset_catch_ups = 0;            // contacts begun inside a step, caught up at its end (rk4_onset)
  double max_overlap = 0.0;                    // max ξ/(r_i + r_j) seen at step boundaries, 1
  std::int64_t max_overlap_i = -1;             // the pair and step of that overlap
  std::int64_t max_overlap_j = -1;
  std::int64_t max_overlap_step = -1;
  double max_onset_speed = 0.0;                // m s^-1, fastest normal approach at a contact onset
  // Fast mode (zero in paper mode but deep_onsets)
  std::int64_t deep_onsets = 0;                // contacts begun deeper than two steps of approach (see ContactWork)
  std::int64_t busy_particle_steps = 0;        // particle-steps sub-stepped by RK4 (paper mode: all, N per step)
  std::int64_t free_particle_steps = 0;        // particles advanced in one exact step over a fast step
  std::int64_t fast_steps = 0;                 // fast steps (one per gravity interval, or shorter pieces)
  std::int64_t fast_redos = 0;                 // fast steps redone with more particles busy (a pair met unforeseen)
  // With the audit on (Simulation::set_audit), pairs the gap test let go that overlapped after an RK4 step of a
  // fast step, or that overlapped at its end outside the neighbour list: in every attempt (a listed pair's overlap
  // left at its end redoes it), and in the attempts kept (contacts missed).
  std::int64_t let_go_touches = 0;
  std::int64_t missed_contacts = 0;
  double wall_seconds = 0.0;                   // s, inside advance()
};

}  // namespace ringsim
