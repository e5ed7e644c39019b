# C++ unit tests of the core, built with the core alone (no Python module):
#   cmake -S tests/cpp -B build/cpp && cmake --build build/cpp -j2 && ctest --test-dir build/cpp
# Eigen from the system or from PyPI's cmeel-eigen (found through the Python on PATH); doctest from Debian
# (apt-get install doctest-dev). tests/test_core_cpp.py runs these from pytest.
cmake_minimum_required(VERSION 3.18...3.31)
project(ringsim_core_tests LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python COMPONENTS Interpreter)
if(Python_FOUND)
  execute_process(
    COMMAND "${Python_EXECUTABLE}" -c
            "import cmeel, pathlib; print(pathlib.Path(cmeel.__file__).resolve().parent.parent / 'cmeel.prefix')"
    OUTPUT_VARIABLE CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
find_package(Eigen3 3.4 CONFIG REQUIRED HINTS "${CMEEL_PREFIX}")
find_package(doctest REQUIRED)

add_subdirectory(../../core core)

add_executable(core_tests main.cpp box_test.cpp restitution_test.cpp impact_test.cpp gravity_test.cpp)
target_link_libraries(core_tests PRIVATE ringsim_core doctest::doctest)
enable_testing()
add_test(NAME core_tests COMMAND core_tests)
