# Batch submission on a real local Slurm (tools/slurm-local, started by the test itself; if Slurm
# cannot start, the test fails with the reason).
add_test(NAME slurm_batch COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/slurm/test_slurm.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-slurm)
set_tests_properties(slurm_batch PROPERTIES TIMEOUT 1200 PROCESSORS 2 RUN_SERIAL TRUE)
