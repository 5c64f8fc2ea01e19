# Optional benchmark programs (not part of the test suite). Registered from the top CMakeLists
# with add_subdirectory(tools/bench); build with: cmake --build build --target particle_accuracy
add_executable(particle_accuracy particle_accuracy.cpp)
target_link_libraries(particle_accuracy PRIVATE pardem)
# tests/support/scenes.hpp (the two-particle scenes of the tests) needs these.
target_compile_definitions(particle_accuracy PRIVATE PARDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           PARDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
set_target_properties(particle_accuracy PROPERTIES EXCLUDE_FROM_ALL ON)

# The contact law alone, ns per contact: cmake --build build --target law_speed && build/bin/law_speed
add_executable(law_speed law_speed.cpp)
target_link_libraries(law_speed PRIVATE pardem)
target_compile_definitions(law_speed PRIVATE PARDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(law_speed PROPERTIES EXCLUDE_FROM_ALL ON)

# Damped dynamics to force balance, for the minimiser comparison (tools/bench/minimize_table.py):
# cmake --build build --target relax_residual
add_executable(relax_residual relax_residual.cpp)
target_link_libraries(relax_residual PRIVATE pardem)
set_target_properties(relax_residual PROPERTIES EXCLUDE_FROM_ALL ON)

# ns per exact-sum add on the minimiser's dot products:
# cmake --build build --target exact_sum_speed && build/bin/exact_sum_speed [OUT.txt]
add_executable(exact_sum_speed exact_sum_speed.cpp)
target_link_libraries(exact_sum_speed PRIVATE pardem)
set_target_properties(exact_sum_speed PROPERTIES EXCLUDE_FROM_ALL ON)
