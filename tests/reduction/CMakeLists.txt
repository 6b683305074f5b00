# Tests of this stage.
whirl_add_test(test_centre_manifold test_centre_manifold.cpp)
whirl_add_test(test_validity test_validity.cpp)
whirl_add_test(test_modal_reduction test_modal_reduction.cpp)
