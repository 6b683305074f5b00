# Tests of this stage.
whirl_add_test(test_expression test_expression.cpp)
whirl_add_test(test_model_file test_model_file.cpp)
whirl_add_test(test_contact test_contact.cpp)
whirl_add_test(test_contact_pairs test_contact_pairs.cpp)
whirl_add_test(test_fuzz_regressions test_fuzz_regressions.cpp)
target_compile_definitions(test_fuzz_regressions PRIVATE WHIRL_FUZZ_REGRESSIONS_DIR="${PROJECT_SOURCE_DIR}/fuzz/regressions")
