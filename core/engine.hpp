#pragma once
// The engine: RK4 at a fixed step over Hill's equations, impacts and (policy) self-gravity.
// Paper mode of Karjalainen & Salo (2004): every particle every step, gravity refreshed every ΔT.
// Fast mode (the same equations): over each gravity interval ΔT the particles that cannot touch anything
// (gap_test.hpp) move in one exact step of Hill's equations under gravity's linear expansion
// (Frame::free_step); only the others, the busy group, are sub-stepped by the same RK4 as paper mode.
//
// Policies (chosen once per scene by make_simulation):
//   Frame       HillFrame | InertialFrame      external field, shear of the box (frame.hpp)
//   Gravity     NoGravity | DirectGravity      self-gravity, O(N²) per refresh (gravity_policy.hpp)
//   Restitution ConstantRestitution | BridgesRestitution (restitution.hpp)
//   Friction    NoFriction | CoulombFriction   spins integrated only with friction (friction.hpp)
// A policy that is off compiles to nothing in the step.
//
// This file holds the class: the Simulation interface, the upkeep both steppings share (neighbour list, gravity
// refresh, finiteness) and the state. Its other members are defined one concern a file: rk4_stepping.hpp (paper
// mode's RK4 and its onset variants), fast_stepping.hpp (fast mode), engine_checkpoint.hpp (checkpoint and
// restore); fast mode's audit keeps its own state and counts (fast_audit.hpp).

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "box.hpp"
#include "contacts.hpp"
#include "fast_audit.hpp"
#include "frame.hpp"
#include "gap_test.hpp"
#include "gravity_policy.hpp"
#include "onset.hpp"
#include "simulation.hpp"
#include "units.hpp"

namespace ringsim {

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

  // engine_checkpoint.hpp
  Checkpoint checkpoint() const override;
  void restore(const Checkpoint& c) override;

  std::vector<ImpactEvent> drain_impacts() override {
    std::vector<ImpactEvent> out;
    out.swap(impact_log_);
    return out;
  }

  void set_audit(bool on) override { audit_.on = on; }
  bool audit() const override { return audit_.on; }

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

  // ---- paper mode's RK4 and its variants (rk4_stepping.hpp) ------------------------------------------------
  void evaluate(const Vec3Array& p, const Vec3Array& v, const Vec3Array& w, double t, Stage stage, Vec3Array& acc);
  void near_subset(const Vec3Array& p, double t, Stage stage, ContactWork& work);
  void step();
  void split_step(double t, double h);
  double rk4(double t, double h, Stage stage, bool locate, bool reuse_first = false);
  void begin_catch_up(double t, double h);
  void catch_up_onsets(double t_end);
  double earliest_onset(double t, double h) const;
  double predicted_onset(double t, double h) const;

  // A pair's nearest-image separation, relative velocity and first-stage relative acceleration at the
  // piece start (shear offset sh), and the distance at which it touches.
  struct PairMotion {
    Vec3 r0, v0, a0;
    double reach;
  };
  PairMotion motion_of(const ParticleState& st, const Vec3Array& acc, const ContactPair& p, double sh) const;
  double separation_sq(const ParticleState& st, const ContactPair& p, double sh) const;
  static double fastest_drift(const ParticleState& st, double shear);
  // Particle k's velocity relative to the shear flow ẏ = −shear x (its own motion, what closes gaps).
  static Vec3 drift(const ParticleState& st, Eigen::Index k, double shear) {
    return Vec3(st.vel(k, 0), st.vel(k, 1) + shear * st.pos(k, 0), st.vel(k, 2));
  }
  // The largest row norm of a (its unit), 0 for no rows.
  static double largest_row(const Vec3Array& a) {
    return a.rows() ? std::sqrt(a.rowwise().squaredNorm().maxCoeff()) : 0.0;
  }

  // ---- fast mode (fast_stepping.hpp) -----------------------------------------------------------------------
  std::int64_t fast_step(std::int64_t n);
  void base_motion(double t0);
  void classify_busy(double t0, double horizon);
  void gather_group();
  std::int64_t run_group(double t0, std::int64_t n, double room);
  void filter_group_pairs(double t);
  void refilter_group_pairs(double t, double target);
  void select_group_pairs(double t);
  void unfilter_group_pairs();
  void free_motion(double span);
  int unforeseen_touches(double t_end);
  void commit_group(std::size_t logged);

  void audit_let_go(double t0, double span);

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

  // ---- shared by both steppings --------------------------------------------------------------------------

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
  std::vector<std::uint32_t> ended_contacts_;  // scratch: the target pairs whose contact ended at a piece start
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
  FastAudit audit_;                                          // set_audit
};

}  // namespace ringsim

// The member definitions, one concern a file.
#include "engine_checkpoint.hpp"
#include "fast_stepping.hpp"
#include "rk4_stepping.hpp"
