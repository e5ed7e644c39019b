#pragma once
// Fast mode's audit (Simulation::set_audit): what an attempt of a fast step kept and the counts it makes. Not part
// of a run's state: a checkpoint holds none of it, and trajectories are the same with the audit on or off.

#include <algorithm>
#include <cstdint>
#include <vector>

#include "box.hpp"
#include "contacts.hpp"
#include "neighbours.hpp"
#include "state.hpp"

namespace ringsim {

struct FastAudit {
  bool on = false;
  std::vector<std::uint8_t> seen;  // per listed pair: counted in this attempt
  std::int64_t found = 0;          // pairs counted in this attempt
  Vec3Array pos;                   // m, every particle at the audited time (the engine fills it)
  ParticleState st;                // every particle at the attempt's end

  void begin_attempt(std::size_t listed_pairs) {
    found = 0;
    if (on) seen.assign(listed_pairs, 0);
  }

  // After the group's RK4 steps, with every particle's position then in `pos`: counts the listed pairs the gap
  // test let go (touch[k] == 0) that overlap, each once per attempt.
  template <class Overlapping>
  void count_let_go(const std::vector<ContactPair>& pairs, const std::vector<std::uint8_t>& touch,
                    Overlapping&& overlapping) {
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (touch[k] || seen[k] || !overlapping(pos, pairs[k])) continue;
      seen[k] = 1;
      ++found;
    }
  }

  // At the attempt's end (every particle at its end position and velocity): the pairs overlapping then that the
  // neighbour list lacks, found afresh on a cell grid (the list's skin rules should make them none).
  void count_unlisted(const Vec3Array& end_pos, const Vec3Array& end_vel, const Eigen::VectorXd& radius,
                      const ShearingBox& box, double t_end, const std::vector<ContactPair>& listed) {
    st.pos = end_pos;
    st.vel = end_vel;  // wrap() shifts velocities too
    st.radius = radius;
    box.wrap(st, t_end);
    for (const auto& p : overlapping_pairs(st, box, t_end))
      if (!std::binary_search(listed.begin(), listed.end(), p, pair_order)) ++found;
  }
};

}  // namespace ringsim
