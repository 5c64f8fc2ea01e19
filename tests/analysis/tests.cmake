pardem_add_test(test_stress_fabric SOURCES analysis/test_stress_fabric.cpp NP 1 2 3)
