# Tests of this stage.
whirl_add_test(test_eigen test_eigen.cpp)
whirl_add_test(test_sparse_path test_sparse_path.cpp)
whirl_add_test(test_dense_lu test_dense_lu.cpp)
whirl_add_test(test_eigenvalue_condition test_eigenvalue_condition.cpp)
