// Free functions of the physics, bound for analysis and tests.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include "bindings.hpp"
#include "contacts.hpp"
#include "gravity.hpp"
#include "neighbours.hpp"
#include "parameters.hpp"
#include "restitution.hpp"
#include "scene.hpp"
#include "units.hpp"

namespace py = pybind11;

namespace ringsim::bindings {

void export_physics(py::module_& m) {
  m.attr("G") = units::G;
  m.attr("SATURN_GM") = units::saturn_gm;
  m.attr("IMPACT_CAPTURE_GAP") = capture_gap;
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
      py::arg("v_n"), py::arg("v_c") = ImpactConfig{}.v_c, py::arg("exponent") = ImpactConfig{}.exponent,
      py::arg("floor") = ImpactConfig{}.floor,
      "Bridges et al. restitution law, eq. (19); speeds in m/s.");
  m.def("gravity_instruction_set", &gravity_instruction_set,
        "The instruction set of the gravity pair loop on this CPU: 'avx512', 'avx2' or 'base'.");
  m.def(
      "overlapping_pairs",
      [](const Vec3Array& pos, const Eigen::VectorXd& radii, double side, double shear_offset) {
        if (radii.size() != pos.rows() || side <= 0.0)
          throw std::invalid_argument("overlapping_pairs: need N×3 positions, N radii and a box side > 0");
        ParticleState st;
        st.pos = pos;
        st.radius = radii;
        const ShearingBox box(side, 1.0);  // unit shear velocity: the offset at t = s is s
        std::vector<std::uint32_t> i, j;
        for (const auto& p : overlapping_pairs(st, box, shear_offset)) {
          i.push_back(p.i);
          j.push_back(p.j);
        }
        return py::make_tuple(py::array_t<std::uint32_t>(static_cast<py::ssize_t>(i.size()), i.data()),
                              py::array_t<std::uint32_t>(static_cast<py::ssize_t>(j.size()), j.data()));
      },
      py::arg("positions"), py::arg("radii"), py::arg("side"), py::arg("shear_offset"),
      "(i, j), i < j, of the overlapping pairs of particles in a shearing box of the given side (m) whose +L "
      "image is shifted by shear_offset (m) in y, found on a cell grid as fast mode's audit finds them.");
  m.def("hill_r_p", &hill_r_p, py::arg("planet_gm"), py::arg("a_km"), py::arg("r1"), py::arg("r2"), py::arg("density"),
        "r_p = (r1 + r2)/R_Hill of eqs. (4)-(5); radii in m, density in kg/m^3.");
}

}  // namespace ringsim::bindings
