# One library, one folder per module (src/<module>/, headers in include/pardem/<module>/).
# Dependencies point one way: core <- parallel <- box/particles <- decomposition <- halo/neighbors
# <- contact/forces/integrate <- analysis/io <- run <- app (see docs/architecture.md).
set(PARDEM_MODULES core parallel box particles decomposition halo neighbors contact forces
    integrate analysis io run)
set(PARDEM_SOURCES)
foreach(m ${PARDEM_MODULES})
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/*.cpp)
  list(APPEND PARDEM_SOURCES ${_src})
endforeach()

add_library(pardem ${PARDEM_SOURCES})
target_include_directories(pardem PUBLIC ${PROJECT_SOURCE_DIR}/include ${HDF5_INCLUDE_DIRS})
target_link_libraries(pardem PUBLIC MPI::MPI_CXX Eigen3::Eigen tomlplusplus::tomlplusplus
                      ${HDF5_C_LIBRARIES})
target_compile_definitions(pardem PUBLIC ${HDF5_DEFINITIONS}
                           PARDEM_VERSION="${PROJECT_VERSION}")

add_executable(pardem-mpi app/main.cpp)
target_link_libraries(pardem-mpi PRIVATE pardem)
