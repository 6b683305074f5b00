add_executable(whirl_cli whirl.cpp linear.cpp nonlinear.cpp report.cpp models.cpp)
set_target_properties(whirl_cli PROPERTIES OUTPUT_NAME whirl RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(whirl_cli PRIVATE whirl::whirl whirl_warnings CLI11::CLI11)
install(TARGETS whirl_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
