# The command line end to end, and the accuracy of its answers against the
# independent numpy/scipy transcription of docs/model.md (scripts/reference/). Python
# is Debian's /usr/bin/python3 (numpy, scipy), as everywhere in whirl.
set(WHIRL_PYTHON /usr/bin/python3)
foreach(check errors hopf_reference simulate_vs_hb json trust)
  add_test(NAME cli_${check}
           COMMAND ${WHIRL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_cli.py ${check} $<TARGET_FILE:whirl_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli_${check} PROPERTIES TIMEOUT 600)
endforeach()
# Finite-element models (docs/fe-models.md): Matrix Market files written by scipy, and the
# generator's smallest FE brake (gmsh + CalculiX) against the scipy reference and CalculiX, and
# its node-to-surface pairs on a non-matching pad mesh (surface_pairs), the brake of
# quadratic elements (quadratic) and its surface-to-surface pairs (segment).
foreach(check matrix_market fe_brake surface_pairs quadratic segment)
  add_test(NAME fe_${check}
           COMMAND ${WHIRL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_fe.py ${check} $<TARGET_FILE:whirl_cli>
                   ${PROJECT_SOURCE_DIR})
  set_tests_properties(fe_${check} PROPERTIES TIMEOUT 900)
endforeach()
# The reduced cycle against the full model's time integration on the smallest FE brake
# (docs/fe-cycle-check.md): about 3 minutes, nearly all of it the full model's integration.
add_test(NAME fe_cycle_check
         COMMAND ${WHIRL_PYTHON} ${PROJECT_SOURCE_DIR}/scripts/fe_cycle_check.py --whirl $<TARGET_FILE:whirl_cli>)
set_tests_properties(fe_cycle_check PROPERTIES TIMEOUT 1800)
