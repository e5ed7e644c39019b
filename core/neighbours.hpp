#pragma once
// Verlet list of contact candidates with per-pair contact history, built from a cell grid.
//
// A pair is listed when its nearest-image gap is below `skin`. The list stays valid while no
// unlisted pair can have closed its gap: the bound is each particle's path length relative to
// the shear flow since the build, plus the shear between two particles near contact.

#include <cstdint>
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
  float onset_speed = 0;  // m s^-1, approach speed at a touch caught up inside the last step (rk4_onset), else 0
};

struct NeighbourList {
  std::vector<ContactPair> pairs;
  double skin = 0.0;         // m
  double reach_max = 0.0;    // m, 2 r_max + skin
  double built_at = 0.0;     // s
  bool valid = false;
  std::vector<double> path;  // m, per particle, path length relative to the shear flow since the build
  double max_path = 0.0;     // m

  void rebuild(const ParticleState& st, const ShearingBox& box, double t);
  // Called after every step with the new state; dt in s, shear_rate = (3/2)Ω (0 inertial).
  void advance(const ParticleState& st, double shear_rate, double dt, double t);
  // Fast mode: each particle's path (m) over the step just taken, measured by the caller.
  void add_paths(const std::vector<double>& increment, double shear_rate, double t);
  // How far (m) two particles may have closed their gap since the build, by time t.
  double closing(double shear_rate, double t) const { return 2.0 * max_path + shear_rate * reach_max * (t - built_at); }
};

}  // namespace ringsim
