target_sources(whirl PRIVATE study.cpp)
target_sources(whirl PRIVATE report.cpp)
# The report's plotting script: found in the source tree when run from the build
# tree, else where it is installed.
target_compile_definitions(whirl PRIVATE
  WHIRL_BUILD_REPORT_SCRIPT="${PROJECT_SOURCE_DIR}/scripts/report/make_report.py"
  WHIRL_INSTALL_REPORT_SCRIPT="${CMAKE_INSTALL_FULL_DATADIR}/whirl/report/make_report.py")
install(FILES ${PROJECT_SOURCE_DIR}/scripts/report/make_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/whirl/report)
