# pytest over the scripts in tools/ (no build products needed): tools/report.py on a small fixture
# sweep directory written by the test itself; the static checks of tools/test.sh (test_checks.py).
add_test(NAME tools_python
         COMMAND ${ECOVIL_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(tools_python PROPERTIES LABELS "python;tools" TIMEOUT 300 COST 35
                     ENVIRONMENT "ECOVIL_SOURCE_DIR=${PROJECT_SOURCE_DIR};SUMO_HOME=/usr/share/sumo")

# docs/scenario-format.md's key tables are those the field list generates (tools/scenario_doc), and
# the check fails on a drifted copy.
if(TARGET ecovil_scenario_doc)
  add_test(NAME scenario_doc_tables
           COMMAND ecovil_scenario_doc --check ${PROJECT_SOURCE_DIR}/docs/scenario-format.md)
  add_test(NAME scenario_doc_detects_drift
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:ecovil_scenario_doc>
                   -DDOC=${PROJECT_SOURCE_DIR}/docs/scenario-format.md
                   -DWORK=${CMAKE_CURRENT_BINARY_DIR}/scenario_doc_drift
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/scenario_doc_drift.cmake)
  set_tests_properties(scenario_doc_tables scenario_doc_detects_drift PROPERTIES LABELS "tools;docs" TIMEOUT 60)
endif()
