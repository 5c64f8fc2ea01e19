pardem_add_test(test_two_particle SOURCES contact/test_two_particle.cpp NP 1)
pardem_add_test(test_batch SOURCES contact/test_batch.cpp NP 1)
pardem_add_test(test_hertz SOURCES contact/test_hertz.cpp NP 1)
pardem_add_test(test_rolling SOURCES contact/test_rolling.cpp NP 1)
