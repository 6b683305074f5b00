# Tests of this stage.
whirl_add_test(test_integrate test_integrate.cpp)
whirl_add_test(test_simulate test_simulate.cpp)
whirl_add_test(test_sparse_integrate test_sparse_integrate.cpp)
