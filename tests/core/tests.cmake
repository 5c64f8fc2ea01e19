pardem_add_test(test_core SOURCES core/test_core.cpp NP 1)
