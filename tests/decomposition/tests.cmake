pardem_add_test(test_metis SOURCES decomposition/test_metis.cpp NP 1 3)
