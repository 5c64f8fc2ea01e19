pardem_add_test(test_minimize SOURCES minimize/test_minimize.cpp NP 1 2 3)
