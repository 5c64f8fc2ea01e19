# The Python tools (tools/pardem_tools and the scripts in tools/), under pytest (Debian's
# python3-pytest: tools/install-deps); tests/tools/pytest.ini puts the checkout's tools/ on the
# path, conftest.py has the options --scratch (a scratch folder, or the fixture runs' folder) and
# --binary. tools_runs is a fixture: small real runs on 2 ranks that the recompute and figure tests read.
set(_tools_scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch-tools)
set(_pytest /usr/bin/python3 -m pytest -q -rA)
add_test(NAME tools_runs COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/make_runs.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${_tools_scratch})
set_tests_properties(tools_runs PROPERTIES FIXTURES_SETUP tools_runs TIMEOUT 600 PROCESSORS 2)
add_test(NAME tools_recompute COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_recompute.py
         --scratch ${_tools_scratch})
set_tests_properties(tools_recompute PROPERTIES FIXTURES_REQUIRED tools_runs TIMEOUT 600 PROCESSORS 2)
add_test(NAME tools_figures_summary COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_figures_summary.py
         --scratch ${_tools_scratch})
set_tests_properties(tools_figures_summary PROPERTIES FIXTURES_REQUIRED tools_runs TIMEOUT 300)
# The ensemble driver on a miniature real campaign (its own runs: 9 short N = 600 runs, one on 2 ranks).
add_test(NAME tools_ensemble COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_ensemble.py
         --scratch ${_tools_scratch}-ensemble --binary $<TARGET_FILE:pardem-mpi>)
set_tests_properties(tools_ensemble PROPERTIES TIMEOUT 1500 PROCESSORS 2)
# The critical-state analysis (critical.py, critical_claims.py, critical_report.py) on a miniature
# real campaign: 8 short N = 500 runs of jobs/critical/ on 1 rank (preparations, triaxial shear to
# 8 %), and the claims' rules.
add_test(NAME tools_critical COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_critical.py
         --scratch ${_tools_scratch}-critical --binary $<TARGET_FILE:pardem-mpi>)
set_tests_properties(tools_critical PROPERTIES TIMEOUT 600)
# Without runs: statistics, polar bins, fits, exact sums, the time-series reader, the MPI
# environment (against tools/mpi-env.sh).
foreach(_t polar_isotropic harmonics exact_sums stats timeseries mpienv)
  add_test(NAME tools_${_t} COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_${_t}.py)
  set_tests_properties(tools_${_t} PROPERTIES TIMEOUT 120)
endforeach()
# The peer benchmark's contact laws (tools/bench/peers_laws.py): the mappings, the refusals, and two
# spheres in LAMMPS and LIGGGHTS (installed by tools/install-deps) against pardem-mpi's formulas.
add_test(NAME tools_peers_laws COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_peers_laws.py)
set_tests_properties(tools_peers_laws PROPERTIES TIMEOUT 120 ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/tools/bench")
# tools/pyproject.toml: the package installs with pip into a fresh venv (Debian's packages, no
# network) and its commands work outside the checkout's tools/; one copy of the batch template;
# the scripts in tools/ are thin wrappers.
add_test(NAME tools_package COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_package.py
         --scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch-package)
set_tests_properties(tools_package PROPERTIES TIMEOUT 300)
# tools/pardem-jamming: rattlers, fits, and the protocol on a tiny real packing (1 rank).
add_test(NAME tools_jamming COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_jamming.py
         --scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch-jamming --binary $<TARGET_FILE:pardem-mpi>)
set_tests_properties(tools_jamming PROPERTIES TIMEOUT 900)
# The claim table: each verdict rule passes one synthetic ensemble and fails another, and the
# report regenerates docs/reproduction.md and summary.json byte for byte from the committed records.
add_test(NAME tools_claim_rules COMMAND ${_pytest} ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_claim_rules.py
         --scratch ${CMAKE_CURRENT_BINARY_DIR}/scratch-claims)
set_tests_properties(tools_claim_rules PROPERTIES TIMEOUT 300)
