pardem_add_test(test_variants SOURCES forces/test_variants.cpp NP 1 2)
