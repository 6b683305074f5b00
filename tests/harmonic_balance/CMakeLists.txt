# Tests of this stage.
whirl_add_test(test_harmonic_balance test_harmonic_balance.cpp)
