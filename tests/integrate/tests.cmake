pardem_add_test(test_integrator SOURCES integrate/test_integrator.cpp NP 1 2 4)
