#pragma once
// The engine: RK4 at a fixed step over Hill's equations, impacts and (policy) self-gravity.
// Paper mode of Karjalainen & Salo (2004): every particle every step, gravity refreshed every ΔT.
// Fast mode (the same equations): over each gravity interval ΔT the particles that cannot touch anything
// (gap_test.hpp) move in one exact step of Hill's equations under gravity's linear expansion
// (Frame::free_step); only the others, the busy group, are sub-stepped by the same RK4 as paper mode.
//
// Policies (chosen once per scene by make_simulation):
//   Frame       HillFrame | InertialFrame      external field, shear of the box
//   Gravity     NoGravity | DirectGravity      self-gravity, O(N²) per refresh
//   Restitution ConstantRestitution | BridgesRestitution
//   Friction    NoFriction | CoulombFriction   spins integrated only with friction
// A policy that is off compiles to nothing in the step.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "box.hpp"
#include "contacts.hpp"
#include "frame.hpp"
#include "gap_test.hpp"
#include "gravity.hpp"
#include "onset.hpp"
#include "simulation.hpp"
#include "units.hpp"

namespace ringsim {

struct NoGravity {
  static constexpr bool enabled = false;
};

struct DirectGravity {
  static constexpr bool enabled = true;
  double r_grav;   // m
  bool linear;     // expansion F + Ḟ (t − t0), else constant F
  bool mixed;      // pair terms in single precision
  double t0 = 0;   // s, time of the last refresh
  Vec3Array acc0;  // m s^-2 at t0
  Vec3Array jerk;  // m s^-3 at t0
  GravityScratch scratch;
};

template <class Frame, class Gravity, class Restitution, class Friction>
class Engine final : public Simulation {
 public:
  Engine(Setup setup, ParticleState state, Frame frame, Gravity gravity, Restitution restitution, Friction friction)
      : setup_(std::move(setup)),
        box_(setup_.derived.L, frame.shear_rate() * setup_.derived.L),
        st_(std::move(state)),
        frame_(frame),
        gravity_(std::move(gravity)),
        restitution_(restitution),
        friction_(friction) {
    const auto n = st_.size();
    for (auto* a : {&ps_, &vs_, &ws_, &acc1_, &acc_, &dw_, &dw1_, &sum_v_, &sum_a_, &sum_w_}) a->setZero(n, 3);
    inner_skin_ = 0.5 * st_.radius.mean();
    inner_reach_ = 2.0 * st_.radius.maxCoeff() + inner_skin_;
    use_skin(setup_.stepping == Stepping::fast ? fast_skin * inner_skin_ : inner_skin_);
    omega0_sq_ = setup_.omega0 * setup_.omega0;
  }

  void advance(std::int64_t steps) override {
    const auto start = std::chrono::steady_clock::now();
    if (setup_.stepping == Stepping::fast) {
      for (std::int64_t k = 0; k < steps;) {
        if (step_ < paper_until_) {
          use_skin(inner_skin_);
          step();
          ++k;
          if (step_ % finite_check_interval == 0 || k == steps) check_finite();
          continue;
        }
        use_skin(fast_skin * inner_skin_);
        const std::int64_t to_refresh = setup_.steps_per_gravity - step_ % setup_.steps_per_gravity;
        k += fast_step(std::min({steps - k, to_refresh, max_fast_step}));
        check_finite();  // once per fast step: O(N), like the step's exact motions
      }
    } else {
      for (std::int64_t k = 0; k < steps; ++k) {
        step();
        if (step_ % finite_check_interval == 0 || k + 1 == steps) check_finite();
      }
    }
    counters_.wall_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  const ParticleState& state() const override { return st_; }
  const Setup& setup() const override { return setup_; }
  const Counters& counters() const override { return counters_; }
  std::int64_t step_index() const override { return step_; }

  double energy() const override {
    const double o2 = Frame::rotating ? setup_.omega * setup_.omega : 0.0;
    double e = 0.0;
    for (Eigen::Index i = 0; i < st_.size(); ++i) {
      const double x = st_.pos(i, 0), z = st_.pos(i, 2);
      e += st_.mass(i) * (0.5 * st_.vel.row(i).squaredNorm() - 1.5 * o2 * x * x + 0.5 * o2 * z * z);
    }
    if constexpr (Gravity::enabled) e += gravity_potential(st_, box_, time(), gravity_.r_grav);
    return e;
  }

  void probe_acceleration(ForceTerms terms, Vec3Array& acc, Vec3Array& dspin) override {
    ensure_neighbours();
    acc.setZero(st_.size(), 3);
    dspin.setZero(st_.size(), 3);
    if (terms.frame) {
      frame_.add_acceleration(st_.pos, st_.vel, acc);
      if constexpr (Friction::spins) frame_.add_spin_rotation(st_.spin, dspin);
    }
    if (terms.gravity) {
      Vec3Array g, j;
      gravity_field(g, j);
      acc += g;
    }
    if (terms.contacts) {
      ContactWork work;
      add_contact_forces(neighbours_.pairs, st_, st_.pos, st_.vel, st_.spin, box_, box_.offset(time()),
                         frame_.frame_spin(), omega0_sq_, restitution_, friction_, Stage::probe, acc, dspin, work);
    }
  }

  void set_state(const Vec3Array& pos, const Vec3Array& vel, const Vec3Array& spin) override {
    st_.pos = pos;
    st_.vel = vel;
    st_.spin = spin;
    box_.wrap(st_, time());
    neighbours_.pairs.clear();
    neighbours_.valid = false;
    gravity_stale_ = true;
    paper_until_ = -1;
    paper_span_ = paper_intervals_min;
  }

  Checkpoint checkpoint() const override {
    Checkpoint c;
    c.step = step_;
    c.pos = st_.pos;
    c.vel = st_.vel;
    c.spin = st_.spin;
    for (const auto& p : neighbours_.pairs)
      if (p.active || p.pending) c.contacts.push_back(p);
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

  void restore(const Checkpoint& c) override {
    const auto n = st_.size();
    auto fits = [n](const Vec3Array& a) { return a.rows() == n; };
    if (!fits(c.pos) || !fits(c.vel) || !fits(c.spin) || c.step < 0)
      throw std::invalid_argument("checkpoint does not fit this scene: it holds " + std::to_string(c.pos.rows()) +
                                  " particles, the scene " + std::to_string(n));
    for (const auto& p : c.contacts)
      if (p.i >= p.j || p.j >= n) throw std::invalid_argument("checkpoint holds a contact of unknown particles");
    if (c.paper_span < paper_intervals_min || c.paper_span > paper_intervals_max)
      throw std::invalid_argument("checkpoint paper_span = " + std::to_string(c.paper_span) + " is not allowed: must be " +
                                  std::to_string(paper_intervals_min) + " to " + std::to_string(paper_intervals_max));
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

  std::vector<ImpactEvent> drain_impacts() override {
    std::vector<ImpactEvent> out;
    out.swap(impact_log_);
    return out;
  }

  void set_audit(bool on) override { audit_ = on; }
  bool audit() const override { return audit_; }

  std::int64_t gravity_field(Vec3Array& acc, Vec3Array& jerk) override {
    acc.setZero(st_.size(), 3);
    jerk.setZero(st_.size(), 3);
    if constexpr (Gravity::enabled)
      return direct_gravity(st_, box_, time(), gravity_.r_grav, true, gravity_.mixed, gravity_.scratch, acc, jerk);
    return 0;
  }

 private:
  static constexpr std::int64_t finite_check_interval = 256;
  static constexpr int max_onset_splits = 4;    // per step; later onsets in it are taken as they come
  static constexpr double onset_margin = 1e-7;  // dt: a first piece ends this far past the touch
  static constexpr double onset_accept = 1e-6;  // dt: a touch this close to a piece start needs no split
  static constexpr int max_fast_redos = 3;      // then the whole box is the busy group
  static constexpr double near_margin = 3.0;    // near_subset's gap, in what a step closes at the start's speeds
  // RK4 steps in a fast step at most (two fifths of an impact at 50 steps per impact): longer steps make more
  // particles busy (the gap test's horizon), shorter ones pay the per-step bookkeeping more often. Measured with
  // the straight-line gap test (the least of 5 alternating runs, 0.5 orbit of the standard layer at 130 000 km):
  // 10, 20, 40 steps took 0.98, 0.87, 0.87 s/orbit at busy 0.070, 0.090, 0.130; the quick survey's scene at
  // 146 000 km (5 seeds × 12 orbits) 38.6, 35.6, 35.0 s; N = 5000 19.3, 18.6, 18.6 s/orbit (medians of 3).
  static constexpr std::int64_t max_fast_step = 20;
  static constexpr double skin_budget = 0.75;   // of the skin, closable within a fast step (the rest: one RK4 step)
  static constexpr double list_reserve = 0.5;   // of the budget: the list's closing at a fast step's start, at most
  // Fast mode's list skin, in paper mode's: a wider skin lets the list last a fast step (its extra pairs cost only
  // the gap test, once per fast step; the busy group keeps paper mode's skin, inner_skin_).
  static constexpr double fast_skin = 4.0;
  // A gap test that finds this fraction of the particles busy (aggregates hold most of the box) makes the next
  // gravity intervals paper mode's steps: fast mode's step costs more there for the same RK4 of most particles (the
  // wider list, the group's copies, the test itself), a cost spread over the fast step's RK4 steps m (20, or the
  // steps of a gravity interval where fewer), so the fraction is 0.3 + 0.015 m. Measured at m = 20 in the standard
  // layer at 145 000 km: fast mode's step took 0.97 of paper mode's time at busy 0.53, 1.13 at 0.59 and 1.2 at 0.89;
  // at m = 10 (ω0/Ω = 100, N = 200, 150 000 km) 1.07 on a layer of busy 0.70 with the fraction 0.6 and 1.00 with
  // 0.45, while layers of busy 0.27-0.35 kept their 1.13-1.3 times paper mode's speed (0.3 lost it).
  static double paper_fraction(std::int64_t steps_per_gravity) {
    return 0.3 + 0.015 * static_cast<double>(std::min(steps_per_gravity, max_fast_step));
  }
  // The paper span, in gravity intervals: 8 after a gap test that found fewer busy, doubled by each one after a
  // span that finds as many again, up to 128 (0.128 orbit at ΔT = 0.001): in a lasting aggregate each test costs
  // a fast step and two list rebuilds for the skins (fast mode took 1.04 of paper mode's time there with spans of
  // 8, 1.01 with the doubling, the standard layer's aggregated state at 145 000 km), while fast mode is back at
  // most a span after the aggregate breaks up.
  static constexpr std::int64_t paper_intervals_min = Checkpoint::shortest_paper_span, paper_intervals_max = 128;

  // The list's skin (m); a change takes effect at the next rebuild, which it makes the next step's.
  void use_skin(double skin) {
    if (neighbours_.skin == skin) return;
    neighbours_.skin = skin;
    neighbours_.reach_max = 2.0 * st_.radius.maxCoeff() + skin;
    neighbours_.valid = false;
  }

  void ensure_neighbours() {
    if (!neighbours_.valid) {
      check_finite();  // the cell grid needs finite coordinates
      neighbours_.rebuild(st_, box_, time());
      ++counters_.neighbour_rebuilds;
    }
  }
  // Re-queries the particles whose pairs may have closed more than target/2 (m), so that no pair closes more than
  // target before its particles move on (neighbours.hpp).
  void refresh_neighbours(double target) {
    check_finite();
    const auto requeried = neighbours_.refresh(st_, box_, time(), frame_.shear_rate(), target);
    if (requeried == st_.size()) {
      ++counters_.neighbour_rebuilds;
    } else if (requeried > 0) {
      ++counters_.neighbour_refreshes;
    }
  }

  void refresh_gravity(double t) {
    if constexpr (Gravity::enabled) {
      counters_.gravity_pair_evaluations +=
          direct_gravity(st_, box_, t, gravity_.r_grav, gravity_.linear, gravity_.mixed, gravity_.scratch,
                         gravity_.acc0, gravity_.jerk);
      gravity_.t0 = t;
      gravity_stale_ = false;
      ++counters_.gravity_refreshes;
    }
  }

  // Right-hand side at (p, v, w, t) of the target's particles: acceleration into acc, spin derivative into dw_.
  void evaluate(const Vec3Array& p, const Vec3Array& v, const Vec3Array& w, double t, Stage stage, Vec3Array& acc) {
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
    work.impacts = &impact_log_;
    work.step = setup_.dt;
    work.overlaps = &overlaps_;
    work.committed_d2 = &committed_d2_;
    near_subset(p, t, stage, work);
    add_contact_forces(*target_.pairs, *target_.st, p, v, w, box_, box_.offset(t), frame_.frame_spin(), omega0_sq_,
                       restitution_, friction_, stage, acc, dw_, work);
    counters_.contact_pair_evaluations += work.pair_evaluations;
    counters_.impacts += work.onsets;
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
  void near_subset(const Vec3Array& p, double t, Stage stage, ContactWork& work) {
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
  void step() {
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
  void split_step(double t, double h) {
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
  double rk4(double t, double h, Stage stage, bool locate, bool reuse_first = false) {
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
  void begin_catch_up(double t, double h) {
    const ParticleState& st = *target_.st;
    const double sh = box_.offset(t);
    onset_paths_.clear();
    onset_bodies_.clear();
    for (auto k : new_pending_) {
      const auto& p = (*target_.pairs)[k];
      const PairMotion m = motion_of(st, acc1_, p, sh);
      onset_paths_.push_back({m.r0, m.v0, Vec3::Zero(), Vec3::Zero(), h});
      PairBodies b{st.radius(p.i), st.radius(p.j), st.mass(p.i), st.mass(p.j), Vec3::Zero(), Vec3::Zero(),
                   Vec3::Zero(), Vec3::Zero()};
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
  void catch_up_onsets(double t_end) {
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

  // A pair's nearest-image separation, relative velocity and first-stage relative acceleration at the
  // piece start (shear offset sh), and the distance at which it touches.
  struct PairMotion {
    Vec3 r0, v0, a0;
    double reach;
  };
  // Particle k's velocity relative to the shear flow ẏ = −shear x (its own motion, what closes gaps).
  static Vec3 drift(const ParticleState& st, Eigen::Index k, double shear) {
    return Vec3(st.vel(k, 0), st.vel(k, 1) + shear * st.pos(k, 0), st.vel(k, 2));
  }
  // A pair's squared nearest-image centre distance (m²) at shear offset sh.
  double separation_sq(const ParticleState& st, const ContactPair& p, double sh) const {
    double dx = st.pos(p.i, 0) - st.pos(p.j, 0), dy = st.pos(p.i, 1) - st.pos(p.j, 1), dvy = 0.0;
    box_.nearest(sh, dx, dy, dvy);
    const double dz = st.pos(p.i, 2) - st.pos(p.j, 2);
    return dx * dx + dy * dy + dz * dz;
  }
  // The largest speed relative to the shear flow among st's particles (m s^-1).
  static double fastest_drift(const ParticleState& st, double shear) {
    double u2 = 0.0;  // m² s^-2
    for (Eigen::Index k = 0; k < st.size(); ++k) u2 = std::max(u2, drift(st, k, shear).squaredNorm());
    return std::sqrt(u2);
  }
  // The largest row norm of a (its unit), 0 for no rows.
  static double largest_row(const Vec3Array& a) {
    return a.rows() ? std::sqrt(a.rowwise().squaredNorm().maxCoeff()) : 0.0;
  }
  PairMotion motion_of(const ParticleState& st, const Vec3Array& acc, const ContactPair& p, double sh) const {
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
  double earliest_onset(double t, double h) const {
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
  double predicted_onset(double t, double h) const {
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

  // ---- fast mode -------------------------------------------------------------------------------------------

  // One fast step of up to n RK4 steps inside one gravity interval; returns the steps taken. No pair outside
  // the neighbour list may close its gap meanwhile: the list starts it having closed at most list_reserve of
  // skin_budget of the skin (refreshed when it had closed more), and the step ends early when the paths in it (the
  // busy particles' as they go, the free ones' from their speeds) reach the rest. So how long a fast step is
  // depends on the state alone, not on the list's history, and a run restored from a checkpoint (whose list is
  // built afresh) takes the same fast steps as the run that wrote it.
  std::int64_t fast_step(std::int64_t n) {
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
      audit_found_ = 0;
      if (audit_) audit_seen_.assign(neighbours_.pairs.size(), 0);
      taken = run_group(t0, n, room);
      free_motion(static_cast<double>(taken) * h);
      const double t_end = t0 + static_cast<double>(taken) * h;
      const int unforeseen = unforeseen_touches(t_end);
      if (audit_) audit_list(t_end);
      counters_.let_go_touches += audit_found_;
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
    counters_.missed_contacts += audit_found_;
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
  void base_motion(double t0) {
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
  void classify_busy(double t0, double horizon) {
    const auto n = static_cast<std::size_t>(st_.size());
    const auto& pairs = neighbours_.pairs;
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
      const auto& p = pairs[k];
      separation_sq_[k] = separation_sq(st_, p, sh);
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
  void gather_group() {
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
  std::int64_t run_group(double t0, std::int64_t n, double room) {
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
      if (audit_) audit_let_go(t0, static_cast<double>(s) * h);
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
  void filter_group_pairs(double t) {
    auto& g = group_;
    const auto m = static_cast<std::size_t>(g.st.size());
    g.moved.reset(m, t);
    g.stale.assign(m, 1);
    g.in_pairs.assign(g.candidates.size(), 0);
    select_group_pairs(t);
  }

  // Filters again the candidates of the members whose share of the closing (the neighbour list's rule per member,
  // neighbours.hpp) exceeds target/2, so that the group's closing is at most target after it.
  void refilter_group_pairs(double t, double target) {
    auto& g = group_;
    for (std::size_t k = 0; k < g.stale.size(); ++k)
      g.stale[k] = g.moved.share(k, frame_.shear_rate(), inner_reach_, t) > 0.5 * target;
    unfilter_group_pairs();
    select_group_pairs(t);
  }
  // pairs: in list order, each candidate of a stale member within the inner skin at t, and those of the others
  // that were; the stale members start their paths afresh.
  void select_group_pairs(double t) {
    auto& g = group_;
    const double sh = box_.offset(t);
    g.pairs.clear();
    g.pair_of.clear();
    for (std::size_t k = 0; k < g.candidates.size(); ++k) {
      const auto& p = g.candidates[k];
      if (g.stale[p.i] || g.stale[p.j]) {
        const double reach = g.st.radius(p.i) + g.st.radius(p.j) + inner_skin_;
        g.in_pairs[k] = p.active || p.pending || separation_sq(g.st, p, sh) < reach * reach;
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

  void unfilter_group_pairs() {
    auto& g = group_;
    for (std::size_t k = 0; k < g.pairs.size(); ++k) g.candidates[g.pair_of[k]] = g.pairs[k];
  }

  // The free particles' exact motion over the span, into free_* (rows of busy particles untouched).
  void free_motion(double span) {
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

  // Free particle i's position p and velocity v (its row's at the fast step's start) moved exactly over `step`.
  void free_path(Eigen::Index i, const typename Frame::FreeStep& step, Vec3& p, Vec3& v) const {
    frame_.free_step(step, p, v, forcing_.row(i).transpose(), forcing_rate_.row(i).transpose());
  }
  // Whether a pair overlaps with its particles at rows of pos, at shear offset sh.
  bool overlapping(const Vec3Array& pos, const ContactPair& p, double sh) const {
    double dx = pos(p.i, 0) - pos(p.j, 0), dy = pos(p.i, 1) - pos(p.j, 1), dvy = 0.0;
    box_.nearest(sh, dx, dy, dvy);
    const double dz = pos(p.i, 2) - pos(p.j, 2), reach = st_.radius(p.i) + st_.radius(p.j);
    return dx * dx + dy * dy + dz * dz < reach * reach;
  }

  // The audit (set_audit) after the group's RK4 steps over `span` from t0: the free particles at their exact
  // positions then, the group's as they are; counts into audit_found_ the pairs let go that overlap.
  void audit_let_go(double t0, double span) {
    audit_pos_.resize(st_.size(), 3);  // every row written below: the busy ones are the group's members
    const auto step = frame_.free_step_over(span);
    for (Eigen::Index i = 0; i < st_.size(); ++i) {
      if (busy_[static_cast<std::size_t>(i)]) continue;
      Vec3 p = st_.pos.row(i).transpose(), v = st_.vel.row(i).transpose();
      free_path(i, step, p, v);
      audit_pos_.row(i) = p.transpose();
    }
    const auto& g = group_;
    for (Eigen::Index k = 0; k < g.st.size(); ++k)
      audit_pos_.row(g.members[static_cast<std::size_t>(k)]) = g.st.pos.row(k);
    const double sh = box_.offset(t0 + span);
    const auto& pairs = neighbours_.pairs;
    for (std::size_t k = 0; k < pairs.size(); ++k) {
      if (touch_[k] || audit_seen_[k] || !overlapping(audit_pos_, pairs[k], sh)) continue;
      audit_seen_[k] = 1;
      ++audit_found_;
    }
  }

  // The audit at the attempt's end (after unforeseen_touches put every particle's end position into free_pos_):
  // pairs overlapping then that the neighbour list lacks, found afresh on a cell grid (the list's skin rules
  // should make them none); counted into audit_found_ with the let-go pairs.
  void audit_list(double t_end) {
    audit_st_.pos = free_pos_;
    audit_st_.vel = free_vel_;  // wrap() shifts velocities too
    audit_st_.radius = st_.radius;
    box_.wrap(audit_st_, t_end);
    const auto& listed = neighbours_.pairs;
    for (const auto& p : overlapping_pairs(audit_st_, box_, t_end))
      if (!std::binary_search(listed.begin(), listed.end(), p, pair_order)) ++audit_found_;
  }

  // Pairs left out of the group that overlap at the end of the step: the gap test missed them. They become
  // part of the group (and their particles busy) for a redo of the step. The group's end positions go into
  // free_pos_ first (commit_group writes the same; a redo recomputes free_pos_), so the loop reads one array.
  int unforeseen_touches(double t_end) {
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
  void commit_group(std::size_t logged) {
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

  // The particles an RK4 piece advances: all (paper mode) or fast mode's busy group.
  struct StepTarget {
    ParticleState* st = nullptr;
    std::vector<ContactPair>* pairs = nullptr;
    const Vec3Array* acc0 = nullptr;  // gravity expansion rows of these particles (null without gravity)
    const Vec3Array* jerk = nullptr;
    const std::vector<std::uint32_t>* members = nullptr;  // global index of each row; null: rows are global
    std::uint32_t global(std::uint32_t i) const { return members ? (*members)[i] : i; }
  };
  StepTarget whole_target() {
    if constexpr (Gravity::enabled) return {&st_, &neighbours_.pairs, &gravity_.acc0, &gravity_.jerk, nullptr};
    return {&st_, &neighbours_.pairs, nullptr, nullptr, nullptr};
  }

  // The busy particles and their pairs. Of the pairs that may touch within the step (candidates), RK4 sees
  // those within paper mode's skin (pairs), refiltered when the group's paths could have closed it: paper
  // mode's own Verlet rule, so an aggregate costs what it costs there.
  struct BusyGroup {
    ParticleState st;
    std::vector<ContactPair> candidates;    // local indices, with contact history
    std::vector<std::size_t> candidate_of;  // each one's place in the neighbour list
    std::vector<ContactPair> pairs;         // the candidates within the inner skin
    std::vector<std::size_t> pair_of;       // each one's place among the candidates
    Vec3Array acc0, jerk;                   // their gravity rows
    std::vector<std::uint32_t> members;     // global index of each row, ascending
    PathShares moved;                       // per row, since its candidates were last filtered (reach inner_reach_)
    std::vector<std::uint8_t> stale;        // per row: filter its candidates now
    std::vector<std::uint8_t> in_pairs;     // per candidate: among pairs
  };

  void check_finite() const {
    for (Eigen::Index i = 0; i < st_.size(); ++i)
      if (!st_.pos.row(i).allFinite() || !st_.vel.row(i).allFinite() || !st_.spin.row(i).allFinite())
        unstable(i);
  }
  // Fast mode moves a particle exactly however fast it is: one that left the box by more than 2^26 of its sides
  // in a step can no longer be wrapped to a meaningful image (n L and n s lose its position's digits), which is
  // where paper mode's RK4 has long overflowed.
  void check_escaped() const {
    const double far = 67108864.0 * box_.L;
    for (Eigen::Index i = 0; i < st_.size(); ++i)
      if (!(std::abs(st_.pos(i, 0)) < far) || !(std::abs(st_.pos(i, 1)) < far)) unstable(i);
  }
  [[noreturn]] void unstable(Eigen::Index i) const {
    throw std::runtime_error("the state became non-finite by t = " + std::to_string(time() / setup_.period) +
                             " orbits (step " + std::to_string(step_) + "): particle " + std::to_string(i) +
                             "; the scene is numerically unstable (check impacts.omega0_over_omega, "
                             "steps_per_impact and the initial particles)");
  }

  Setup setup_;
  ShearingBox box_;
  ParticleState st_;
  Frame frame_;
  Gravity gravity_;
  Restitution restitution_;
  Friction friction_;
  NeighbourList neighbours_;
  Counters counters_;
  std::int64_t step_ = 0;
  bool gravity_stale_ = true;  // refresh at the next step whatever its index
  double omega0_sq_ = 0;
  Vec3Array ps_, vs_, ws_, acc1_, acc_, dw_, dw1_, sum_v_, sum_a_, sum_w_;  // RK4 stage buffers, allocated once
  std::vector<std::size_t> new_pending_;  // target pairs first met in the current trial (or deferred) stages
  std::vector<ImpactEvent> impact_log_;   // onsets since the last drain_impacts()
  std::vector<Overlap> overlaps_;         // add_contact_forces' scratch
  std::vector<PairPath> onset_paths_;     // rk4_onset: each newly met pair's path and bodies over the step
  std::vector<PairBodies> onset_bodies_;
  std::vector<double> committed_d2_;      // m², each target pair's d² at the last piece start
  std::vector<std::uint32_t> near_pairs_;  // the target pairs within reach + near_gap_ at the last piece start
  double near_time_ = 0.0, near_gap_ = 0.0;  // s, m
  StepTarget target_ = whole_target();
  // Fast mode's scratch, allocated once and resized per step.
  BusyGroup group_;
  std::vector<std::uint8_t> busy_, touch_;
  std::vector<std::size_t> touching_;                        // the listed pairs the gap test's first pass keeps
  std::vector<std::uint32_t> local_;                         // row of each busy particle in the group
  // Per listed pair: its straight path's closest gap (m; NaN: not evaluated), curving (m), contact speed (m s^-1).
  std::vector<double> gap_, curving_, contact_speed_;
  std::vector<double> separation_sq_;                        // m², per listed pair
  std::vector<double> dv_, direct_dv_, path_, group_speed_;  // m s^-1, m s^-1, m, m s^-1
  Vec3Array forcing_, forcing_rate_, base_acc_, free_pos_, free_vel_, free_spin_;
  double fastest_free_ = 0.0;                                // m s^-1
  std::int64_t paper_until_ = -1;                             // fast mode takes paper steps before this step
  std::int64_t paper_span_ = paper_intervals_min;              // gravity intervals of the next paper span
  std::int64_t substep_ = 0;                                 // RK4 step of the busy group within the fast step
  double inner_skin_ = 0.0, inner_reach_ = 0.0;              // m, paper mode's skin and 2 r_max + it
  bool audit_ = false;                                       // set_audit
  std::vector<std::uint8_t> audit_seen_;                     // per listed pair: counted in this attempt
  std::int64_t audit_found_ = 0;                             // pairs counted in this attempt
  Vec3Array audit_pos_;                                      // m, every particle at the audited time
  ParticleState audit_st_;                                   // every particle at the attempt's end (audit_list)
};

}  // namespace ringsim
