# The module layering (src/CMakeLists.txt) is enforced by the build: a probe is one .cpp that
# includes one header, compiled against one module's target. A wrong-way include must fail with
# the compiler's "No such file" for that header; a right-way one (also through a dependency's
# dependency) must build, so a failing probe fails for the layering and not for something else.
# The probes are EXCLUDE_FROM_ALL; each test builds its own with `cmake --build`.
function(pardem_add_layering_probe module header expect)
  string(MAKE_C_IDENTIFIER "${module}_${header}" id)
  set(src ${CMAKE_CURRENT_BINARY_DIR}/layering/${id}.cpp)
  file(WRITE ${src} "#include \"${header}\"\nint pardem_layering_probe_${id};\n")
  add_library(probe_${id} OBJECT EXCLUDE_FROM_ALL ${src})
  target_link_libraries(probe_${id} PRIVATE pardem_${module})
  add_test(NAME layering.${module}.${expect}.${header}
           COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target probe_${id})
  # Two builds in one build dir at once would race on ninja's logs.
  set_tests_properties(layering.${module}.${expect}.${header} PROPERTIES RESOURCE_LOCK build_tree
                       TIMEOUT 300)
  if(expect STREQUAL "rejects")
    set_tests_properties(layering.${module}.${expect}.${header} PROPERTIES
                         PASS_REGULAR_EXPRESSION "${header}: No such file or directory")
  endif()
endfunction()
pardem_add_layering_probe(core pardem/particles/particle_store.hpp rejects)   # upward
pardem_add_layering_probe(particles pardem/neighbors/pair_list.hpp rejects)   # upward
pardem_add_layering_probe(contact pardem/particles/particle_store.hpp rejects)  # sideways
pardem_add_layering_probe(io pardem/run/simulation.hpp rejects)              # the top floor
pardem_add_layering_probe(forces pardem/box/box.hpp builds)    # through neighbors
pardem_add_layering_probe(halo pardem/core/types.hpp builds)   # through parallel

# The declared module dependencies (build/pardem-modules.txt, written by src/CMakeLists.txt) are
# the "uses" column of docs/architecture.md.
add_test(NAME module_table COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/build/test_module_table.py
         ${PROJECT_SOURCE_DIR}/docs/architecture.md ${PROJECT_BINARY_DIR}/pardem-modules.txt)
set_tests_properties(module_table PROPERTIES TIMEOUT 60)

# No file in src/, include/ or tools/ over 400 lines and no function (C++ or Python) over 80
# (tools/check-sizes).
add_test(NAME code_sizes COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/build/test_sizes.py ${PROJECT_SOURCE_DIR})
set_tests_properties(code_sizes PROPERTIES TIMEOUT 60)

# The contact law's batch loops run on SIMD lanes (compiled with the build's flags, GCC's report).
add_test(NAME law_vectorised COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/build/test_vectorised.py
         ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
set_tests_properties(law_vectorised PROPERTIES TIMEOUT 300)
