# Tests of this stage.
whirl_add_test(test_expression test_expression.cpp)
whirl_add_test(test_model_file test_model_file.cpp)
whirl_add_test(test_contact test_contact.cpp)
