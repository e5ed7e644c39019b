#pragma once
// Each part of the module binds itself; module.cpp only calls these.

#include <pybind11/pybind11.h>

namespace ringsim::bindings {
void export_physics(pybind11::module_& m);
void export_scene(pybind11::module_& m);
void export_simulation(pybind11::module_& m);
}  // namespace ringsim::bindings
