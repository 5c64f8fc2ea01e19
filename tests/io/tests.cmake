pardem_add_test(test_job SOURCES io/test_job.cpp NP 1)
pardem_add_test(test_particle_files SOURCES io/test_particle_files.cpp NP 1)
pardem_add_test(test_parallel_read SOURCES io/test_parallel_read.cpp NP 1 2 3 4)
