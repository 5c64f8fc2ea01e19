cmake_minimum_required(VERSION 3.20)
project(pardem-mpi VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(FeatureSummary)
include(cmake/PardemOptionalDependency.cmake)

option(PARDEM_NATIVE "Optimise for the build machine's CPU (-march=native)" ON)
option(PARDEM_TESTS "Build the test suite" ON)
option(PARDEM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer (tools/test --sanitize)" OFF)

# Required dependencies (Debian 12: openmpi, libhdf5-openmpi-dev, libeigen3-dev, libtomlplusplus-dev)
find_package(MPI REQUIRED COMPONENTS CXX)
set_package_properties(MPI PROPERTIES TYPE REQUIRED PURPOSE "distributed ranks")
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
set_package_properties(Eigen3 PROPERTIES TYPE REQUIRED PURPOSE "small vectors and tensors")
find_package(tomlplusplus 3 REQUIRED)
set_package_properties(tomlplusplus PROPERTIES TYPE REQUIRED PURPOSE "job files")
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
set_package_properties(HDF5 PROPERTIES TYPE REQUIRED PURPOSE "time series, snapshots, checkpoints")
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "pardem-mpi needs a parallel (MPI) HDF5; on Debian install libhdf5-openmpi-dev")
endif()

# PETSc (TAO) is required: the paper jobs prepare their packings with phase kind "minimize", and
# a job file must not mean different things on different builds.
find_package(PkgConfig REQUIRED)
pkg_check_modules(PETSC IMPORTED_TARGET petsc)
if(NOT PETSC_FOUND)
  message(FATAL_ERROR "pardem-mpi needs PETSc (TAO) for energy minimisation; on Debian install "
                      "petsc-dev (tools/install-deps), or point PKG_CONFIG_PATH at petsc.pc")
endif()
add_feature_info(PETSc PETSC_FOUND "TAO energy minimisation (phase kind minimize)")

# METIS is required for the same reason: decomposition.kind = "metis" (load balancing) must mean
# the same on every build. Debian's libmetis-dev ships no CMake or pkg-config file: header + library.
find_path(METIS_INCLUDE_DIR metis.h)
find_library(METIS_LIBRARY metis)
if(NOT METIS_INCLUDE_DIR OR NOT METIS_LIBRARY)
  message(FATAL_ERROR "pardem-mpi needs METIS 5 for decomposition.kind = \"metis\"; on Debian install "
                      "libmetis-dev (tools/install-deps), or set METIS_INCLUDE_DIR and METIS_LIBRARY")
endif()
add_library(METIS::METIS UNKNOWN IMPORTED)
set_target_properties(METIS::METIS PROPERTIES IMPORTED_LOCATION ${METIS_LIBRARY} INTERFACE_INCLUDE_DIRECTORIES
                                              ${METIS_INCLUDE_DIR})
add_feature_info(METIS TRUE "graph partitions of the cell grid (decomposition.kind = \"metis\")")

add_compile_options(-Wall -Wextra -Wpedantic)
# Bitwise reproducibility: never contract a*b+c into an FMA behind our back (different kernel
# variants and inlining decisions would otherwise round differently). No -ffast-math anywhere.
add_compile_options(-ffp-contract=off)
# '#pragma omp simd' on the batched contact law (vectorisation only: no OpenMP runtime).
# errno from sqrt, and FP traps (which we never use), block the vectorisation of the contact law;
# neither option changes a computed value.
add_compile_options(-fopenmp-simd -fno-math-errno -fno-trapping-math)
if(PARDEM_NATIVE)
  add_compile_options(-march=native)
endif()
if(PARDEM_SANITIZE)
  # Every report is an error (no recovery), and the stacks name our frames.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(src)
if(PARDEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
  # Benchmark programs (EXCLUDE_FROM_ALL; they share the tests' two-particle scenes).
  add_subdirectory(tools/bench)
endif()

feature_summary(WHAT ALL FATAL_ON_MISSING_REQUIRED_PACKAGES)
