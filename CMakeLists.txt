cmake_minimum_required(VERSION 3.18)
# The version is written once, in version.hpp (pyproject.toml reads it from there too).
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include/auvtrack/version.hpp auvtrack_version_lines
  REGEX "^#define AUVTRACK_VERSION_(MAJOR|MINOR|PATCH) [0-9]+$")
foreach(line ${auvtrack_version_lines})
  string(REGEX MATCH "(MAJOR|MINOR|PATCH) ([0-9]+)" _ "${line}")
  set(auvtrack_version_${CMAKE_MATCH_1} ${CMAKE_MATCH_2})
endforeach()
project(auvtrack
  VERSION ${auvtrack_version_MAJOR}.${auvtrack_version_MINOR}.${auvtrack_version_PATCH}
  LANGUAGES CXX)

# auvtrack is a header-only C++17 core (Eigen is its only dependency), plus optional
# pybind11 bindings (built by scikit-build-core), GoogleTest tests and Google Benchmark benchmarks.
option(AUVTRACK_BUILD_TESTS "Build the C++ tests (GoogleTest)" OFF)
option(AUVTRACK_BUILD_BENCH "Build the microbenchmarks (Google Benchmark)" OFF)
option(AUVTRACK_BUILD_PYTHON "Build the Python extension module _core" ${SKBUILD})
# Warnings are errors in the project's own developer and CI builds (the Makefile turns this on),
# never in a user's `pip install`, where a newer compiler's new warning must not break the build.
option(AUVTRACK_WERROR "Treat compiler warnings as errors in the project's own targets" OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)  # build/*/compile_commands.json, for clang-tidy and editors

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

add_library(auvtrack INTERFACE)
add_library(auvtrack::auvtrack ALIAS auvtrack)
target_include_directories(auvtrack INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/cpp/include>
  $<INSTALL_INTERFACE:include>)
target_compile_features(auvtrack INTERFACE cxx_std_17)
target_link_libraries(auvtrack INTERFACE Eigen3::Eigen)

# Warnings for the project's own targets (not imposed on consumers).
add_library(auvtrack_warnings INTERFACE)
target_compile_options(auvtrack_warnings INTERFACE
  $<$<CXX_COMPILER_ID:GNU,Clang>:-Wall -Wextra -Wpedantic>
  $<$<AND:$<BOOL:${AUVTRACK_WERROR}>,$<CXX_COMPILER_ID:GNU,Clang>>:-Werror>
  # GCC 12 reports a false -Warray-bounds inside Eigen's SSE packet loads for float 3-vectors.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-array-bounds>)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(DIRECTORY cpp/include/auvtrack DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS auvtrack EXPORT auvtrackTargets)
install(EXPORT auvtrackTargets NAMESPACE auvtrack:: DESTINATION ${CMAKE_INSTALL_DATADIR}/auvtrack/cmake)
configure_package_config_file(cmake/auvtrackConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/auvtrackConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_DATADIR}/auvtrack/cmake)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/auvtrackConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/auvtrackConfig.cmake
  ${CMAKE_CURRENT_BINARY_DIR}/auvtrackConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_DATADIR}/auvtrack/cmake)

# The extension's binding units (one per bound concept and per registered controller) repeat
# most of their template instantiations (Eigen's solvers, pybind11's casters, the closed loops).
# Compiled as unity batches of 10 (two units) the extension takes about a third of the time of
# 19 separate units (163 s against 536 s of wall time for a wheel on 2 cores, CONTRIBUTING.md),
# which every `pip install` from source and each of CI's seven extension builds gains. The
# developer loop (`make dev`) turns it off, so that a change to one binding file recompiles
# only that file.
option(AUVTRACK_UNITY_BUILD "Compile the Python extension's binding units in unity batches" ON)
set(AUVTRACK_UNITY_BATCH_SIZE 10 CACHE STRING "Binding units per unity batch")

# SIMD lanes for batches of runs (cpp/lanes, xsimd): x86-64 only; elsewhere, without xsimd or
# with AUVTRACK_LANES=OFF, batches run each run on its own (the scalar path).
option(AUVTRACK_LANES "Build the SIMD lane kernels of simulate_batch (needs xsimd, x86-64)" ON)
if(AUVTRACK_BUILD_PYTHON OR AUVTRACK_BUILD_TESTS OR AUVTRACK_BUILD_BENCH)
  add_subdirectory(cpp/lanes)
endif()

if(AUVTRACK_BUILD_PYTHON)
  add_subdirectory(bindings)
  if(AUVTRACK_UNITY_BUILD)
    set_target_properties(_core PROPERTIES
      UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${AUVTRACK_UNITY_BATCH_SIZE})
  endif()
endif()

if(AUVTRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()

if(AUVTRACK_BUILD_BENCH)
  add_subdirectory(bench)
endif()
