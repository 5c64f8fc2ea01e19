find_package(GTest REQUIRED)

add_library(pardem_test_main STATIC support/mpi_main.cpp)
target_link_libraries(pardem_test_main PUBLIC pardem GTest::gtest)

# pardem_add_test(NAME SOURCES a.cpp b.cpp [NP 1 2 4] [TIMEOUT s])
# Builds one gtest binary and registers it once per rank count (real mpirun, --oversubscribe).
function(pardem_add_test name)
  cmake_parse_arguments(T "" "TIMEOUT" "SOURCES;NP" ${ARGN})
  if(NOT T_NP)
    set(T_NP 1)
  endif()
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 600)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE pardem_test_main)
  target_compile_definitions(${name} PRIVATE PARDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             PARDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  foreach(np ${T_NP})
    add_test(NAME ${name}.np${np}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} --oversubscribe
                     $<TARGET_FILE:${name}>
             WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    # Label cpp: the C++ unit and MPI tests, which tools/test --sanitize runs under ASan+UBSan.
    set_tests_properties(${name}.np${np} PROPERTIES TIMEOUT ${T_TIMEOUT} PROCESSORS ${np} LABELS cpp)
  endforeach()
endfunction()

# Each test folder mirrors a module and registers its tests in tests/<folder>/tests.cmake, so that
# independent work does not edit one shared list.
file(GLOB _test_lists CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/tests.cmake)
foreach(f ${_test_lists})
  include(${f})
endforeach()

# Under the sanitizers (tools/test --sanitize) the code runs 3-5x slower: every test gets three
# times its timeout (the quick-job app test needs about 190 s instead of 40 on a quiet machine).
if(PARDEM_SANITIZE)
  get_property(_all_tests DIRECTORY PROPERTY TESTS)
  foreach(t ${_all_tests})
    get_test_property(${t} TIMEOUT _timeout)
    if(_timeout)
      math(EXPR _timeout "${_timeout} * 3")
      set_tests_properties(${t} PROPERTIES TIMEOUT ${_timeout})
    endif()
  endforeach()
endif()
