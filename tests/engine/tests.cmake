pardem_add_test(test_engine SOURCES engine/test_engine.cpp NP 1 2 3)
