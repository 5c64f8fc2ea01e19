# Optional benchmark programs (not part of the test suite). Registered from the top CMakeLists
# with add_subdirectory(tools/bench); build with: cmake --build build --target particle_accuracy
add_executable(particle_accuracy particle_accuracy.cpp)
target_link_libraries(particle_accuracy PRIVATE pardem)
# tests/support/scenes.hpp (the two-particle scenes of the tests) needs these.
target_compile_definitions(particle_accuracy PRIVATE PARDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           PARDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(particle_accuracy PROPERTIES EXCLUDE_FROM_ALL ON)
