#include "bindings.hpp"
#include "git_commit.hpp"  // generated at every build

PYBIND11_MODULE(_core, m) {
  m.doc() = "ringsim core: local shearing-box N-body simulation of planetary rings (C++, SI units).";
  m.attr("__version__") = RINGSIM_VERSION;
  m.attr("__git_commit__") = RINGSIM_GIT_COMMIT;
#ifdef RINGSIM_NATIVE_BUILD
  m.attr("NATIVE_BUILD") = true;  // -march=native: results differ in the last bits from a portable build
#else
  m.attr("NATIVE_BUILD") = false;
#endif
  ringsim::bindings::export_physics(m);
  ringsim::bindings::export_scene(m);
  ringsim::bindings::export_simulation(m);
}
