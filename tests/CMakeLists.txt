find_package(GTest REQUIRED)
include(GoogleTest)

# whirl_add_test(<name> <sources...>): one GoogleTest executable registered with CTest
# (label unit: the tests CI runs again under the sanitizers, scripts/ci-sanitize.sh).
function(whirl_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE whirl::whirl whirl_warnings GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE WHIRL_TEST_MODELS_DIR="${PROJECT_SOURCE_DIR}/models")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300 LABELS unit)
endfunction()

# One folder per stage of the pipeline.
add_subdirectory(model)
add_subdirectory(equilibrium)
add_subdirectory(eigen)
add_subdirectory(hopf)
add_subdirectory(reduction)
add_subdirectory(pade)
add_subdirectory(harmonic_balance)
add_subdirectory(integrate)
add_subdirectory(continuation)
add_subdirectory(study)
add_subdirectory(output)
add_subdirectory(cli)
add_subdirectory(python)
add_subdirectory(install)
