target_sources(whirl PRIVATE study.cpp)
target_sources(whirl PRIVATE report.cpp)
# The report's plotting script: found by data_directories("report") (src/model/model.cpp).
install(FILES ${PROJECT_SOURCE_DIR}/scripts/report/make_report.py DESTINATION ${CMAKE_INSTALL_DATADIR}/whirl/report)
