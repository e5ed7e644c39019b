#pragma once
// Paper mode's RK4 and its contact-onset variants (integrator rk4, rk4_split, rk4_onset): the right-hand side,
// one step of dt, steps split at damped onsets, onsets caught up at a step's end (onset.hpp) and the prediction of
// first touches. Fast mode sub-steps its busy group with the same functions.
// Member definitions of Engine (engine.hpp, which includes this file after the class).

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine.hpp"

namespace ringsim {

// Right-hand side at (p, v, w, t) of the target's particles: acceleration into acc, spin derivative into dw_.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::evaluate(const Vec3Array& p, const Vec3Array& v, const Vec3Array& w,
                                                             double t, Stage stage, Vec3Array& acc) {
  acc.setZero(p.rows(), 3);
  frame_.add_acceleration(p, v, acc);
  if constexpr (Gravity::enabled) {
    acc += *target_.acc0;
    if (gravity_.linear) acc += (t - gravity_.t0) * *target_.jerk;
  }
  if constexpr (Friction::spins) {
    dw_.setZero(p.rows(), 3);
    frame_.add_spin_rotation(w, dw_);
  }
  ContactWork work;
  work.new_pending = &new_pending_;
  work.log = &impact_log_;
  work.step = setup_.dt;
  work.overlaps = &overlaps_;
  work.committed_d2 = &committed_d2_;
  work.ended = &ended_contacts_;
  work.tide_omega = Frame::rotating ? setup_.omega : 0.0;
  work.gravity_g = Gravity::enabled ? units::G : 0.0;
  near_subset(p, t, stage, work);
  add_contact_forces(*target_.pairs, *target_.st, p, v, w, box_, box_.offset(t), frame_.frame_spin(), omega0_sq_,
                     restitution_, friction_, stage, acc, dw_, work);
  counters_.contact_pair_evaluations += work.pair_evaluations;
  counters_.contacts += work.onsets;
  counters_.impacts += work.impacts;
  counters_.deep_onsets += work.deep_onsets;
  if (work.max_overlap > counters_.max_overlap) {
    counters_.max_overlap = work.max_overlap;
    counters_.max_overlap_i = target_.global(work.max_overlap_i);
    counters_.max_overlap_j = target_.global(work.max_overlap_j);
    counters_.max_overlap_step = step_ + substep_;
  }
  counters_.max_onset_speed = std::max(counters_.max_onset_speed, work.max_onset_speed);
}

// The pairs a stage may find overlapping. At a piece start every listed pair is examined and those closer than
// reach + g kept, g = near_margin times what the fastest particle and the shear close within a step. A stage
// at t moved each row from the piece start by Δp = u − shear x Δt ŷ (u its displacement relative to the shear
// flow), so a pair's separation by at most |u_i| + |u_j| + shear Δt d: a pair at d ≥ reach + g cannot overlap
// while 2 u_max + shear Δt (2 r_max + g) < g, and the stage then examines the kept pairs alone (else all). The
// same pairs overlap either way, in the same order: the forces are bit for bit the same. Measured on the
// standard layer, paper mode: at 130 000 km a third of the pair evaluations; at 145 000 km, aggregated, the
// subset held 86 % of the listed pairs (most neighbours lie within millimetres) and cost more than it saved.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::near_subset(const Vec3Array& p, double t, Stage stage,
                                                                ContactWork& work) {
  const ParticleState& st = *target_.st;
  const double shear = frame_.shear_rate(), reach_max = inner_reach_ - inner_skin_;
  if (stage == Stage::commit) {
    near_time_ = t;
    near_gap_ = near_margin * (2.0 * fastest_drift(st, shear) + shear * reach_max) * setup_.dt;
    work.near = &near_pairs_;
    work.near_gap = near_gap_;
    return;
  }
  // where most listed pairs are near (aggregates), the subset would not pay for the check
  if (stage == Stage::probe || 4 * near_pairs_.size() > 3 * target_.pairs->size()) return;
  const double dt = t - near_time_;
  double u2 = 0.0;  // m²
  for (Eigen::Index k = 0; k < st.size(); ++k) {
    const double ux = p(k, 0) - st.pos(k, 0), uy = p(k, 1) - st.pos(k, 1) + shear * st.pos(k, 0) * dt,
                 uz = p(k, 2) - st.pos(k, 2);
    u2 = std::max(u2, ux * ux + uy * uy + uz * uz);
  }
  if (2.0 * std::sqrt(u2) + shear * dt * (reach_max + near_gap_) <= (1.0 - 1e-6) * near_gap_) work.only = &near_pairs_;
}

// One step of dt. A contact that starts inside a step turns its damping force on at once
// (βξ̇ jumps from 0 to 2γMv_n), and RK4 across that jump misses up to ~5e-3 of ε_n at 50 steps
// per impact (integrator rk4). rk4_onset takes the step without the new contact and then adds what it did
// from its touch (onset.hpp); rk4_split splits the step at the earliest touch found: a first
// piece ends just past the touch with the new contact still without force, and the rest of the
// step starts with the contact committed at ξ ≈ 0, its force resolved by every stage.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::step() {
  const double h = setup_.dt;
  double t = time();
  if constexpr (Gravity::enabled)
    if (gravity_stale_ || step_ % setup_.steps_per_gravity == 0) {
      check_finite();  // before one bad particle spreads NaN to all through the pair sum
      refresh_gravity(t);
    }
  ensure_neighbours();
  target_ = whole_target();
  split_step(t, h);
  ++step_;
  ++counters_.steps;
  counters_.busy_particle_steps += st_.size();
  box_.wrap(st_, time());
  // Half the skin is kept in reserve for the velocity change within a step.
  neighbours_.advance(st_, frame_.shear_rate(), h);
  if (neighbours_.closing(frame_.shear_rate(), time()) > 0.5 * neighbours_.skin)
    refresh_neighbours(0.25 * neighbours_.skin);
}

// One RK4 step of the target from t over h, split at damped contact onsets (integrator rk4_split), with the
// onsets caught up at its end (rk4_onset, onset.hpp), or taken whole (rk4).
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::split_step(double t, double h) {
  if (setup_.integrator == Integrator::rk4_onset) {
    rk4(t, h, Stage::deferred, false);
    return;
  }
  const int max_splits = setup_.integrator == Integrator::rk4_split ? max_onset_splits : 0;
  double left = h;
  for (int split = 0;; ++split) {
    const double onset = rk4(t, left, Stage::trial, split < max_splits);
    if (!(onset < left)) break;
    const double piece = std::min(onset + onset_margin * h, left);
    rk4(t, piece, Stage::pre_onset, false, true);  // the state at t is the one rk4 just evaluated
    t += piece;
    left -= piece;
    ++counters_.onset_splits;
    if (left <= 0.0) break;
  }
}

// RK4 over [t, t + h] with `stage` for stages 2-4. With `locate`, a damped contact predicted
// from the pairs' motion at t, or first met in the trial stages, makes it return the time (from
// t) of the earliest such touch and leave the state as it was; otherwise the state is advanced
// and it returns +inf. `reuse_first`: the state has not changed since the last call evaluated
// it, so its first stage (acc1_, dw1_) is taken as it is.
template <class Frame, class Gravity, class Restitution, class Friction>
double Engine<Frame, Gravity, Restitution, Friction>::rk4(double t, double h, Stage stage, bool locate,
                                                          bool reuse_first) {
  ParticleState& st = *target_.st;
  new_pending_.clear();
  if (!reuse_first) {
    evaluate(st.pos, st.vel, st.spin, t, Stage::commit, acc1_);
    if constexpr (Friction::spins) dw1_ = dw_;
  }
  if (locate) {
    const double predicted = predicted_onset(t, h);
    if (predicted < h) return predicted;  // three stages saved on the way to the split
  }
  sum_v_ = st.vel;
  sum_a_ = acc1_;
  ps_ = st.pos + (0.5 * h) * st.vel;
  vs_ = st.vel + (0.5 * h) * acc1_;
  if constexpr (Friction::spins) {
    sum_w_ = dw1_;
    ws_ = st.spin + (0.5 * h) * dw1_;
  }

  evaluate(ps_, vs_, ws_, t + 0.5 * h, stage, acc_);
  sum_v_ += 2.0 * vs_;
  sum_a_ += 2.0 * acc_;
  ps_ = st.pos + (0.5 * h) * vs_;
  vs_ = st.vel + (0.5 * h) * acc_;
  if constexpr (Friction::spins) {
    sum_w_ += 2.0 * dw_;
    ws_ = st.spin + (0.5 * h) * dw_;
  }

  evaluate(ps_, vs_, ws_, t + 0.5 * h, stage, acc_);
  sum_v_ += 2.0 * vs_;
  sum_a_ += 2.0 * acc_;
  ps_ = st.pos + h * vs_;
  vs_ = st.vel + h * acc_;
  if constexpr (Friction::spins) {
    sum_w_ += 2.0 * dw_;
    ws_ = st.spin + h * dw_;
  }

  evaluate(ps_, vs_, ws_, t + h, stage, acc_);
  if (locate && !new_pending_.empty()) {
    const double onset = earliest_onset(t, h);
    if (onset < h) {
      for (auto k : new_pending_) (*target_.pairs)[k].pending = false;
      return onset;
    }
  }
  const bool catch_up = stage == Stage::deferred && !new_pending_.empty();
  if (catch_up) begin_catch_up(t, h);
  sum_v_ += vs_;
  sum_a_ += acc_;
  st.pos += (h / 6.0) * sum_v_;
  st.vel += (h / 6.0) * sum_a_;
  if constexpr (Friction::spins) {
    sum_w_ += dw_;
    st.spin += (h / 6.0) * sum_w_;
  }
  if (catch_up) catch_up_onsets(t + h);
  return std::numeric_limits<double>::infinity();
}

// Integrator rk4_onset, before the step's update: the start of each newly met pair's path.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::begin_catch_up(double t, double h) {
  const ParticleState& st = *target_.st;
  const double sh = box_.offset(t);
  onset_paths_.clear();
  onset_bodies_.clear();
  for (auto k : new_pending_) {
    const auto& p = (*target_.pairs)[k];
    const PairMotion m = motion_of(st, acc1_, p, sh);
    onset_paths_.push_back({m.r0, m.v0, Vec3::Zero(), Vec3::Zero(), h});
    PairBodies b{st.radius(p.i), st.radius(p.j), st.mass(p.i), st.mass(p.j),
                 Vec3::Zero(),   Vec3::Zero(),   Vec3::Zero(), Vec3::Zero()};
    if constexpr (Friction::spins) {
      b.w_i0 = st.spin.row(p.i).transpose();
      b.w_j0 = st.spin.row(p.j).transpose();
    }
    onset_bodies_.push_back(b);
  }
}

// After the update: a newly met pair that overlaps at the step's end began its contact inside the step; its
// touch is located on its path and the contact's effect since then added to both particles (onset.hpp). It
// stays pending with its onset's γ and speed, so the next step's commit begins it as it is. A pair met in the
// stages that does not overlap at the end touches nothing.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::catch_up_onsets(double t_end) {
  ParticleState& st = *target_.st;
  const double sh = box_.offset(t_end);
  for (std::size_t n = 0; n < new_pending_.size(); ++n) {
    auto& p = (*target_.pairs)[new_pending_[n]];
    PairPath& path = onset_paths_[n];
    PairBodies& b = onset_bodies_[n];
    const PairMotion end = motion_of(st, acc1_, p, sh);
    const double reach2 = end.reach * end.reach;
    p.deferred = false;
    if (!(end.r0.squaredNorm() < reach2)) {
      p.pending = false;
      continue;
    }
    path.r1 = end.r0;
    path.v1 = end.v0;
    if constexpr (Friction::spins) {
      b.w_i1 = st.spin.row(p.i).transpose();
      b.w_j1 = st.spin.row(p.j).transpose();
    }
    const double s = path.r0.squaredNorm() < reach2 ? 0.0 : path_touch(path, end.reach);
    const Vec3 r = path.position(s);
    const double approach = std::max(0.0, -path.velocity(s).dot(r) / r.norm());
    p.gamma = restitution_.gamma_at_onset(approach);
    p.onset_speed = std::max(static_cast<float>(approach), std::numeric_limits<float>::min());
    const OnsetCorrection y = catch_up(path, s, b, omega0_sq_, p.gamma, friction_, frame_.frame_spin());
    const double share_i = b.m_j / (b.m_i + b.m_j), share_j = b.m_i / (b.m_i + b.m_j);
    st.pos.row(p.i) += share_i * y.dr.transpose();
    st.pos.row(p.j) -= share_j * y.dr.transpose();
    st.vel.row(p.i) += share_i * y.dv.transpose();
    st.vel.row(p.j) -= share_j * y.dv.transpose();
    if constexpr (Friction::spins) {
      st.spin.row(p.i) += y.dw_i.transpose();
      st.spin.row(p.j) += y.dw_j.transpose();
    }
    ++counters_.onset_catch_ups;
  }
}

// A pair's squared nearest-image centre distance (m²) at shear offset sh.
template <class Frame, class Gravity, class Restitution, class Friction>
double Engine<Frame, Gravity, Restitution, Friction>::separation_sq(const ParticleState& st, const ContactPair& p,
                                                                    double sh) const {
  double dx = st.pos(p.i, 0) - st.pos(p.j, 0), dy = st.pos(p.i, 1) - st.pos(p.j, 1), dvy = 0.0;
  box_.nearest(sh, dx, dy, dvy);
  const double dz = st.pos(p.i, 2) - st.pos(p.j, 2);
  return dx * dx + dy * dy + dz * dz;
}

// The largest speed relative to the shear flow among st's particles (m s^-1).
template <class Frame, class Gravity, class Restitution, class Friction>
double Engine<Frame, Gravity, Restitution, Friction>::fastest_drift(const ParticleState& st, double shear) {
  double u2 = 0.0;  // m² s^-2
  for (Eigen::Index k = 0; k < st.size(); ++k) u2 = std::max(u2, drift(st, k, shear).squaredNorm());
  return std::sqrt(u2);
}

template <class Frame, class Gravity, class Restitution, class Friction>
auto Engine<Frame, Gravity, Restitution, Friction>::motion_of(const ParticleState& st, const Vec3Array& acc,
                                                              const ContactPair& p, double sh) const -> PairMotion {
  double dx = st.pos(p.i, 0) - st.pos(p.j, 0), dy = st.pos(p.i, 1) - st.pos(p.j, 1);
  double dvy = st.vel(p.i, 1) - st.vel(p.j, 1);
  box_.nearest(sh, dx, dy, dvy);
  return {Vec3(dx, dy, st.pos(p.i, 2) - st.pos(p.j, 2)),
          Vec3(st.vel(p.i, 0) - st.vel(p.j, 0), dvy, st.vel(p.i, 2) - st.vel(p.j, 2)),
          (acc.row(p.i) - acc.row(p.j)).transpose(), st.radius(p.i) + st.radius(p.j)};
}

// Earliest first touch among the newly met damped pairs, from their motion at t to second order
// (R0 + V0 s + A0 s²/2, A0 without their own contact force); +inf if none lies past the
// first onset_accept·dt of the piece (a touch that close to its start costs nothing to take).
template <class Frame, class Gravity, class Restitution, class Friction>
double Engine<Frame, Gravity, Restitution, Friction>::earliest_onset(double t, double h) const {
  const double sh = box_.offset(t);
  double earliest = std::numeric_limits<double>::infinity();
  for (auto k : new_pending_) {
    const auto& p = (*target_.pairs)[k];
    if (p.gamma == 0.0) continue;  // an elastic contact's force starts at zero: nothing jumps
    const PairMotion m = motion_of(*target_.st, acc1_, p, sh);
    const double s = first_touch(m.r0, m.v0, m.a0, m.reach, h);
    if (s < earliest) earliest = s;
  }
  return earliest > onset_accept * setup_.dt ? earliest : std::numeric_limits<double>::infinity();
}

// Earliest damped first touch within h among the pairs not in contact at t, from their motion
// to second order with the first-stage accelerations (what earliest_onset uses once the trial
// stages have met the overlap). A pair whose gap exceeds what |V0| h + |A0| h²/2 can close is
// skipped at once. A touch below v_c (elastic, γ = 0) needs no split; +inf if none lies past
// the first onset_accept·dt.
template <class Frame, class Gravity, class Restitution, class Friction>
double Engine<Frame, Gravity, Restitution, Friction>::predicted_onset(double t, double h) const {
  const ParticleState& st = *target_.st;
  const double sh = box_.offset(t), shear = frame_.shear_rate();
  // Most pairs are passed over from their separations alone (their d² from this piece's first stage, which rk4
  // evaluated just before): the test below is the one FarBound bounds with safety 1 and Ω = 0 (gap_test.hpp).
  const FarBound far(GapTest{h, 0.0}, fastest_drift(st, shear), largest_row(acc1_), 0.0, shear, 1.0);
  double earliest = std::numeric_limits<double>::infinity();
  const auto& pairs = *target_.pairs;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& p = pairs[k];
    if (p.active || far.holds(committed_d2_[k], st.radius(p.i) + st.radius(p.j), 0.0)) continue;
    const PairMotion m = motion_of(st, acc1_, p, sh);
    const double horizon = std::min(h, earliest);
    if (m.r0.norm() - m.reach > m.v0.norm() * horizon + 0.5 * m.a0.norm() * horizon * horizon) continue;
    const double s = first_touch(m.r0, m.v0, m.a0, m.reach, horizon);
    if (!(s < earliest)) continue;
    const Vec3 r = m.r0 + s * m.v0 + (0.5 * s * s) * m.a0;
    const double vn = (m.v0 + s * m.a0).dot(r) / r.norm();
    if (!restitution_.damped_at_onset(-vn)) continue;
    earliest = s;
  }
  return earliest > onset_accept * setup_.dt ? earliest : std::numeric_limits<double>::infinity();
}

}  // namespace ringsim
