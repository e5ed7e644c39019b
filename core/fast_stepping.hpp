#pragma once
// Fast mode: over each gravity interval the particles that cannot touch anything (gap_test.hpp) move in one exact
// step (Frame::free_step); the busy group is gathered, sub-stepped by paper mode's RK4 (rk4_stepping.hpp) and
// committed back, and a step whose gap test missed a touch is redone with those particles busy.
// Member definitions of Engine (engine.hpp, which includes this file after the class).

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine.hpp"

namespace ringsim {

// One fast step of up to n RK4 steps inside one gravity interval; returns the steps taken. No pair outside
// the neighbour list may close its gap meanwhile: the list starts it having closed at most list_reserve of
// skin_budget of the skin (refreshed when it had closed more), and the step ends early when the paths in it (the
// busy particles' as they go, the free ones' from their speeds) reach the rest. So how long a fast step is
// depends on the state alone, not on the list's history, and a run restored from a checkpoint (whose list is
// built afresh) takes the same fast steps as the run that wrote it.
template <class Frame, class Gravity, class Restitution, class Friction>
std::int64_t Engine<Frame, Gravity, Restitution, Friction>::fast_step(std::int64_t n) {
  const double h = setup_.dt, t0 = time();
  if constexpr (Gravity::enabled)
    if (gravity_stale_ || step_ % setup_.steps_per_gravity == 0) {
      check_finite();
      refresh_gravity(t0);
    }
  ensure_neighbours();
  const double shear = frame_.shear_rate(), budget = skin_budget * neighbours_.skin;
  const double reserve = list_reserve * budget, room = budget - reserve;
  if (neighbours_.closing(shear, t0) > reserve) refresh_neighbours(0.5 * reserve);
  base_motion(t0);
  classify_busy(t0, static_cast<double>(n) * h);
  auto free_closing = [&](double span) { return 2.0 * fastest_free_ * span + shear * neighbours_.reach_max * span; };
  if (free_closing(static_cast<double>(n) * h) > room) {
    n = std::max<std::int64_t>(1, static_cast<std::int64_t>(room / (free_closing(h))));
    classify_busy(t0, static_cast<double>(n) * h);
  }
  std::size_t logged = 0;
  std::int64_t taken = 0;
  for (int attempt = 0;; ++attempt) {
    const Counters before = counters_;
    logged = impact_log_.size();
    if (attempt == max_fast_redos) {  // the last resort is paper mode's step
      busy_.assign(busy_.size(), 1);
      touch_.assign(touch_.size(), 1);
    }
    gather_group();
    audit_.begin_attempt(neighbours_.pairs.size());
    taken = run_group(t0, n, room);
    free_motion(static_cast<double>(taken) * h);
    const double t_end = t0 + static_cast<double>(taken) * h;
    const int unforeseen = unforeseen_touches(t_end);
    // unforeseen_touches put every particle's end position into free_pos_
    if (audit_.on) audit_.count_unlisted(free_pos_, free_vel_, st_.radius, box_, t_end, neighbours_.pairs);
    counters_.let_go_touches += audit_.found;
    if (unforeseen == 0 || attempt == max_fast_redos) break;
    // Work done and what the audit saw stay counted; what the discarded attempt recorded of the physics does not.
    const Counters spent = counters_;
    counters_ = before;
    counters_.contact_pair_evaluations = spent.contact_pair_evaluations;
    counters_.busy_particle_steps = spent.busy_particle_steps;
    counters_.let_go_touches = spent.let_go_touches;
    impact_log_.resize(logged);
    ++counters_.fast_redos;
  }
  counters_.missed_contacts += audit_.found;
  commit_group(logged);
  step_ += taken;
  counters_.steps += taken;
  ++counters_.fast_steps;
  const double busy_limit = paper_fraction(setup_.steps_per_gravity);
  if (static_cast<double>(group_.members.size()) >= busy_limit * static_cast<double>(st_.size())) {
    paper_until_ = (step_ / setup_.steps_per_gravity + paper_span_) * setup_.steps_per_gravity;
    paper_span_ = std::min(2 * paper_span_, paper_intervals_max);
  } else {
    paper_span_ = paper_intervals_min;
  }
  check_escaped();
  box_.wrap(st_, time());
  neighbours_.add_paths(path_);
  return taken;
}

// Forcing (gravity's expansion at t0 and its rate) and the acceleration without contacts of every particle.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::base_motion(double t0) {
  const auto n = st_.size();
  forcing_.setZero(n, 3);
  forcing_rate_.setZero(n, 3);
  if constexpr (Gravity::enabled) {
    forcing_ = gravity_.acc0;
    if (gravity_.linear) {
      forcing_ += (t0 - gravity_.t0) * gravity_.jerk;
      forcing_rate_ = gravity_.jerk;
    }
  }
  base_acc_ = forcing_;
  frame_.add_acceleration(st_.pos, st_.vel, base_acc_);
}

// busy_: the particles that may touch another within H (gap_test.hpp), also after their contacts
// changed their velocities by up to dv. fastest_free_: the largest speed of a free particle relative to the
// shear flow.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::classify_busy(double t0, double horizon) {
  const auto n = static_cast<std::size_t>(st_.size());
  auto& pairs = neighbours_.pairs;
  const double sh = box_.offset(t0), omega0 = setup_.omega0, shear = frame_.shear_rate();
  const GapTest test{horizon, Frame::rotating ? setup_.omega : 0.0};
  touch_.assign(pairs.size(), 0);
  touching_.clear();
  gap_.resize(pairs.size());
  curving_.resize(pairs.size());
  contact_speed_.resize(pairs.size());
  separation_sq_.resize(pairs.size());
  // The gap test's bound from separations alone: the largest speed relative to the shear flow, acceleration
  // without contacts and jerk of gravity's expansion among the particles.
  const FarBound far(test, fastest_drift(st_, shear), largest_row(base_acc_), largest_row(forcing_rate_), shear,
                     GapTest::safety);
  auto exact = [&](std::size_t k) {
    const auto& p = pairs[k];
    const PairMotion m = motion_of(st_, base_acc_, p, sh);
    const double jerk_difference = (forcing_rate_.row(p.i) - forcing_rate_.row(p.j)).norm();
    gap_[k] = test.straight_gap(m.r0, m.v0, m.reach);
    curving_[k] = test.curving(m.v0, m.a0, jerk_difference);
    // A contact's relative speed is bounded by its approach speed and what its spring holds (ω0 ξ).
    contact_speed_[k] = m.v0.norm() + m.a0.norm() * horizon + omega0 * std::max(0.0, m.reach - m.r0.norm());
  };
  // Most pairs are passed over from their separation alone (far_bound); the others get the exact test.
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    auto& p = pairs[k];
    separation_sq_[k] = separation_sq(st_, p, sh);
    p.widest_d2 = std::max(p.widest_d2, static_cast<float>(separation_sq_[k]));  // the pair's free parts
    if (!p.active && far.holds(separation_sq_[k], st_.radius(p.i) + st_.radius(p.j), 0.0)) {
      gap_[k] = std::numeric_limits<double>::quiet_NaN();  // not evaluated: far
      continue;
    }
    exact(k);
    touch_[k] = p.active || test.may_touch(gap_[k], curving_[k], 0.0);
    if (touch_[k]) touching_.push_back(k);
  }
  // A contact changes i's velocity by at most 2 m_j/(m_i + m_j) times its relative speed; what j gains
  // from its other contacts may pass on to i once more (a longer chain is caught by unforeseen_touches).
  auto share = [&](std::uint32_t i, std::uint32_t j) { return 2.0 * st_.mass(j) / (st_.mass(i) + st_.mass(j)); };
  direct_dv_.assign(n, 0.0);
  busy_.assign(n, 0);
  for (const std::size_t k : touching_) {
    const auto i = pairs[k].i, j = pairs[k].j;
    direct_dv_[i] += share(i, j) * contact_speed_[k];
    direct_dv_[j] += share(j, i) * contact_speed_[k];
    busy_[i] = busy_[j] = 1;
  }
  dv_ = direct_dv_;
  for (const std::size_t k : touching_) {
    const auto i = pairs[k].i, j = pairs[k].j;
    dv_[i] += share(i, j) * std::max(0.0, direct_dv_[j] - share(j, i) * contact_speed_[k]);
    dv_[j] += share(j, i) * std::max(0.0, direct_dv_[i] - share(i, j) * contact_speed_[k]);
  }
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (touch_[k]) continue;
    const auto& p = pairs[k];
    const double dv = dv_[p.i] + dv_[p.j];
    if (std::isnan(gap_[k])) {
      if (far.holds(separation_sq_[k], st_.radius(p.i) + st_.radius(p.j), dv)) continue;
      exact(k);
    }
    touch_[k] = test.may_touch(gap_[k], curving_[k], dv);
    if (touch_[k]) busy_[p.i] = busy_[p.j] = 1;
  }
  fastest_free_ = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (busy_[i]) continue;
    fastest_free_ = std::max(fastest_free_, drift(st_, static_cast<Eigen::Index>(i), shear).norm());
  }
  fastest_free_ *= 1.01;  // its change over a gravity interval, (ΩΔT)² ~ 1e-4 of it, with room
}

// The busy particles as a compact state (rows in index order, so their pairs keep the list's order and
// every sum runs as in paper mode), with the pairs that may touch (all, in the last resort), their contact
// history and gravity rows.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::gather_group() {
  auto& g = group_;
  g.members.clear();
  for (std::size_t i = 0; i < busy_.size(); ++i)
    if (busy_[i]) g.members.push_back(static_cast<std::uint32_t>(i));
  const auto m = static_cast<Eigen::Index>(g.members.size());
  local_.assign(busy_.size(), 0);
  for (Eigen::Index k = 0; k < m; ++k) local_[g.members[static_cast<std::size_t>(k)]] = static_cast<std::uint32_t>(k);
  for (auto* a : {&g.st.pos, &g.st.vel, &g.st.spin, &g.acc0, &g.jerk}) a->resize(m, 3);
  g.st.radius.resize(m);
  g.st.mass.resize(m);
  for (Eigen::Index k = 0; k < m; ++k) {
    const auto i = static_cast<Eigen::Index>(g.members[static_cast<std::size_t>(k)]);
    g.st.pos.row(k) = st_.pos.row(i);
    g.st.vel.row(k) = st_.vel.row(i);
    g.st.spin.row(k) = st_.spin.row(i);
    g.st.radius(k) = st_.radius(i);
    g.st.mass(k) = st_.mass(i);
    if constexpr (Gravity::enabled) {
      g.acc0.row(k) = gravity_.acc0.row(i);
      if (gravity_.linear) g.jerk.row(k) = gravity_.jerk.row(i);
    }
  }
  g.candidates.clear();
  g.candidate_of.clear();
  const auto& pairs = neighbours_.pairs;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto& p = pairs[k];
    if (!touch_[k]) continue;
    ContactPair q = p;
    q.i = local_[p.i];
    q.j = local_[p.j];
    g.candidates.push_back(q);
    g.candidate_of.push_back(k);
  }
}

// The group sub-stepped by paper mode's RK4 from t0, n steps or fewer: it stops once the closing of pairs in it
// (its paths so far, the free particles' at their speed) reaches `room` (m). Returns the steps taken.
template <class Frame, class Gravity, class Restitution, class Friction>
std::int64_t Engine<Frame, Gravity, Restitution, Friction>::run_group(double t0, std::int64_t n, double room) {
  auto& g = group_;
  target_ = {&g.st, &g.pairs, &g.acc0, &g.jerk, &g.members};
  const double h = setup_.dt, shear = frame_.shear_rate();
  filter_group_pairs(t0);
  path_.assign(busy_.size(), 0.0);
  auto speed = [&](Eigen::Index k) { return drift(g.st, k, shear).norm(); };
  group_speed_.resize(static_cast<std::size_t>(g.st.size()));
  for (Eigen::Index k = 0; k < g.st.size(); ++k) group_speed_[static_cast<std::size_t>(k)] = speed(k);
  std::int64_t s = 0;
  double longest = 0.0;  // m, the longest group path in this step
  while (s < n) {
    const double t = t0 + static_cast<double>(s) * h;
    substep_ = s;
    split_step(t, h);
    box_.wrap(g.st, t + h);
    ++s;
    for (Eigen::Index k = 0; k < g.st.size(); ++k) {
      const double now = speed(k);
      auto& before = group_speed_[static_cast<std::size_t>(k)];
      const double step_path = std::max(before, now) * h;
      double& path = path_[g.members[static_cast<std::size_t>(k)]];
      path += step_path;
      longest = std::max(longest, path);
      g.moved.path[static_cast<std::size_t>(k)] += step_path;
      before = now;
    }
    if (audit_.on) audit_let_go(t0, static_cast<double>(s) * h);
    if (g.moved.closing(shear, inner_reach_, t + h) > 0.5 * inner_skin_)
      refilter_group_pairs(t + h, 0.25 * inner_skin_);
    const double elapsed = static_cast<double>(s) * h;
    const double moved = std::max(longest, fastest_free_ * elapsed);
    if (2.0 * moved + shear * neighbours_.reach_max * elapsed > room) break;
  }
  unfilter_group_pairs();
  substep_ = 0;
  counters_.busy_particle_steps += g.st.size() * s;
  target_ = whole_target();
  return s;
}

// The candidates whose gap is within the inner skin at t, in list order.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::filter_group_pairs(double t) {
  auto& g = group_;
  const auto m = static_cast<std::size_t>(g.st.size());
  g.moved.reset(m, t);
  g.stale.assign(m, 1);
  g.in_pairs.assign(g.candidates.size(), 0);
  select_group_pairs(t);
}

// Filters again the candidates of the members whose share of the closing (the neighbour list's rule per member,
// neighbours.hpp) exceeds target/2, so that the group's closing is at most target after it.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::refilter_group_pairs(double t, double target) {
  auto& g = group_;
  for (std::size_t k = 0; k < g.stale.size(); ++k)
    g.stale[k] = g.moved.share(k, frame_.shear_rate(), inner_reach_, t) > 0.5 * target;
  unfilter_group_pairs();
  select_group_pairs(t);
}

// pairs: in list order, each candidate of a stale member within the inner skin at t, and those of the others
// that were; the stale members start their paths afresh.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::select_group_pairs(double t) {
  auto& g = group_;
  const double sh = box_.offset(t);
  g.pairs.clear();
  g.pair_of.clear();
  for (std::size_t k = 0; k < g.candidates.size(); ++k) {
    auto& p = g.candidates[k];
    if (g.stale[p.i] || g.stale[p.j]) {
      const double reach = g.st.radius(p.i) + g.st.radius(p.j) + inner_skin_;
      const double d2 = separation_sq(g.st, p, sh);
      p.widest_d2 = std::max(p.widest_d2, static_cast<float>(d2));  // a pair leaving the group's steps
      g.in_pairs[k] = p.active || p.pending || d2 < reach * reach;
    }
    if (g.in_pairs[k]) {
      g.pairs.push_back(p);
      g.pair_of.push_back(k);
    }
  }
  for (std::size_t k = 0; k < g.stale.size(); ++k)
    if (g.stale[k]) {
      g.moved.restart(k, t);
      g.stale[k] = 0;
    }
}

template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::unfilter_group_pairs() {
  auto& g = group_;
  for (std::size_t k = 0; k < g.pairs.size(); ++k) g.candidates[g.pair_of[k]] = g.pairs[k];
}

// The free particles' exact motion over the span, into free_* (rows of busy particles untouched).
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::free_motion(double span) {
  const auto n = st_.size();
  const double shear = frame_.shear_rate();
  free_pos_ = st_.pos;
  free_vel_ = st_.vel;
  if constexpr (Friction::spins) free_spin_ = st_.spin;
  std::int64_t moved = 0;
  const auto step = frame_.free_step_over(span);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (busy_[static_cast<std::size_t>(i)]) continue;
    Vec3 p = st_.pos.row(i).transpose(), v = st_.vel.row(i).transpose();
    const double before = Vec3(v.x(), v.y() + shear * p.x(), v.z()).norm();
    free_path(i, step, p, v);
    free_pos_.row(i) = p.transpose();
    free_vel_.row(i) = v.transpose();
    if constexpr (Friction::spins) {
      Vec3 w = st_.spin.row(i).transpose();
      frame_.free_spin(step, w);
      free_spin_.row(i) = w.transpose();
    }
    path_[static_cast<std::size_t>(i)] = std::max(before, Vec3(v.x(), v.y() + shear * p.x(), v.z()).norm()) * span;
    ++moved;
  }
  counters_.free_particle_steps += moved;
}

// Pairs left out of the group that overlap at the end of the step: the gap test missed them. They become
// part of the group (and their particles busy) for a redo of the step. The group's end positions go into
// free_pos_ first (commit_group writes the same; a redo recomputes free_pos_), so the loop reads one array.
template <class Frame, class Gravity, class Restitution, class Friction>
int Engine<Frame, Gravity, Restitution, Friction>::unforeseen_touches(double t_end) {
  int found = 0;
  const auto& g = group_;
  for (Eigen::Index k = 0; k < g.st.size(); ++k)
    free_pos_.row(g.members[static_cast<std::size_t>(k)]) = g.st.pos.row(k);
  const double s_end = box_.offset(t_end);
  const auto& pairs = neighbours_.pairs;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    if (touch_[k] || !overlapping(free_pos_, pairs[k], s_end)) continue;
    touch_[k] = 1;
    busy_[pairs[k].i] = busy_[pairs[k].j] = 1;
    ++found;
  }
  return found;
}

// The step's results into the state: group rows and contact history back, free rows from their exact
// motion; impacts logged by the group (from `logged` on) renamed to global indices.
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::commit_group(std::size_t logged) {
  auto& g = group_;
  st_.pos = free_pos_;
  st_.vel = free_vel_;
  if constexpr (Friction::spins) st_.spin = free_spin_;
  for (Eigen::Index k = 0; k < g.st.size(); ++k) {
    const auto i = static_cast<Eigen::Index>(g.members[static_cast<std::size_t>(k)]);
    st_.pos.row(i) = g.st.pos.row(k);
    st_.vel.row(i) = g.st.vel.row(k);
    st_.spin.row(i) = g.st.spin.row(k);
  }
  for (std::size_t k = 0; k < g.candidates.size(); ++k) {
    auto& p = neighbours_.pairs[g.candidate_of[k]];
    const auto i = p.i, j = p.j;
    p = g.candidates[k];
    p.i = i;
    p.j = j;
  }
  for (std::size_t e = logged; e < impact_log_.size(); ++e) {
    impact_log_[e].i = g.members[impact_log_[e].i];
    impact_log_[e].j = g.members[impact_log_[e].j];
  }
}

// The audit after the group's RK4 steps over `span` from t0: the free particles at their exact positions then, the
// group's as they are; the pairs let go that overlap there are counted (FastAudit::count_let_go).
template <class Frame, class Gravity, class Restitution, class Friction>
void Engine<Frame, Gravity, Restitution, Friction>::audit_let_go(double t0, double span) {
  audit_.pos.resize(st_.size(), 3);  // every row written below: the busy ones are the group's members
  const auto step = frame_.free_step_over(span);
  for (Eigen::Index i = 0; i < st_.size(); ++i) {
    if (busy_[static_cast<std::size_t>(i)]) continue;
    Vec3 p = st_.pos.row(i).transpose(), v = st_.vel.row(i).transpose();
    free_path(i, step, p, v);
    audit_.pos.row(i) = p.transpose();
  }
  const auto& g = group_;
  for (Eigen::Index k = 0; k < g.st.size(); ++k)
    audit_.pos.row(g.members[static_cast<std::size_t>(k)]) = g.st.pos.row(k);
  const double sh = box_.offset(t0 + span);
  audit_.count_let_go(neighbours_.pairs, touch_,
                      [&](const Vec3Array& pos, const ContactPair& pair) { return overlapping(pos, pair, sh); });
}

}  // namespace ringsim
