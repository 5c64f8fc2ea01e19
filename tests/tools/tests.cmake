# The Python tools (tools/pardem_tools, tools/pardem-recompute, -figures, -summary, -ensemble).
# tools_runs is a fixture: small real runs on 2 ranks that the recompute and figure tests read.
set(_tools_scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch-tools)
add_test(NAME tools_runs COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/make_runs.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${_tools_scratch})
set_tests_properties(tools_runs PROPERTIES FIXTURES_SETUP tools_runs TIMEOUT 600 PROCESSORS 2)
add_test(NAME tools_recompute COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_recompute.py
         ${PROJECT_SOURCE_DIR} ${_tools_scratch})
set_tests_properties(tools_recompute PROPERTIES FIXTURES_REQUIRED tools_runs TIMEOUT 600 PROCESSORS 2)
add_test(NAME tools_figures_summary COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_figures_summary.py
         ${PROJECT_SOURCE_DIR} ${_tools_scratch})
set_tests_properties(tools_figures_summary PROPERTIES FIXTURES_REQUIRED tools_runs TIMEOUT 300)
# The ensemble driver on a miniature real campaign (its own runs: 9 short N = 600 runs, one on 2 ranks).
add_test(NAME tools_ensemble COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_ensemble.py
         ${PROJECT_SOURCE_DIR} ${_tools_scratch}-ensemble $<TARGET_FILE:pardem-mpi>)
set_tests_properties(tools_ensemble PROPERTIES TIMEOUT 1500 PROCESSORS 2)
foreach(_t polar_isotropic harmonics exact_sums stats)
  add_test(NAME tools_${_t} COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_${_t}.py ${PROJECT_SOURCE_DIR})
  set_tests_properties(tools_${_t} PROPERTIES TIMEOUT 120)
endforeach()
# tools/pardem-jamming: rattlers, fits, and the protocol on a tiny real packing (1 rank).
add_test(NAME tools_jamming COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_jamming.py
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-jamming $<TARGET_FILE:pardem-mpi>)
set_tests_properties(tools_jamming PROPERTIES TIMEOUT 900)
