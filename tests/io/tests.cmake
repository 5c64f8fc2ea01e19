pardem_add_test(test_job SOURCES io/test_job.cpp NP 1)
