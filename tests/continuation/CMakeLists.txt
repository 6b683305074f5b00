# Tests of this stage.
whirl_add_test(test_floquet test_floquet.cpp)
whirl_add_test(test_continuation test_continuation.cpp)
whirl_add_test(test_fold_of_cycles test_fold_of_cycles.cpp)
whirl_add_test(test_brake_branch test_brake_branch.cpp)
