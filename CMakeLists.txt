cmake_minimum_required(VERSION 3.22)
project(celldry VERSION 0.17.3 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CELLDRY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CELLDRY_UNIT_TESTS_ONLY "Build only the tests labelled unit (CI's sanitizer build runs no others)" OFF)
option(CELLDRY_BUILD_BENCH "Build the Google Benchmark program bench/celldry_bench" ON)
option(CELLDRY_BUILD_PYTHON "Build the Python module (build/python/celldry; Debian's pybind11-dev, python3-dev)" ON)
option(CELLDRY_WERROR "Treat compiler warnings as errors" ON)
option(CELLDRY_NATIVE "Optimise all code for this machine's CPU (-march=native). On the project's AVX-512 VM no faster than the portable build, whose force kernels run AVX-512 there (docs/performance.md). The binary may not run on other CPUs" OFF)
set(CELLDRY_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (CI runs the unit tests so)")
if(CELLDRY_SANITIZE)
  # -g1: line tables and function names, enough for the sanitizers' stack traces, and about half
  # the compile time of full debug information (-g of RelWithDebInfo; the last -g level wins)
  add_compile_options(-fsanitize=${CELLDRY_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g1)
  add_link_options(-fsanitize=${CELLDRY_SANITIZE})
endif()

# Floating-point flags that leave every result bit unchanged (no reassociation):
# std::sqrt need not set errno, and operations are not assumed to trap (celldry reads neither errno
# nor the floating-point exception flags; it tests values for NaN and infinity itself). Without
# them GCC keeps a branch around every square root and will not vectorise loops with square roots,
# maxima or selections, such as the SPH kernel loop.
# -ffp-contract=off: no fused multiply-adds, so a vectorised loop and its scalar remainder round
# alike; which pairs fall in the remainder depends on the thread count, and results must not.
add_compile_options(-fno-math-errno -fno-trapping-math -ffp-contract=off)
if(CELLDRY_NATIVE)
  add_compile_options(-march=native)
endif()

find_package(Threads REQUIRED)
find_package(OpenMP REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)
find_package(Qhull REQUIRED)
find_package(Ceres REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)

set(CELLDRY_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports a false -Wrestrict inside libstdc++'s std::string (GCC bug 105329)
  list(APPEND CELLDRY_WARNINGS -Wno-restrict)
endif()
if(CELLDRY_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  # the sanitizers' instrumentation makes GCC 12 report false "maybe uninitialized" warnings
  # inside libstdc++ (std::regex's std::function); the normal build keeps the warning
  list(APPEND CELLDRY_WARNINGS -Wno-maybe-uninitialized)
endif()
if(CELLDRY_WERROR)
  list(APPEND CELLDRY_WARNINGS -Werror)
endif()

add_library(celldry_lib
  src/config/params.cpp
  src/core/cpus.cpp
  src/core/isa.cpp
  src/core/memory.cpp
  src/state/size.cpp
  src/geometry/initial.cpp
  src/geometry/inside.cpp
  src/geometry/packing.cpp
  src/geometry/voronoi.cpp
  src/neighbours/cell_list.cpp
  src/neighbours/nearest_direction.cpp
  src/neighbours/verlet_lists.cpp
  src/physics/forces.cpp
  src/physics/stability.cpp
  src/physics/consistency.cpp
  src/physics/reference.cpp
  src/physics/summation_density.cpp
  src/physics/fluid_packing.cpp
  src/analysis/metrics.cpp
  src/io/files.cpp
  src/io/dump.cpp
  src/run/repack.cpp
  src/run/setup.cpp
  src/run/integrator.cpp
  src/run/health.cpp
  src/run/steady.cpp
  src/run/simulation.cpp
  src/run/procedure.cpp
  src/run/series.cpp
  src/run/paper.cpp
  src/run/study.cpp
  src/run/calibrate.cpp
  src/run/concurrent.cpp
  src/run/summary.cpp
  src/run/checkpoint.cpp
  src/run/run_job.cpp
  src/run/compress.cpp
  src/run/tissue.cpp
  src/run/tissue_metrics.cpp
)
target_include_directories(celldry_lib PUBLIC src)
# the library is linked into the Python module, a shared object, as well as into the programs
set_target_properties(celldry_lib PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_compile_options(celldry_lib PRIVATE ${CELLDRY_WARNINGS})
target_compile_definitions(celldry_lib PUBLIC
  CELLDRY_VERSION="${PROJECT_VERSION}"
  CELLDRY_PRESET_DIR="${CMAKE_CURRENT_SOURCE_DIR}/presets")
target_link_libraries(celldry_lib PUBLIC OpenMP::OpenMP_CXX Threads::Threads tomlplusplus::tomlplusplus
  nlohmann_json::nlohmann_json fmt::fmt Qhull::qhull_r Ceres::ceres Eigen3::Eigen)

add_executable(celldry app/main.cpp)
target_compile_options(celldry PRIVATE ${CELLDRY_WARNINGS})
target_link_libraries(celldry PRIVATE celldry_lib CLI11::CLI11)
target_compile_definitions(celldry PRIVATE CELLDRY_PYTHON_DIR="${CMAKE_CURRENT_SOURCE_DIR}/python")

if(CELLDRY_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(CELLDRY_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(CELLDRY_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
