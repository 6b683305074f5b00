# Tests of this stage.
whirl_add_test(test_hopf test_hopf.cpp)
