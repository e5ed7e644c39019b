#pragma once
// Verlet list of contact candidates with per-pair contact history, built from a cell grid.
//
// A pair is listed when its nearest-image gap is below `skin` at the later of the two times its particles' pairs
// were last found. Since then the pair closed its gap by at most both particles' paths relative to the shear flow
// plus the shear between two particles near contact, i.e. by at most share(i) + share(j). The list holds every pair
// closer than skin − closing(), and a particle whose share grows is re-queried alone (refresh): the cost follows
// each particle's own speed, not the fastest one's.

#include <algorithm>
#include <cstdint>
#include <limits>
#include <vector>

#include "box.hpp"
#include "state.hpp"

namespace ringsim {

// Per-pair contact history: γ is fixed when the contact starts (eq. 19 needs the onset speed).
struct ContactPair {
  std::uint32_t i, j;
  double gamma = 0.0;    // s^-1, damping rate of this contact
  bool active = false;   // overlapping at the last step boundary
  bool pending = false;  // overlap first met inside the current RK4 step; γ already fixed
  bool deferred = false;  // rk4_onset: met inside the current step, no force until caught up at its end
  bool bound = false;     // its last contact ended with negative Hill energy (contacts.hpp: one impact)
  float onset_speed = 0;  // m s^-1, approach speed at a touch caught up inside the last step (rk4_onset), else 0
  // m², the largest squared centre distance seen since the pair's last contact began (+inf: none since it was
  // listed); sampled at step boundaries (fast mode: also at its steps' starts). For counting impacts only.
  float widest_d2 = std::numeric_limits<float>::infinity();
};

// The list's order: by i, then j.
inline bool pair_order(const ContactPair& a, const ContactPair& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; }

// The Verlet rule per particle, for pairs within `reach` (m): each particle's path relative to the shear flow since
// its pairs were last found (m) and when that was (s). Its share of how far a pair of it may have closed by t is its
// path plus half the shear across reach since then (the pair's shear term, since the later of its two finds, is at
// most the mean of its particles' halves); the two largest shares bound every pair.
struct PathShares {
  std::vector<double> path;   // m
  std::vector<double> since;  // s

  void reset(std::size_t n, double t) {
    path.assign(n, 0.0);
    since.assign(n, t);
  }
  void restart(std::size_t i, double t) {
    path[i] = 0.0;
    since[i] = t;
  }
  double share(std::size_t i, double shear_rate, double reach, double t) const {
    return path[i] + 0.5 * shear_rate * reach * (t - since[i]);
  }
  // How far (m) any pair may have closed its gap since its particles' pairs were found.
  double closing(double shear_rate, double reach, double t) const {
    double first = 0.0, second = 0.0;
    for (std::size_t i = 0; i < path.size(); ++i) {
      const double q = share(i, shear_rate, reach, t);
      second = std::max(second, std::min(first, q));
      first = std::max(first, q);
    }
    return first + second;
  }
};

struct NeighbourList {
  std::vector<ContactPair> pairs;  // sorted by (i, j)
  double skin = 0.0;               // m
  double reach_max = 0.0;          // m, 2 r_max + skin
  bool valid = false;
  PathShares moved;                // per particle, since its pairs were found (reach reach_max)

  void rebuild(const ParticleState& st, const ShearingBox& box, double t);
  // Re-finds the pairs of the particles whose share exceeds target/2, so that closing() ≤ target after it (a full
  // rebuild when that is most of them). Returns the number of particles re-queried.
  std::int64_t refresh(const ParticleState& st, const ShearingBox& box, double t, double shear_rate, double target);
  // Called after every step with the new state; dt in s, shear_rate = (3/2)Ω (0 inertial).
  void advance(const ParticleState& st, double shear_rate, double dt);
  // Fast mode: each particle's path (m) over the step just taken, measured by the caller.
  void add_paths(const std::vector<double>& increment);
  // How far (m) any two particles may have closed their gap since their pairs were found.
  double closing(double shear_rate, double t) const { return moved.closing(shear_rate, reach_max, t); }
};

// Every pair of st's particles overlapping at t (nearest images; i < j, sorted by (i, j)): what a neighbour list must
// hold. One pass over a cell grid, as a rebuild with no skin; for audits.
std::vector<ContactPair> overlapping_pairs(const ParticleState& st, const ShearingBox& box, double t);

}  // namespace ringsim
