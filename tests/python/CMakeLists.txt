# The Python module's tests (pytest), one CTest test per file so that they run in
# parallel: the module against the CLI (whirl_cli of the same build), its arrays,
# errors, models, the examples and notebook, the installed package, and FE models on
# the sparse path (test_fe_models.py).
if(NOT TARGET whirl_python)
  return()
endif()
foreach(t cli_agreement arrays errors models examples install fe_models)
  add_test(NAME python_${t}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/test_${t}.py)
  set_tests_properties(python_${t} PROPERTIES TIMEOUT 600
    ENVIRONMENT "PYTHONPATH=${WHIRL_PYTHON_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;WHIRL_CLI=$<TARGET_FILE:whirl_cli>;WHIRL_SOURCE_DIR=${PROJECT_SOURCE_DIR};WHIRL_BUILD_DIR=${PROJECT_BINARY_DIR}")
endforeach()
