# Tests of this stage.
whirl_add_test(test_equilibrium test_equilibrium.cpp)
