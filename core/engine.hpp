#pragma once
// The engine: RK4 at a fixed step over Hill's equations, impacts and (policy) self-gravity.
// Paper mode of Karjalainen & Salo (2004): every particle every step, gravity refreshed every ΔT.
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
#include "gravity.hpp"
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
    neighbours_.skin = 0.5 * st_.radius.mean();
    neighbours_.reach_max = 2.0 * st_.radius.maxCoeff() + neighbours_.skin;
    omega0_sq_ = setup_.omega0 * setup_.omega0;
  }

  void advance(std::int64_t steps) override {
    const auto start = std::chrono::steady_clock::now();
    for (std::int64_t k = 0; k < steps; ++k) {
      step();
      if (step_ % finite_check_interval == 0 || k + 1 == steps) check_finite();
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
      add_contact_forces(neighbours_, st_, st_.pos, st_.vel, st_.spin, box_, box_.offset(time()), frame_.frame_spin(),
                         omega0_sq_, restitution_, friction_, Stage::probe, acc, dspin, work);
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
    std::sort(neighbours_.pairs.begin(), neighbours_.pairs.end(),
              [](const auto& a, const auto& b) { return a.i != b.i ? a.i < b.i : a.j < b.j; });
    neighbours_.valid = false;
    impact_log_ = c.impacts;
    counters_ = c.counters;
  }

  std::vector<ImpactEvent> drain_impacts() override {
    std::vector<ImpactEvent> out;
    out.swap(impact_log_);
    return out;
  }

  void gravity_field(Vec3Array& acc, Vec3Array& jerk) override {
    acc.setZero(st_.size(), 3);
    jerk.setZero(st_.size(), 3);
    if constexpr (Gravity::enabled) direct_gravity(st_, box_, time(), gravity_.r_grav, true, gravity_.scratch, acc, jerk);
  }

 private:
  static constexpr std::int64_t finite_check_interval = 256;
  static constexpr int max_onset_splits = 4;    // per step; later onsets in it are taken as they come
  static constexpr double onset_margin = 1e-7;  // dt: a first piece ends this far past the touch
  static constexpr double onset_accept = 1e-6;  // dt: a touch this close to a piece start needs no split

  void ensure_neighbours() {
    if (!neighbours_.valid) {
      check_finite();  // the cell grid needs finite coordinates
      neighbours_.rebuild(st_, box_, time());
      ++counters_.neighbour_rebuilds;
    }
  }

  void refresh_gravity(double t) {
    if constexpr (Gravity::enabled) {
      counters_.gravity_pair_evaluations +=
          direct_gravity(st_, box_, t, gravity_.r_grav, gravity_.linear, gravity_.scratch, gravity_.acc0, gravity_.jerk);
      gravity_.t0 = t;
      gravity_stale_ = false;
      ++counters_.gravity_refreshes;
    }
  }

  // Right-hand side at (p, v, w, t): acceleration into acc, spin derivative into dw_.
  void evaluate(const Vec3Array& p, const Vec3Array& v, const Vec3Array& w, double t, Stage stage, Vec3Array& acc) {
    acc.setZero();
    frame_.add_acceleration(p, v, acc);
    if constexpr (Gravity::enabled) {
      acc += gravity_.acc0;
      if (gravity_.linear) acc += (t - gravity_.t0) * gravity_.jerk;
    }
    if constexpr (Friction::spins) {
      dw_.setZero();
      frame_.add_spin_rotation(w, dw_);
    }
    ContactWork work;
    work.new_pending = &new_pending_;
    work.impacts = &impact_log_;
    add_contact_forces(neighbours_, st_, p, v, w, box_, box_.offset(t), frame_.frame_spin(), omega0_sq_, restitution_,
                       friction_, stage, acc, dw_, work);
    counters_.contact_pair_evaluations += work.pair_evaluations;
    counters_.impacts += work.onsets;
    if (work.max_overlap > counters_.max_overlap) {
      counters_.max_overlap = work.max_overlap;
      counters_.max_overlap_i = work.max_overlap_i;
      counters_.max_overlap_j = work.max_overlap_j;
      counters_.max_overlap_step = step_;
    }
    counters_.max_onset_speed = std::max(counters_.max_onset_speed, work.max_onset_speed);
  }

  // One step of dt. A contact that starts inside a step turns its damping force on at once
  // (βξ̇ jumps from 0 to 2γMv_n), and RK4 across that jump misses up to ~15 % of ε_n at 50 steps
  // per impact. So a step is split at the earliest touch found in its trial stages: a first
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
    double left = h;
    for (int split = 0;; ++split) {
      const double onset = rk4(t, left, Stage::trial, split < max_onset_splits);
      if (!(onset < left)) break;
      const double piece = std::min(onset + onset_margin * h, left);
      rk4(t, piece, Stage::pre_onset, false, true);  // the state at t is the one rk4 just evaluated
      t += piece;
      left -= piece;
      ++counters_.onset_splits;
      if (left <= 0.0) break;
    }
    ++step_;
    ++counters_.steps;
    box_.wrap(st_, time());
    neighbours_.advance(st_, frame_.shear_rate(), h, time());
  }

  // RK4 over [t, t + h] with `stage` for stages 2-4. With `locate`, a damped contact predicted
  // from the pairs' motion at t, or first met in the trial stages, makes it return the time (from
  // t) of the earliest such touch and leave the state as it was; otherwise the state is advanced
  // and it returns +inf. `reuse_first`: the state has not changed since the last call evaluated
  // it, so its first stage (acc1_, dw1_) is taken as it is.
  double rk4(double t, double h, Stage stage, bool locate, bool reuse_first = false) {
    new_pending_.clear();
    if (!reuse_first) {
      evaluate(st_.pos, st_.vel, st_.spin, t, Stage::commit, acc1_);
      if constexpr (Friction::spins) dw1_ = dw_;
    }
    if (locate) {
      const double predicted = predicted_onset(t, h);
      if (predicted < h) return predicted;  // three stages saved on the way to the split
    }
    sum_v_ = st_.vel;
    sum_a_ = acc1_;
    ps_ = st_.pos + (0.5 * h) * st_.vel;
    vs_ = st_.vel + (0.5 * h) * acc1_;
    if constexpr (Friction::spins) {
      sum_w_ = dw1_;
      ws_ = st_.spin + (0.5 * h) * dw1_;
    }

    evaluate(ps_, vs_, ws_, t + 0.5 * h, stage, acc_);
    sum_v_ += 2.0 * vs_;
    sum_a_ += 2.0 * acc_;
    ps_ = st_.pos + (0.5 * h) * vs_;
    vs_ = st_.vel + (0.5 * h) * acc_;
    if constexpr (Friction::spins) {
      sum_w_ += 2.0 * dw_;
      ws_ = st_.spin + (0.5 * h) * dw_;
    }

    evaluate(ps_, vs_, ws_, t + 0.5 * h, stage, acc_);
    sum_v_ += 2.0 * vs_;
    sum_a_ += 2.0 * acc_;
    ps_ = st_.pos + h * vs_;
    vs_ = st_.vel + h * acc_;
    if constexpr (Friction::spins) {
      sum_w_ += 2.0 * dw_;
      ws_ = st_.spin + h * dw_;
    }

    evaluate(ps_, vs_, ws_, t + h, stage, acc_);
    if (locate && !new_pending_.empty()) {
      const double onset = earliest_onset(t, h);
      if (onset < h) {
        for (auto k : new_pending_) neighbours_.pairs[k].pending = false;
        return onset;
      }
    }
    sum_v_ += vs_;
    sum_a_ += acc_;
    st_.pos += (h / 6.0) * sum_v_;
    st_.vel += (h / 6.0) * sum_a_;
    if constexpr (Friction::spins) {
      sum_w_ += dw_;
      st_.spin += (h / 6.0) * sum_w_;
    }
    return std::numeric_limits<double>::infinity();
  }

  // A pair's nearest-image separation, relative velocity and first-stage relative acceleration at the
  // piece start (shear offset sh), and the distance at which it touches.
  struct PairMotion {
    Vec3 r0, v0, a0;
    double reach;
  };
  PairMotion motion_of(const ContactPair& p, double sh) const {
    double dx = st_.pos(p.i, 0) - st_.pos(p.j, 0), dy = st_.pos(p.i, 1) - st_.pos(p.j, 1);
    double dvy = st_.vel(p.i, 1) - st_.vel(p.j, 1);
    box_.nearest(sh, dx, dy, dvy);
    return {Vec3(dx, dy, st_.pos(p.i, 2) - st_.pos(p.j, 2)),
            Vec3(st_.vel(p.i, 0) - st_.vel(p.j, 0), dvy, st_.vel(p.i, 2) - st_.vel(p.j, 2)),
            (acc1_.row(p.i) - acc1_.row(p.j)).transpose(), st_.radius(p.i) + st_.radius(p.j)};
  }

  // Earliest first touch among the newly met damped pairs, from their motion at t to second order
  // (R0 + V0 s + A0 s²/2, A0 without their own contact force); +inf if none lies past the
  // first onset_accept·dt of the piece (a touch that close to its start costs nothing to take).
  double earliest_onset(double t, double h) const {
    const double sh = box_.offset(t);
    double earliest = std::numeric_limits<double>::infinity();
    for (auto k : new_pending_) {
      const auto& p = neighbours_.pairs[k];
      if (p.gamma == 0.0) continue;  // an elastic contact's force starts at zero: nothing jumps
      const PairMotion m = motion_of(p, sh);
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
    const double sh = box_.offset(t);
    double earliest = std::numeric_limits<double>::infinity();
    for (const auto& p : neighbours_.pairs) {
      if (p.active) continue;
      const PairMotion m = motion_of(p, sh);
      const double horizon = std::min(h, earliest);
      if (m.r0.norm() - m.reach > m.v0.norm() * horizon + 0.5 * m.a0.norm() * horizon * horizon) continue;
      const double s = first_touch(m.r0, m.v0, m.a0, m.reach, horizon);
      if (!(s < earliest)) continue;
      const Vec3 r = m.r0 + s * m.v0 + (0.5 * s * s) * m.a0;
      const double vn = (m.v0 + s * m.a0).dot(r) / r.norm();
      if (restitution_.gamma_at_onset(-vn) == 0.0) continue;
      earliest = s;
    }
    return earliest > onset_accept * setup_.dt ? earliest : std::numeric_limits<double>::infinity();
  }

  void check_finite() const {
    for (Eigen::Index i = 0; i < st_.size(); ++i)
      if (!st_.pos.row(i).allFinite() || !st_.vel.row(i).allFinite() || !st_.spin.row(i).allFinite())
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
  std::vector<std::size_t> new_pending_;  // neighbour-list pairs first met in the current trial stages
  std::vector<ImpactEvent> impact_log_;   // onsets since the last drain_impacts()
};

}  // namespace ringsim
