cmake_minimum_required(VERSION 3.18...3.31)
project(ringsim LANGUAGES CXX VERSION ${SKBUILD_PROJECT_VERSION})

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
# Eigen comes from PyPI (cmeel-eigen), which installs its CMake package under <site>/cmeel.prefix.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
          "import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).resolve().parent.parent / 'cmeel.prefix')"
  OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
find_package(Eigen3 3.4 CONFIG REQUIRED HINTS "${CMEEL_PREFIX}")

add_subdirectory(../core core)

pybind11_add_module(_core MODULE
  src/module.cpp
  src/bind_physics.cpp
  src/bind_scene.cpp
  src/bind_simulation.cpp)
target_link_libraries(_core PRIVATE ringsim_core)
# The commit the module is built from (recorded in every run file), looked up at every build (git_commit.cmake).
add_custom_target(ringsim_git_commit
  COMMAND "${CMAKE_COMMAND}" -DSOURCE=${CMAKE_CURRENT_SOURCE_DIR}/.. -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/git_commit.hpp
          -P "${CMAKE_CURRENT_SOURCE_DIR}/git_commit.cmake"
  BYPRODUCTS "${CMAKE_CURRENT_BINARY_DIR}/git_commit.hpp"
  VERBATIM)
add_dependencies(_core ringsim_git_commit)
target_include_directories(_core PRIVATE "${CMAKE_CURRENT_BINARY_DIR}")
target_compile_definitions(_core PRIVATE RINGSIM_VERSION="${SKBUILD_PROJECT_VERSION}")
install(TARGETS _core DESTINATION ringsim)
