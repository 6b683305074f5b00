# Tests of this stage.
whirl_add_test(test_centre_manifold test_centre_manifold.cpp)
