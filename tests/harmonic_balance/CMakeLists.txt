# Tests of this stage.
whirl_add_test(test_harmonic_balance test_harmonic_balance.cpp)
whirl_add_test(test_limit_cycle test_limit_cycle.cpp)
whirl_add_test(test_newton_matrix test_newton_matrix.cpp)
whirl_add_test(test_unilateral test_unilateral.cpp)
