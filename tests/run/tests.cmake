pardem_add_test(test_periodicity SOURCES run/test_periodicity.cpp NP 1 2 4)
pardem_add_test(test_affine SOURCES run/test_affine.cpp NP 1 2 3)
pardem_add_test(test_rank_equivalence SOURCES run/test_rank_equivalence.cpp NP 2 3 4)
pardem_add_test(test_restart SOURCES run/test_restart.cpp NP 1 2 3 4)
