// Free functions of the physics, bound for analysis and tests.
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "gravity.hpp"
#include "restitution.hpp"
#include "scene.hpp"
#include "units.hpp"

namespace py = pybind11;

namespace ringsim::bindings {

void export_physics(py::module_& m) {
  m.attr("G") = units::G;
  m.attr("SATURN_GM") = units::saturn_gm;
  m.def(
      "clipped_dashpot",
      [](double g) {
        const auto r = clipped_dashpot(g);
        return py::make_tuple(r.eps, r.duration);
      },
      py::arg("g"),
      "Free two-body impact of the clipped linear spring-dashpot with damping ratio g = γ/ω0:\n"
      "returns (ε_n, contact duration in units of 1/ω0).");
  m.def("damping_for_restitution", &damping_for_restitution, py::arg("eps"),
        "Damping ratio g = γ/ω0 that gives the normal restitution eps ∈ (0, 1].");
  m.def(
      "bridges_eps",
      [](double v_n, double v_c, double exponent, double floor) { return BridgesLaw{v_c, exponent, floor}.eps(v_n); },
      py::arg("v_n"), py::arg("v_c") = 7.7e-5, py::arg("exponent") = -0.234, py::arg("floor") = 0.25,
      "Bridges et al. restitution law, eq. (19); speeds in m/s.");
  m.def("gravity_instruction_set", &gravity_instruction_set,
        "The instruction set of the gravity pair loop on this CPU: 'avx512', 'avx2' or 'base'.");
  m.def("hill_r_p", &hill_r_p, py::arg("planet_gm"), py::arg("a_km"), py::arg("r1"), py::arg("r2"), py::arg("density"),
        "r_p = (r1 + r2)/R_Hill of eqs. (4)-(5); radii in m, density in kg/m^3.");
}

}  // namespace ringsim::bindings
