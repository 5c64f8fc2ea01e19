pardem_add_test(test_two_particle SOURCES contact/test_two_particle.cpp NP 1)
pardem_add_test(test_batch SOURCES contact/test_batch.cpp NP 1)
