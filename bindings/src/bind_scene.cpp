// Scene parameters as plain records (the Python package fills them from its dataclasses).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "bindings.hpp"
#include "scene.hpp"

namespace py = pybind11;

namespace ringsim::bindings {

py::dict derived_dict(const Setup& s) {
  const Derived& d = s.derived;
  py::dict out;
  out["Omega"] = d.omega;                        // s^-1
  out["period"] = d.period;                      // s
  out["L"] = d.L;                                // m
  out["Sigma"] = d.sigma;                        // kg m^-2
  out["r_p"] = d.r_p;                            // 1
  out["r_p_extreme"] = d.r_p_extreme;            // 1
  out["lambda_cr"] = d.lambda_cr;                // m
  out["L_over_lambda_cr"] = d.L_over_lambda_cr;  // 1
  out["v_esc"] = d.v_esc;                        // m s^-1
  out["D_clump"] = d.d_clump;                    // m
  out["omega0"] = s.omega0;                      // s^-1
  out["impact_duration"] = 3.14159265358979323846 / s.omega0;  // s, design value π/ω0
  out["dt"] = s.dt;                              // s
  out["steps_per_gravity"] = s.steps_per_gravity;
  out["steps_per_orbit"] = s.steps_per_orbit;
  out["c_init"] = s.c_init;                      // m s^-1
  return out;
}

void export_scene(py::module_& m) {
  py::class_<SizeConfig>(m, "SizeConfig")
      .def(py::init<>())
      .def_readwrite("law", &SizeConfig::law)
      .def_readwrite("radius", &SizeConfig::radius)
      .def_readwrite("r_min", &SizeConfig::r_min)
      .def_readwrite("r_max", &SizeConfig::r_max)
      .def_readwrite("q", &SizeConfig::q);
  py::class_<GravityConfig>(m, "GravityConfig")
      .def(py::init<>())
      .def_readwrite("enabled", &GravityConfig::enabled)
      .def_readwrite("r_grav", &GravityConfig::r_grav)
      .def_readwrite("dt_orbits", &GravityConfig::dt_orbits)
      .def_readwrite("expansion", &GravityConfig::expansion)
      .def_readwrite("precision", &GravityConfig::precision);
  py::class_<ImpactConfig>(m, "ImpactConfig")
      .def(py::init<>())
      .def_readwrite("omega0_over_omega", &ImpactConfig::omega0_over_omega)
      .def_readwrite("restitution", &ImpactConfig::restitution)
      .def_readwrite("eps_n", &ImpactConfig::eps_n)
      .def_readwrite("v_c", &ImpactConfig::v_c)
      .def_readwrite("exponent", &ImpactConfig::exponent)
      .def_readwrite("floor", &ImpactConfig::floor);
  py::class_<FrictionConfig>(m, "FrictionConfig")
      .def(py::init<>())
      .def_readwrite("enabled", &FrictionConfig::enabled)
      .def_readwrite("k_f", &FrictionConfig::k_f);
  py::class_<SceneConfig>(m, "SceneConfig")
      .def(py::init<>())
      .def_readwrite("planet_gm", &SceneConfig::planet_gm)
      .def_readwrite("a_km", &SceneConfig::a_km)
      .def_readwrite("n_particles", &SceneConfig::n_particles)
      .def_readwrite("density", &SceneConfig::density)
      .def_readwrite("tau", &SceneConfig::tau)
      .def_readwrite("seed", &SceneConfig::seed)
      .def_readwrite("c_init", &SceneConfig::c_init)
      .def_readwrite("frame", &SceneConfig::frame)
      .def_readwrite("steps_per_impact", &SceneConfig::steps_per_impact)
      .def_readwrite("stepping", &SceneConfig::stepping)
      .def_readwrite("integrator", &SceneConfig::integrator)
      .def_readwrite("sizes", &SceneConfig::sizes)
      .def_readwrite("gravity", &SceneConfig::gravity)
      .def_readwrite("impacts", &SceneConfig::impacts)
      .def_readwrite("friction", &SceneConfig::friction);
  m.def(
      "derive", [](const SceneConfig& c) { return derived_dict(make_setup(c)); }, py::arg("config"),
      "Validates a scene and returns its derived quantities (SI); raises ValueError naming a bad parameter.");
}

}  // namespace ringsim::bindings
