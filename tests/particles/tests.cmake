pardem_add_test(test_history SOURCES particles/test_history.cpp NP 1)
