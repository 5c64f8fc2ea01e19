pardem_add_test(test_comm SOURCES parallel/test_comm.cpp NP 1 2 3)
