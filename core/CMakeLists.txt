# The ringsim core: a static library with no Python in it.
add_library(ringsim_core STATIC
  gravity.cpp
  gravity_isa_base.cpp
  initial_conditions.cpp
  neighbours.cpp
  restitution.cpp
  scene.cpp
  simulation.cpp)
target_include_directories(ringsim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_features(ringsim_core PUBLIC cxx_std_17)
target_link_libraries(ringsim_core PUBLIC Eigen3::Eigen)
set_target_properties(ringsim_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
# -fopenmp-simd honours `#pragma omp simd` (the gravity pair loop) without the OpenMP runtime;
# no errno and no trapping maths let the branch-free pair loop run as vector blends (2.6× faster
# for gravity here). Nothing in the core reads errno or floating-point exception flags.
target_compile_options(ringsim_core PRIVATE
  $<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:-fopenmp-simd -fno-math-errno -fno-trapping-math -Wall -Wextra>)
# The gravity pair loop also compiled for AVX2 and AVX-512, picked at run time (gravity.cpp), so a portable
# build runs the vector width the node has.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(ringsim_core PRIVATE gravity_isa_avx2.cpp gravity_isa_avx512.cpp)
  set_source_files_properties(gravity_isa_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  set_source_files_properties(gravity_isa_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f;-mavx512dq;-mavx512vl;-mfma;-mprefer-vector-width=512")
  target_compile_definitions(ringsim_core PRIVATE RINGSIM_GRAVITY_ISA)
endif()
# Off by default so that a build runs on any x86-64 node of a cluster; on gives AVX2/AVX-512
# (gravity another ~2.5× faster) and results that differ in the last bits from a portable build.
option(RINGSIM_NATIVE "Compile the core for this machine's CPU (-march=native)" OFF)
if(RINGSIM_NATIVE)
  # PUBLIC: every unit that includes Eigen (the Python module too) must see the same vector width, since Eigen's
  # alignment of what it allocates follows it (mixed, the module's arrays crashed the core).
  target_compile_options(ringsim_core PUBLIC -march=native)
  target_compile_definitions(ringsim_core PUBLIC RINGSIM_NATIVE_BUILD)
endif()
