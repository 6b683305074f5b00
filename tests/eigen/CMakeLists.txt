# Tests of this stage.
whirl_add_test(test_eigen test_eigen.cpp)
