// Scene parameters as plain records (the Python package fills them from its dataclasses).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "bindings.hpp"
#include "parameters.hpp"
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

// The table of parameters.hpp as Python data: one dict a parameter, in the table's order.
py::list parameter_table() {
  static const char* const kinds[] = {"real", "integer", "choice", "optional real"};
  py::list out;
  const SceneConfig defaults;
  visit_parameters(
      [&](const ParameterSpec& p, const auto& value) {
        py::dict row;
        row["name"] = p.name;
        row["group"] = p.group;
        row["kind"] = kinds[static_cast<int>(p.kind)];
        row["default"] = py::cast(value);
        row["unit"] = p.unit;
        if (p.kind == ParameterKind::choice) {
          row["choices"] = choice_list(p.allowed);
        } else {
          row["minimum"] = p.allowed.lo;
          row["maximum"] = p.allowed.hi;
          row["minimum_closed"] = p.allowed.lo_closed;
          row["maximum_closed"] = p.allowed.hi_closed;
        }
        row["live_when"] = std::string(p.live.switch_name).empty()
                               ? py::object(py::none())
                               : py::object(py::make_tuple(p.live.switch_name, p.live.value));
        row["doc"] = p.doc;
        out.append(row);
      },
      defaults);
  return out;
}

py::list parameter_groups() {
  py::list out;
#define RINGSIM_GROUP_ROW(member, Struct, python_name, parameters, doc) \
  out.append(py::make_tuple(#member, #Struct, #python_name, doc));
  RINGSIM_PARAMETER_GROUPS(RINGSIM_GROUP_ROW)
#undef RINGSIM_GROUP_ROW
  return out;
}

#define RINGSIM_BIND_FIELD(type, field, default_value, unit, allowed, live, doc) .def_readwrite(#field, &Config::field)

void export_scene(py::module_& m) {
#define RINGSIM_BIND_GROUP(member, Struct, python_name, parameters, doc) \
  {                                                                      \
    using Config = Struct;                                               \
    py::class_<Config>(m, #Struct).def(py::init<>()) parameters(RINGSIM_BIND_FIELD);  \
  }
  RINGSIM_PARAMETER_GROUPS(RINGSIM_BIND_GROUP)
#undef RINGSIM_BIND_GROUP
#define RINGSIM_BIND_MEMBER(member, Struct, python_name, parameters, doc) .def_readwrite(#member, &Config::member)
  {
    using Config = SceneConfig;
    py::class_<Config>(m, "SceneConfig")
        .def(py::init<>()) RINGSIM_SCENE_PARAMETERS(RINGSIM_BIND_FIELD) RINGSIM_PARAMETER_GROUPS(RINGSIM_BIND_MEMBER);
  }
#undef RINGSIM_BIND_MEMBER
  m.def("parameter_table", &parameter_table,
        "Every scene parameter (core/parameters.hpp): name, group, kind, default, unit, allowed values, the switch "
        "that makes it live (name, value) or None, doc.");
  m.def("parameter_groups", &parameter_groups, "The parameter groups: (scene member, C++ record, Python class, doc).");
  m.def(
      "derive", [](const SceneConfig& c) { return derived_dict(make_setup(c)); }, py::arg("config"),
      "Validates a scene and returns its derived quantities (SI); raises ValueError naming a bad parameter.");
}

}  // namespace ringsim::bindings
