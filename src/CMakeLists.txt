# One library per module: pardem_<module>, built from src/<module>/*.cpp, headers in
# include/pardem/<module>/. The DEPENDS lists are the "uses" column of docs/architecture.md
# (tests/build/test_module_table.py compares them); dependencies point one way, down this file.
#
# A module sees only its own headers and those of the modules it depends on (transitively): each
# module's include directory is a staging dir, build/module-include/<module>/, that holds one
# symbolic link pardem/<module> -> include/pardem/<module>. An include that points the wrong way
# (up the table, or sideways to a module not depended on) fails with "No such file or directory"
# (tested by tests/build/). Relative includes ("../x/y.hpp") would bypass this and are not used.
#
# pardem_module(NAME [DEPENDS modules...] [LIBRARIES targets...] [PRIVATE_LIBRARIES targets...])
#   DEPENDS            other pardem modules, by module name (core, parallel, ...)
#   LIBRARIES          external targets that the module's headers expose (PUBLIC)
#   PRIVATE_LIBRARIES  external targets used only in the module's .cpp files
# A module without .cpp files becomes an INTERFACE (header-only) library. Every module is added
# to the umbrella target `pardem` (tests, tools/bench). A module on an optional package is declared
# inside if(PARDEM_ENABLE_<NAME>) with LIBRARIES pardem::<name> (cmake/PardemOptionalDependency.cmake).
function(pardem_module name)
  cmake_parse_arguments(M "" "" "DEPENDS;LIBRARIES;PRIVATE_LIBRARIES" ${ARGN})
  foreach(dep ${M_DEPENDS})
    if(NOT TARGET pardem_${dep})
      message(FATAL_ERROR "module ${name} depends on ${dep}, which is not declared before it")
    endif()
  endforeach()
  set(stage ${PROJECT_BINARY_DIR}/module-include/${name})
  if(EXISTS ${PROJECT_SOURCE_DIR}/include/pardem/${name})
    file(MAKE_DIRECTORY ${stage}/pardem)
    file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/pardem/${name} ${stage}/pardem/${name} SYMBOLIC)
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  list(TRANSFORM M_DEPENDS PREPEND pardem_ OUTPUT_VARIABLE dep_targets)
  if(sources)
    add_library(pardem_${name} ${sources})
    set(scope PUBLIC)
    target_link_libraries(pardem_${name} PRIVATE ${M_PRIVATE_LIBRARIES})
  else()
    add_library(pardem_${name} INTERFACE)
    set(scope INTERFACE)
    target_link_libraries(pardem_${name} INTERFACE ${M_PRIVATE_LIBRARIES})
  endif()
  if(EXISTS ${stage})
    target_include_directories(pardem_${name} ${scope} ${stage})
  endif()
  target_link_libraries(pardem_${name} ${scope} ${dep_targets} ${M_LIBRARIES})
  string(REPLACE ";" " " deps_line "${M_DEPENDS}")
  set_property(GLOBAL APPEND PROPERTY PARDEM_MODULES ${name})
  set_property(GLOBAL APPEND_STRING PROPERTY PARDEM_MODULE_TABLE "${name}: ${deps_line}\n")
endfunction()

# HDF5 as found by FindHDF5 (variables, no target on Debian 12's CMake 3.25).
add_library(pardem_hdf5 INTERFACE)
target_include_directories(pardem_hdf5 INTERFACE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(pardem_hdf5 INTERFACE ${HDF5_DEFINITIONS})
target_link_libraries(pardem_hdf5 INTERFACE ${HDF5_C_LIBRARIES})

pardem_module(core LIBRARIES Eigen3::Eigen)
target_compile_definitions(pardem_core PUBLIC PARDEM_VERSION="${PROJECT_VERSION}")
pardem_module(parallel DEPENDS core LIBRARIES MPI::MPI_CXX)
pardem_module(box DEPENDS core)
pardem_module(particles DEPENDS core)
pardem_module(decomposition DEPENDS core parallel PRIVATE_LIBRARIES METIS::METIS)
pardem_module(halo DEPENDS parallel decomposition particles)
pardem_module(neighbors DEPENDS particles box)
pardem_module(contact DEPENDS core)
pardem_module(integrate DEPENDS particles box)
pardem_module(forces DEPENDS contact neighbors integrate)
pardem_module(analysis DEPENDS parallel forces)
pardem_module(engine DEPENDS decomposition halo neighbors forces integrate analysis)
pardem_module(io DEPENDS core parallel particles contact LIBRARIES pardem_hdf5
              PRIVATE_LIBRARIES tomlplusplus::tomlplusplus)
pardem_module(minimize DEPENDS core parallel LIBRARIES PkgConfig::PETSC)
pardem_module(run DEPENDS engine analysis io minimize)

# The declared table, read by tests/build/test_module_table.py.
get_property(_table GLOBAL PROPERTY PARDEM_MODULE_TABLE)
file(WRITE ${PROJECT_BINARY_DIR}/pardem-modules.txt "${_table}")

# Umbrella: every module, for the tests and tools/bench.
add_library(pardem INTERFACE)
get_property(_modules GLOBAL PROPERTY PARDEM_MODULES)
list(TRANSFORM _modules PREPEND pardem_ OUTPUT_VARIABLE _module_targets)
target_link_libraries(pardem INTERFACE ${_module_targets})

add_executable(pardem-mpi app/main.cpp)
target_link_libraries(pardem-mpi PRIVATE pardem_run)
