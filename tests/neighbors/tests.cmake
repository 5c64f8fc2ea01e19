pardem_add_test(test_pair_list SOURCES neighbors/test_pair_list.cpp NP 1)
