# The install, relocated: the hopf check is fast (default suite), the report one is long.
add_test(NAME install_hopf COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR} hopf)
add_test(NAME install_report COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_install.sh ${PROJECT_BINARY_DIR} report)
set_tests_properties(install_hopf install_report PROPERTIES TIMEOUT 600 RUN_SERIAL TRUE)
set_tests_properties(install_report PROPERTIES LABELS long)
