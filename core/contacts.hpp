#pragma once
// Impact forces by the force method (eqs. 12-18) over the neighbour list.
//
// Normal force per unit reduced mass: F_n/M = ω0² ξ + 2γ ξ̇, clipped at zero (no attraction).
// Contact history across an RK4 step: the state at the start of a step (or of a piece of it, see
// Engine::step) is the committed one. There a pair that overlaps becomes `active` (one impact
// counted) and keeps the γ fixed at its onset; a pair that no longer overlaps ends its contact.
// In stages 2-4 a pair met overlapping for the first time fixes γ from that stage's normal speed
// (`pending`), so all stages, and the commit at the next piece, use the same γ; with integrator rk4_onset it
// exerts no force in them (`deferred`) and takes γ from its touch when the step's end catches it up.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "box.hpp"
#include "friction.hpp"
#include "neighbours.hpp"
#include "state.hpp"

namespace ringsim {

// commit: the state at a piece start; trial: RK4 stages 2-4; pre_onset: stages of a piece that
// ends at a located touch, where contacts not yet begun exert no force; deferred: stages 2-4 of integrator
// rk4_onset, where a contact not yet begun exerts no force either and its pair waits for the catch-up at the
// step's end (onset.hpp); probe: evaluate only.
enum class Stage { commit, trial, pre_onset, deferred, probe };

// An impact is one approach of two particles. A pair whose contact ends with negative Hill energy (the Jacobi
// integral of its relative motion, Ohtsuki's 1993 capture test, which the paper names as the sticking criterion)
// has not parted: its next contact belongs to the same impact (a small particle chattering on a large one, a
// gravitationally stuck pair), unless its surfaces were more than capture_gap of the smaller radius apart
// meanwhile. That gap is below the neighbour list's skin (half the mean radius), so a pair the list lets go, or a
// run resumed from a checkpoint (whose list is built afresh) forgets, has parted either way.
inline constexpr double capture_gap = 0.5;

// One contact onset: the pair, its normal approach speed and its whole relative speed (at the step boundary that
// counts it), the widest gap between its surfaces since its previous contact ended (+inf: none since the pair was
// listed, or wider than capture_gap of the smaller radius) and whether it begins an impact.
struct ImpactEvent {
  std::uint32_t i, j;
  double speed;           // m s^-1, normal
  double relative_speed;  // m s^-1, |v_i - v_j| (shear flow included)
  double gap;             // m
  bool impact;
};

// The Hill energy per unit reduced mass (m² s^-2) of a pair at relative position r (x radial, z vertical) and
// velocity v in the rotating frame: ½|v|² − (3/2)Ω²x² + ½Ω²z² − G(m_i + m_j)/|r| (Ω = 0: the inertial frame's
// two-body energy).
inline double hill_energy(const Vec3& r, const Vec3& v, double omega, double g_total_mass) {
  const double o2 = omega * omega;
  return 0.5 * v.squaredNorm() - 1.5 * o2 * r.x() * r.x() + 0.5 * o2 * r.z() * r.z() - g_total_mass / r.norm();
}

// A listed pair found overlapping: its place k in the list, its x image n (nearest_image), its nearest-image
// separation dx, dy, dz (m) and d² (m²).
struct Overlap {
  std::uint32_t k;
  float n;
  double dx, dy, dz, d2;
};

struct ContactWork {
  std::int64_t pair_evaluations = 0;
  std::int64_t onsets = 0;
  std::int64_t impacts = 0;  // the onsets that begin an impact (capture_gap)
  double max_overlap = 0.0;  // ξ/(r_i + r_j)
  std::uint32_t max_overlap_i = 0, max_overlap_j = 0;
  double max_onset_speed = 0.0;                     // m s^-1, normal approach speed
  // An onset deeper than two steps of its approach (ξ > 2 v_n dt + 1e-6 (r_i + r_j)): paper mode begins every
  // contact within one step of the touch (the 1e-6 covers a touch from rest, ½ a dt² ~ 1e-7 m under the
  // layer's gravity), so such an onset is what a contact the gap test missed would look like (~ v_n ΔT deep),
  // or particles placed overlapping. The forces of a pair's other contacts can also push it that deep within
  // a step (rarely; in soft aggregates more often), in either mode: ringsim.validation compares the rates.
  double step = 0.0;                                // s, dt
  std::int64_t deep_onsets = 0;
  std::vector<std::size_t>* new_pending = nullptr;  // receives pairs that become pending
  std::vector<ImpactEvent>* log = nullptr;          // receives the onsets
  // Whether a pair whose contact ends at a piece start parts bound (hill_energy < 0): the tide's Ω (0 in the
  // inertial frame) and G (0 without self-gravity, where no pair is bound); `ended` is scratch for those pairs.
  double tide_omega = 0.0;
  double gravity_g = 0.0;
  std::vector<std::uint32_t>* ended = nullptr;
  std::vector<Overlap>* overlaps = nullptr;  // scratch, kept by the caller (none: allocated per call)
  std::vector<double>* committed_d2 = nullptr;  // receives every listed pair's d² (m²) at a piece start
  // At a piece start, receives the pairs (places in the list, ascending) closer than reach + near_gap (m).
  std::vector<std::uint32_t>* near = nullptr;
  double near_gap = 0.0;
  // In stages 2-4: the only pairs that may overlap (such a `near` list, when the caller has bounded how far the
  // stage moved every pair since); none: every listed pair is examined.
  const std::vector<std::uint32_t>* only = nullptr;
};

// Time s ∈ (0, h] at which two spheres on R(s) = R0 + V0 s + A0 s²/2 first touch (|R| = reach),
// or +inf when they do not within h. Bracketed on eight sub-intervals, then bisected.
inline double first_touch(const Vec3& r0, const Vec3& v0, const Vec3& a0, double reach, double h) {
  auto gap = [&](double s) { return (r0 + s * v0 + (0.5 * s * s) * a0).squaredNorm() - reach * reach; };
  constexpr int samples = 8;
  double lo = 0.0;
  for (int k = 1; k <= samples; ++k) {
    double hi = h * k / samples;
    if (gap(hi) > 0.0) {
      lo = hi;
      continue;
    }
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (gap(mid) > 0.0 ? lo : hi) = mid;
    }
    return hi;
  }
  return std::numeric_limits<double>::infinity();
}

// The overlapping pairs of the list (or of its places `only`, ascending), in list order, into the first entries of
// `overlaps` (returns how many); at a piece start (commit) the others end their contacts, and `near` receives the
// pairs closer than reach + near_gap. Branch-free, so that the many listed pairs that do not touch cost no
// mispredicted jumps; one loop per kind of pass (Subset: over `only`; Commit: a piece start).
template <bool Subset, bool Commit>
std::size_t overlaps_of(std::vector<ContactPair>& pairs, const ParticleState& st, const Vec3Array& pos,
                        const ShearingBox& box, double s, std::vector<Overlap>& overlaps, const ContactWork& work) {
  double* d2_out = nullptr;
  std::uint32_t* near = nullptr;
  if constexpr (Commit) {
    if (work.committed_d2) {
      work.committed_d2->resize(pairs.size());
      d2_out = work.committed_d2->data();
    }
    if (work.near) {
      work.near->resize(pairs.size());
      near = work.near->data();
    }
  }
  if constexpr (Commit)
    if (work.ended) work.ended->clear();
  std::size_t found = 0, close = 0;
  const std::size_t count = Subset ? work.only->size() : pairs.size();
  for (std::size_t q = 0; q < count; ++q) {
    std::size_t k = q;
    if constexpr (Subset) k = (*work.only)[q];
    auto& p = pairs[k];
    const auto i = p.i, j = p.j;
    double dx = pos(i, 0) - pos(j, 0), dy = pos(i, 1) - pos(j, 1);
    const double dz = pos(i, 2) - pos(j, 2);
    const double n = ShearingBox::nearest_image(box.L, box.half, s, dx, dy);
    const double reach = st.radius(i) + st.radius(j);
    const double d2 = dx * dx + dy * dy + dz * dz;
    const bool touching = d2 < reach * reach;
    if constexpr (Commit) {
      if (d2_out) d2_out[k] = d2;
      if (p.active && !touching && work.ended) work.ended->push_back(static_cast<std::uint32_t>(k));
      p.active = p.active && touching;
      p.pending = p.pending && touching;
      p.widest_d2 = std::max(p.widest_d2, static_cast<float>(d2));
      if (near) {
        const double limit = reach + work.near_gap;
        near[close] = static_cast<std::uint32_t>(k);
        close += d2 < limit * limit;
      }
    }
    overlaps[found] = {static_cast<std::uint32_t>(k), static_cast<float>(n), dx, dy, dz, d2};
    found += touching;
  }
  if (near) work.near->resize(close);
  return found;
}

// The pass for the stage, its pairs examined added to work.pair_evaluations.
inline std::size_t find_overlaps(std::vector<ContactPair>& pairs, const ParticleState& st, const Vec3Array& pos,
                                 const ShearingBox& box, double s, Stage stage, std::vector<Overlap>& overlaps,
                                 ContactWork& work) {
  if (overlaps.size() < pairs.size()) overlaps.resize(pairs.size());  // never shrunk: no refilling
  const bool subset = stage != Stage::commit && work.only;
  work.pair_evaluations += static_cast<std::int64_t>(subset ? work.only->size() : pairs.size());
  if (stage == Stage::commit) return overlaps_of<false, true>(pairs, st, pos, box, s, overlaps, work);
  if (subset) return overlaps_of<true, false>(pairs, st, pos, box, s, overlaps, work);
  return overlaps_of<false, false>(pairs, st, pos, box, s, overlaps, work);
}

// The friction of one contact (eqs. 16-18): a force `force` (N) along −ct on i and +ct on j, and the torques of
// −force ct at −arm_i c on i and of +force ct at +arm_j c on j, whose axis is c × ct (I = 2/5 m r²). c: unit
// vector from j to i; v: relative velocity (m s^-1); d, reach: centre distance and r_i + r_j (m); w_i, w_j:
// inertial spins (rad s^-1) in rotating-frame axes; fn: normal force (N); reduced: M (kg).
struct ContactFriction {
  bool sliding = false;  // false: no sliding velocity, no force
  double force = 0.0;    // N
  double arm_i = 0.0, arm_j = 0.0;  // m
  Vec3 ct, axis;
};
template <class Friction>
ContactFriction contact_friction(const Friction& friction, const Vec3& c, const Vec3& v, double d, double reach,
                                 double r_i, double r_j, Vec3 w_i, Vec3 w_j, double frame_spin, double fn,
                                 double reduced) {
  // eq. (17): sliding velocity at the contact point, spins taken relative to the frame. The contact point
  // splits the centre distance d in the ratio of the radii (lever arms r d/(r_i + r_j) instead of r): with
  // overlap the arms r_i + r_j exceed d, and the torques would then not balance the moment of the friction
  // forces (an angular-momentum error ~ξ/(r_i + r_j), 1e-3 at ω0/Ω = 400).
  ContactFriction out;
  out.arm_i = r_i * d / reach;
  out.arm_j = r_j * d / reach;
  w_i.z() -= frame_spin;
  w_j.z() -= frame_spin;
  const Vec3 v_coll = v - (out.arm_i * w_i + out.arm_j * w_j).cross(c);
  const Vec3 v_t = v_coll - v_coll.dot(c) * c;
  const double slide = v_t.norm();
  if (!(slide > 0.0)) return out;
  out.sliding = true;
  out.force = friction.force(fn, reduced, slide);
  out.ct = v_t * (1.0 / slide);
  out.axis = c.cross(out.ct);
  return out;
}

// Whether the pair, whose contact ended at this piece start, parts bound (hill_energy < 0).
inline bool parts_bound(const ContactPair& p, const ParticleState& st, const Vec3Array& pos, const Vec3Array& vel,
                        const ShearingBox& box, double s, const ContactWork& work) {
  if (!(work.gravity_g > 0.0)) return false;
  double dx = pos(p.i, 0) - pos(p.j, 0), dy = pos(p.i, 1) - pos(p.j, 1);
  const double n = ShearingBox::nearest_image(box.L, box.half, s, dx, dy);
  const Vec3 r(dx, dy, pos(p.i, 2) - pos(p.j, 2));
  const Vec3 v(vel(p.i, 0) - vel(p.j, 0), vel(p.i, 1) - vel(p.j, 1) + n * box.shear_velocity,
               vel(p.i, 2) - vel(p.j, 2));
  return hill_energy(r, v, work.tide_omega, work.gravity_g * (st.mass(p.i) + st.mass(p.j))) < 0.0;
}

template <class Restitution, class Friction>
void add_contact_forces(std::vector<ContactPair>& pairs, const ParticleState& st, const Vec3Array& pos,
                        const Vec3Array& vel, const Vec3Array& spin, const ShearingBox& box, double s,
                        double frame_spin, double omega0_sq, const Restitution& restitution, const Friction& friction,
                        Stage stage, Vec3Array& acc, Vec3Array& dspin, ContactWork& work) {
  std::vector<Overlap> own;
  std::vector<Overlap>& overlaps = work.overlaps ? *work.overlaps : own;
  const std::size_t found = find_overlaps(pairs, st, pos, box, s, stage, overlaps, work);
  if (stage == Stage::commit && work.ended)
    for (const std::uint32_t k : *work.ended) pairs[k].bound = parts_bound(pairs[k], st, pos, vel, box, s, work);
  for (std::size_t n = 0; n < found; ++n) {
    const Overlap& o = overlaps[n];
    const std::size_t k = o.k;
    auto& p = pairs[k];
    const auto i = p.i, j = p.j;
    const double dx = o.dx, dy = o.dy, dz = o.dz, d2 = o.d2;
    const double dvy = vel(i, 1) - vel(j, 1) + static_cast<double>(o.n) * box.shear_velocity;
    const double reach = st.radius(i) + st.radius(j);
    const double d = std::sqrt(d2), inv_d = 1.0 / d;
    const double xi = reach - d;
    const Vec3 c(dx * inv_d, dy * inv_d, dz * inv_d);  // from j to i
    const Vec3 v(vel(i, 0) - vel(j, 0), dvy, vel(i, 2) - vel(j, 2));
    const double vn = v.dot(c);  // = −ξ̇
    double gamma = p.gamma;
    if (stage == Stage::commit) {
      if (!p.active) {
        if (!p.pending) p.gamma = restitution.gamma_at_onset(-vn);
        // a contact caught up at the last step's end has run for part of it: its speed at the touch is the onset's
        const double approach = p.pending && p.onset_speed > 0.0f ? static_cast<double>(p.onset_speed) : -vn;
        p.active = true;
        ++work.onsets;
        work.max_onset_speed = std::max(work.max_onset_speed, approach);
        if (xi > 2.0 * std::max(approach, std::abs(vn)) * work.step + 1e-6 * reach) ++work.deep_onsets;
        const double widest_gap = std::sqrt(static_cast<double>(p.widest_d2)) - reach;
        const bool near = widest_gap <= capture_gap * std::min(st.radius(i), st.radius(j));
        const double gap = near ? widest_gap : std::numeric_limits<double>::infinity();
        const bool impact = !(p.bound && near);
        work.impacts += impact;
        if (work.log) work.log->push_back({i, j, approach, std::sqrt(v.squaredNorm()), gap, impact});
        p.onset_speed = 0.0f;
        p.widest_d2 = 0.0f;
      }
      p.pending = false;
      gamma = p.gamma;
      if (xi / reach > work.max_overlap) {
        work.max_overlap = xi / reach;
        work.max_overlap_i = i;
        work.max_overlap_j = j;
      }
    } else if (!p.active) {
      if (p.deferred) continue;
      if (!p.pending) {
        if (stage == Stage::pre_onset) continue;
        if (stage == Stage::deferred) {  // its γ comes from its touch
          p.deferred = p.pending = true;
          if (work.new_pending) work.new_pending->push_back(k);
          continue;
        }
        gamma = restitution.gamma_at_onset(-vn);
        if (stage == Stage::trial) {
          p.gamma = gamma;
          p.pending = true;
          if (work.new_pending) work.new_pending->push_back(k);
        }
      }
    }
    const double fn_per_mass = omega0_sq * xi - 2.0 * gamma * vn;
    if (fn_per_mass <= 0.0) continue;
    const double mi = st.mass(i), mj = st.mass(j), inv_total = 1.0 / (mi + mj);
    const double reduced = mi * mj * inv_total;
    const double fn = reduced * fn_per_mass;  // N
    // F/m_i = (F/M) m_j/(m_i + m_j): one division per contact instead of three
    acc.row(i) += (fn_per_mass * mj * inv_total) * c;
    acc.row(j) -= (fn_per_mass * mi * inv_total) * c;
    if constexpr (Friction::spins) {
      const ContactFriction fr = contact_friction(friction, c, v, d, reach, st.radius(i), st.radius(j),
                                                  spin.row(i).transpose(), spin.row(j).transpose(), frame_spin, fn,
                                                  reduced);
      if (fr.sliding) {
        acc.row(i) -= (fr.force / mi) * fr.ct;
        acc.row(j) += (fr.force / mj) * fr.ct;
        dspin.row(i) += (2.5 * fr.force * fr.arm_i / (mi * st.radius(i) * st.radius(i))) * fr.axis;
        dspin.row(j) += (2.5 * fr.force * fr.arm_j / (mj * st.radius(j) * st.radius(j))) * fr.axis;
      }
    }
  }
}

}  // namespace ringsim
