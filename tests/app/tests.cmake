add_test(NAME app_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/app/test_cli.sh $<TARGET_FILE:pardem-mpi>
         ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-cli)
set_tests_properties(app_cli PROPERTIES TIMEOUT 300 PROCESSORS 2 LABELS app)
add_test(NAME app_quick_job COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_quick_job.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-quick)
set_tests_properties(app_quick_job PROPERTIES TIMEOUT 600 PROCESSORS 2 LABELS app)
add_test(NAME app_checkpoint_files COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_checkpoint_files.py
         $<TARGET_FILE:pardem-mpi> ${CMAKE_CURRENT_BINARY_DIR}/scratch-checkpoint)
set_tests_properties(app_checkpoint_files PROPERTIES TIMEOUT 900 PROCESSORS 2 LABELS app)
add_test(NAME app_output_folder COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_output_folder.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-output-folder)
set_tests_properties(app_output_folder PROPERTIES TIMEOUT 900 PROCESSORS 2)
add_test(NAME app_metis_job COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_metis_job.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-metis)
set_tests_properties(app_metis_job PROPERTIES TIMEOUT 1200 PROCESSORS 2 LABELS app)
add_test(NAME app_job_paths COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_job_paths.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-job-paths)
set_tests_properties(app_job_paths PROPERTIES TIMEOUT 600 PROCESSORS 2 LABELS app)
add_test(NAME app_servo_job COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_servo_job.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-servo)
set_tests_properties(app_servo_job PROPERTIES TIMEOUT 1200 PROCESSORS 2 LABELS app)
add_test(NAME app_lattice_gas COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_lattice_gas.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-lattice)
set_tests_properties(app_lattice_gas PROPERTIES TIMEOUT 600 PROCESSORS 2 LABELS app)
add_test(NAME app_hertz_job COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_hertz_job.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-hertz)
set_tests_properties(app_hertz_job PROPERTIES TIMEOUT 900 PROCESSORS 2 LABELS app)
add_test(NAME app_rolling_job COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_rolling_job.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-rolling)
set_tests_properties(app_rolling_job PROPERTIES TIMEOUT 900 PROCESSORS 2 LABELS app)
add_test(NAME app_particle_file_job COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/app/test_particle_file_job.py
         $<TARGET_FILE:pardem-mpi> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/scratch-particle-file-job)
set_tests_properties(app_particle_file_job PROPERTIES TIMEOUT 600 PROCESSORS 2 LABELS app)
