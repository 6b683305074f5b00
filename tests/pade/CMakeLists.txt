# Tests of this stage.
whirl_add_test(test_pade test_pade.cpp)
