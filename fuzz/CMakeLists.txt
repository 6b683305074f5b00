# The libFuzzer target of the model reader (WHIRL_FUZZ=ON, clang only; scripts/fuzz.sh).
# `ctest -L fuzz` in that build runs it for WHIRL_FUZZ_SECONDS from the seed corpus
# (models/ and fuzz/regressions/); findings are written to build-fuzz/findings/.
set(WHIRL_FUZZ_SECONDS 60 CACHE STRING "duration of the fuzz test (s)")
add_executable(fuzz_model_reader model_reader_fuzzer.cpp)
target_link_libraries(fuzz_model_reader PRIVATE whirl::whirl whirl_warnings)
target_compile_options(fuzz_model_reader PRIVATE -fsanitize=fuzzer)
target_link_options(fuzz_model_reader PRIVATE -fsanitize=fuzzer)
add_test(NAME fuzz_model_reader
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.sh $<TARGET_FILE:fuzz_model_reader>
                 ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${WHIRL_FUZZ_SECONDS})
set_tests_properties(fuzz_model_reader PROPERTIES LABELS fuzz TIMEOUT 3600)
