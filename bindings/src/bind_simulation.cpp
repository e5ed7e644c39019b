// The simulation object: state as NumPy views (no copies), counters, stepping without the GIL.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <optional>

#include "bindings.hpp"
#include "simulation.hpp"

namespace py = pybind11;

namespace ringsim::bindings {

py::dict derived_dict(const Setup& s);

namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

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
  d["contact_pair_evaluations"] = c.contact_pair_evaluations;
  d["gravity_pair_evaluations"] = c.gravity_pair_evaluations;
  d["gravity_refreshes"] = c.gravity_refreshes;
  d["neighbour_rebuilds"] = c.neighbour_rebuilds;
  d["onset_splits"] = c.onset_splits;
  d["max_overlap"] = c.max_overlap;
  d["max_onset_speed"] = c.max_onset_speed;
  d["wall_seconds"] = c.wall_seconds;
  return d;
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
      .def_property_readonly("derived", [](const Simulation& s) { return derived_dict(s.setup()); })
      .def("energy", &Simulation::energy, "Energy integral (A.1), J.")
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
          "(acceleration m/s^2, jerk m/s^3) of self-gravity at the current state.");
}

}  // namespace ringsim::bindings
