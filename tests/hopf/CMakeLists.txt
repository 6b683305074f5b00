# Tests of this stage.
whirl_add_test(test_hopf test_hopf.cpp)
whirl_add_test(test_hopf_curve test_hopf_curve.cpp)
whirl_add_test(test_map test_map.cpp)
