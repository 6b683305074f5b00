# Tests of this stage.
whirl_add_test(test_report test_report.cpp)

# `whirl report --fast` end to end on the bundled brake (fixture), then its files
# checked against the individual commands by check_report.py, in four groups so
# that each test stays short.
set(WHIRL_REPORT_FAST_DIR ${CMAKE_CURRENT_BINARY_DIR}/report_fast)
add_test(NAME report_fast
         COMMAND ${CMAKE_COMMAND} -E env WHIRL_REPORT_SCRIPT=${PROJECT_SOURCE_DIR}/scripts/report/make_report.py
                 $<TARGET_FILE:whirl_cli> report --fast --quiet --out ${WHIRL_REPORT_FAST_DIR})
set_tests_properties(report_fast PROPERTIES FIXTURES_SETUP whirl_report_fast TIMEOUT 300)
foreach(group files linear cycles study)
  add_test(NAME report_${group}_agree
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_report.py $<TARGET_FILE:whirl_cli>
                   ${WHIRL_REPORT_FAST_DIR} ${group})
  set_tests_properties(report_${group}_agree PROPERTIES FIXTURES_REQUIRED whirl_report_fast TIMEOUT 300)
endforeach()
