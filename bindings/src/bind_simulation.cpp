// The simulation object: state as NumPy views (no copies), counters, stepping without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <time.h>

#include <algorithm>
#include <chrono>
#include <limits>
#include <optional>
#include <stdexcept>
#include <vector>

#include "bindings.hpp"
#include "simulation.hpp"

namespace py = pybind11;

namespace ringsim::bindings {

py::dict derived_dict(const Setup& s);
py::dict time_gravity(Simulation& s, int batches, double min_seconds);

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
using F64 = Array;
using F32 = py::array_t<float, py::array::c_style | py::array::forcecast>;
using U32 = py::array_t<std::uint32_t, py::array::c_style | py::array::forcecast>;

std::vector<double> flat(const Array& a) { return std::vector<double>(a.data(), a.data() + a.size()); }

std::unique_ptr<Simulation> create(const SceneConfig& c, std::optional<Array> positions, std::optional<Array> velocities,
                                   std::optional<Array> radii, std::optional<Array> spins) {
  if (!positions && !velocities && !radii && !spins) return make_simulation(c);
  if (!positions || !velocities || !radii)
    throw std::invalid_argument("initial particles need positions, velocities and radii together (spins optional)");
  InitialParticles p{flat(*positions), flat(*velocities), flat(*radii), spins ? flat(*spins) : std::vector<double>{}};
  return make_simulation(c, &p);
}

py::dict counters_dict(const Counters& c) {
  py::dict d;
  d["steps"] = c.steps;
  d["impacts"] = c.impacts;
  d["contacts"] = c.contacts;
  d["contact_pair_evaluations"] = c.contact_pair_evaluations;
  d["gravity_pair_evaluations"] = c.gravity_pair_evaluations;
  d["gravity_refreshes"] = c.gravity_refreshes;
  d["neighbour_rebuilds"] = c.neighbour_rebuilds;
  d["neighbour_refreshes"] = c.neighbour_refreshes;
  d["onset_splits"] = c.onset_splits;
  d["onset_catch_ups"] = c.onset_catch_ups;
  d["max_overlap"] = c.max_overlap;
  d["max_overlap_i"] = c.max_overlap_i;
  d["max_overlap_j"] = c.max_overlap_j;
  d["max_overlap_step"] = c.max_overlap_step;
  d["max_onset_speed"] = c.max_onset_speed;
  d["deep_onsets"] = c.deep_onsets;
  d["busy_particle_steps"] = c.busy_particle_steps;
  d["free_particle_steps"] = c.free_particle_steps;
  d["fast_steps"] = c.fast_steps;
  d["fast_redos"] = c.fast_redos;
  d["let_go_touches"] = c.let_go_touches;
  d["missed_contacts"] = c.missed_contacts;
  d["wall_seconds"] = c.wall_seconds;
  return d;
}

Counters counters_from(const py::dict& d) {
  Counters c;
  auto i64 = [&](const char* k) { return d[k].cast<std::int64_t>(); };
  auto f64 = [&](const char* k) { return d[k].cast<double>(); };
  c.steps = i64("steps");
  c.impacts = i64("impacts");
  c.contacts = i64("contacts");
  c.contact_pair_evaluations = i64("contact_pair_evaluations");
  c.gravity_pair_evaluations = i64("gravity_pair_evaluations");
  c.gravity_refreshes = i64("gravity_refreshes");
  c.neighbour_rebuilds = i64("neighbour_rebuilds");
  c.onset_splits = i64("onset_splits");
  c.max_overlap = f64("max_overlap");
  c.max_overlap_i = i64("max_overlap_i");
  c.max_overlap_j = i64("max_overlap_j");
  c.max_overlap_step = i64("max_overlap_step");
  c.max_onset_speed = f64("max_onset_speed");
  c.wall_seconds = f64("wall_seconds");
  // Absent from checkpoints written before fast mode existed.
  auto i64_or_zero = [&](const char* k) { return d.contains(k) ? i64(k) : std::int64_t{0}; };
  c.deep_onsets = i64_or_zero("deep_onsets");
  c.onset_catch_ups = i64_or_zero("onset_catch_ups");
  c.neighbour_refreshes = i64_or_zero("neighbour_refreshes");
  c.busy_particle_steps = i64_or_zero("busy_particle_steps");
  c.free_particle_steps = i64_or_zero("free_particle_steps");
  c.fast_steps = i64_or_zero("fast_steps");
  c.fast_redos = i64_or_zero("fast_redos");
  c.let_go_touches = i64_or_zero("let_go_touches");
  c.missed_contacts = i64_or_zero("missed_contacts");
  return c;
}

py::tuple impact_arrays(const std::vector<ImpactEvent>& events) {
  const auto n = static_cast<py::ssize_t>(events.size());
  py::array_t<std::uint32_t> i(n), j(n);
  py::array_t<double> speed(n), relative(n), gap(n);
  py::array_t<bool> impact(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    const auto& e = events[static_cast<std::size_t>(k)];
    i.mutable_at(k) = e.i;
    j.mutable_at(k) = e.j;
    speed.mutable_at(k) = e.speed;
    relative.mutable_at(k) = e.relative_speed;
    gap.mutable_at(k) = e.gap;
    impact.mutable_at(k) = e.impact;
  }
  return py::make_tuple(i, j, speed, relative, gap, impact);
}

// A checkpoint as a dict of NumPy arrays and numbers (what the Python side stores).
py::dict checkpoint_dict(const Checkpoint& c) {
  py::dict d;
  d["step"] = c.step;
  d["positions"] = c.pos;
  d["velocities"] = c.vel;
  d["spins"] = c.spin;
  const auto n = static_cast<py::ssize_t>(c.contacts.size());
  py::array_t<std::uint32_t> pairs({n, static_cast<py::ssize_t>(2)});
  py::array_t<double> gamma(n);
  py::array_t<std::uint8_t> flags({n, static_cast<py::ssize_t>(3)});
  py::array_t<float> onset_speed(n), widest(n);
  for (py::ssize_t k = 0; k < n; ++k) {
    const auto& p = c.contacts[static_cast<std::size_t>(k)];
    pairs.mutable_at(k, 0) = p.i;
    pairs.mutable_at(k, 1) = p.j;
    gamma.mutable_at(k) = p.gamma;
    flags.mutable_at(k, 0) = p.active;
    flags.mutable_at(k, 1) = p.pending;
    flags.mutable_at(k, 2) = p.bound;
    onset_speed.mutable_at(k) = p.onset_speed;
    widest.mutable_at(k) = p.widest_d2;
  }
  d["contact_pairs"] = pairs;
  d["contact_widest_d2"] = widest;
  d["contact_onset_speed"] = onset_speed;
  d["contact_gamma"] = gamma;
  d["contact_flags"] = flags;
  d["gravity_valid"] = c.gravity_valid;
  d["gravity_t0"] = c.gravity_t0;
  d["gravity_acc"] = c.gravity_acc;
  d["gravity_jerk"] = c.gravity_jerk;
  const auto impacts = impact_arrays(c.impacts);
  d["impact_i"] = impacts[0];
  d["impact_j"] = impacts[1];
  d["impact_speed"] = impacts[2];
  d["impact_relative_speed"] = impacts[3];
  d["impact_gap"] = impacts[4];
  d["impact_begins"] = impacts[5];
  d["paper_until"] = c.paper_until;
  d["paper_span"] = c.paper_span;
  d["counters"] = counters_dict(c.counters);
  return d;
}

Checkpoint checkpoint_from(const py::dict& d) {
  Checkpoint c;
  c.step = d["step"].cast<std::int64_t>();
  c.pos = d["positions"].cast<Vec3Array>();
  c.vel = d["velocities"].cast<Vec3Array>();
  c.spin = d["spins"].cast<Vec3Array>();
  const auto pairs = d["contact_pairs"].cast<U32>();
  const auto gamma = d["contact_gamma"].cast<F64>();
  const auto flags = d["contact_flags"].cast<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>();
  const auto n = gamma.size();
  if (pairs.ndim() != 2 || pairs.shape(0) != n || pairs.shape(1) != 2 || flags.ndim() != 2 || flags.shape(0) != n ||
      flags.shape(1) != 3)
    throw std::invalid_argument("checkpoint contact arrays have inconsistent shapes");
  const auto onset_speed = d["contact_onset_speed"].cast<F32>();
  const auto widest = d["contact_widest_d2"].cast<F32>();
  if (onset_speed.size() != n || widest.size() != n)
    throw std::invalid_argument("checkpoint contact arrays have inconsistent shapes");
  for (py::ssize_t k = 0; k < n; ++k) {
    ContactPair p;
    p.i = pairs.at(k, 0);
    p.j = pairs.at(k, 1);
    p.gamma = gamma.at(k);
    p.active = flags.at(k, 0) != 0;
    p.pending = flags.at(k, 1) != 0;
    p.bound = flags.at(k, 2) != 0;
    p.onset_speed = onset_speed.at(k);
    p.widest_d2 = widest.at(k);
    c.contacts.push_back(p);
  }
  c.gravity_valid = d["gravity_valid"].cast<bool>();
  c.gravity_t0 = d["gravity_t0"].cast<double>();
  c.gravity_acc = d["gravity_acc"].cast<Vec3Array>();
  c.gravity_jerk = d["gravity_jerk"].cast<Vec3Array>();
  const auto ii = d["impact_i"].cast<U32>();
  const auto jj = d["impact_j"].cast<U32>();
  const auto sp = d["impact_speed"].cast<F64>();
  const auto rel = d["impact_relative_speed"].cast<F64>();
  const auto gap = d["impact_gap"].cast<F64>();
  const auto begins = d["impact_begins"].cast<py::array_t<bool, py::array::c_style | py::array::forcecast>>();
  const auto m = sp.size();
  if (ii.size() != m || jj.size() != m || rel.size() != m || gap.size() != m || begins.size() != m)
    throw std::invalid_argument("checkpoint impact arrays have inconsistent lengths");
  for (py::ssize_t k = 0; k < m; ++k)
    c.impacts.push_back({ii.at(k), jj.at(k), sp.at(k), rel.at(k), gap.at(k), begins.at(k)});
  c.counters = counters_from(d["counters"].cast<py::dict>());
  // absent from checkpoints of earlier versions: Checkpoint's defaults (a fast step first, the shortest paper span)
  if (d.contains("paper_until")) c.paper_until = d["paper_until"].cast<std::int64_t>();
  if (d.contains("paper_span")) c.paper_span = d["paper_span"].cast<std::int64_t>();
  return c;
}

// Long runs go in chunks without the GIL, checking for Ctrl-C between chunks.
void advance(Simulation& sim, std::int64_t steps) {
  if (steps < 0) throw std::invalid_argument("steps = " + std::to_string(steps) + " is not allowed: must be >= 0");
  constexpr std::int64_t chunk = 2000;
  while (steps > 0) {
    const std::int64_t now = std::min(chunk, steps);
    {
      py::gil_scoped_release release;
      sim.advance(now);
    }
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    steps -= now;
  }
}

}  // namespace

void export_simulation(py::module_& m) {
  py::class_<Simulation>(m, "Simulation")
      .def(py::init(&create), py::arg("config"), py::arg("positions") = py::none(), py::arg("velocities") = py::none(),
           py::arg("radii") = py::none(), py::arg("spins") = py::none(),
           "Builds a simulation of a scene; particles drawn from the seed unless given (N×3 arrays, SI).")
      .def("advance", &advance, py::arg("steps"), "Advances by a number of RK4 steps.")
      .def_property_readonly("positions", [](const Simulation& s) -> const Vec3Array& { return s.state().pos; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("velocities", [](const Simulation& s) -> const Vec3Array& { return s.state().vel; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("spins", [](const Simulation& s) -> const Vec3Array& { return s.state().spin; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("radii", [](const Simulation& s) -> const Eigen::VectorXd& { return s.state().radius; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("masses", [](const Simulation& s) -> const Eigen::VectorXd& { return s.state().mass; },
                             py::return_value_policy::reference_internal)
      .def_property_readonly("time", &Simulation::time, "Simulated time, s.")
      .def_property_readonly("step", &Simulation::step_index)
      .def_property_readonly("counters", [](const Simulation& s) { return counters_dict(s.counters()); })
      .def_property("audit", &Simulation::audit, &Simulation::set_audit,
                    "Fast mode's audit: counts the pairs the gap test let go that overlap after an RK4 step of a fast "
                    "step, or outside the neighbour list at its end (counters let_go_touches, missed_contacts: those "
                    "of the steps kept); off by default.")
      .def_property_readonly("derived", [](const Simulation& s) { return derived_dict(s.setup()); })
      .def("energy", &Simulation::energy, "Energy integral (A.1), J.")
      .def(
          "checkpoint", [](const Simulation& s) { return checkpoint_dict(s.checkpoint()); },
          "The full state to continue from (particles, contact history, gravity expansion, counters).")
      .def(
          "restore", [](Simulation& s, const py::dict& d) { s.restore(checkpoint_from(d)); }, py::arg("checkpoint"),
          "Continues from checkpoint(); the same scene is required.")
      .def(
          "drain_impacts", [](Simulation& s) { return impact_arrays(s.drain_impacts()); },
          "(i, j, normal speed m/s, relative speed m/s, widest gap m, begins an impact) of the contact onsets since the "
          "last call.")
      .def(
          "set_state",
          [](Simulation& s, const Vec3Array& pos, const Vec3Array& vel, std::optional<Vec3Array> spin) {
            const auto n = s.state().size();
            auto check = [n](const Vec3Array& a, const char* name) {
              if (a.rows() != n)
                throw std::invalid_argument(std::string(name) + " has " + std::to_string(a.rows()) +
                                            " rows: must have one row per particle (" + std::to_string(n) + ")");
              if (!a.allFinite()) throw std::invalid_argument(std::string(name) + " must be finite");
            };
            check(pos, "positions");
            check(vel, "velocities");
            const Vec3Array w = spin ? *spin : Vec3Array::Zero(n, 3);
            check(w, "spins");
            s.set_state(pos, vel, w);
          },
          py::arg("positions"), py::arg("velocities"), py::arg("spins") = py::none(),
          "Replaces the state at the current time (N×3, SI); contact history restarts.")
      .def(
          "probe_acceleration",
          [](Simulation& s, bool frame, bool gravity, bool contacts) {
            Vec3Array acc, dspin;
            s.probe_acceleration(ForceTerms{frame, gravity, contacts}, acc, dspin);
            return py::make_tuple(acc, dspin);
          },
          py::arg("frame") = true, py::arg("gravity") = true, py::arg("contacts") = true,
          "(acceleration m/s^2, spin derivative rad/s^2) at the current state; contact history untouched.")
      .def(
          "gravity_field",
          [](Simulation& s) {
            Vec3Array acc, jerk;
            s.gravity_field(acc, jerk);
            return py::make_tuple(acc, jerk);
          },
          "(acceleration m/s^2, jerk m/s^3) of self-gravity at the current state.")
      .def("time_gravity", &time_gravity, py::arg("batches") = 15, py::arg("min_seconds") = 0.003,
           "The gravity refresh timed as ../shared/limit's reference kernels are: refreshes of the current state in "
           "batches of at least min_seconds of this thread's CPU time, the minimum over batches per refresh "
           "(thread_seconds) beside the median wall time (wall_seconds), and the pairs one refresh examines.");
}

namespace {

double thread_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

}  // namespace

// Thread CPU time excludes the intervals another job holds the core (the machines are shared); the minimum over
// batches is the least disturbed one.
py::dict time_gravity(Simulation& s, int batches, double min_seconds) {
  if (batches < 1 || !(min_seconds > 0.0) || min_seconds > 60.0)
    throw std::invalid_argument("time_gravity: batches must be >= 1 and min_seconds within (0, 60]");
  Vec3Array acc, jerk;
  const std::int64_t pairs = s.gravity_field(acc, jerk);  // sizes the scratch and sorts the rows, as a run has
  int reps = 1;
  for (;;) {  // refreshes per batch: at least min_seconds of CPU time
    const double t0 = thread_seconds();
    for (int r = 0; r < reps; ++r) s.gravity_field(acc, jerk);
    if (thread_seconds() - t0 >= min_seconds || reps >= (1 << 20)) break;
    reps *= 2;
  }
  double best = std::numeric_limits<double>::infinity();
  std::vector<double> wall;
  for (int b = 0; b < batches; ++b) {
    const auto w0 = std::chrono::steady_clock::now();
    const double t0 = thread_seconds();
    for (int r = 0; r < reps; ++r) s.gravity_field(acc, jerk);
    best = std::min(best, (thread_seconds() - t0) / reps);
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() / reps);
  }
  std::nth_element(wall.begin(), wall.begin() + static_cast<std::ptrdiff_t>(wall.size() / 2), wall.end());
  py::dict out;
  out["thread_seconds"] = best;
  out["wall_seconds"] = wall[wall.size() / 2];
  out["pairs"] = pairs;
  out["refreshes_per_batch"] = reps;
  out["batches"] = batches;
  return out;
}

}  // namespace ringsim::bindings
