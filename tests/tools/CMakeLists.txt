# pytest over the scripts in tools/ (no build products needed): tools/report.py on a small fixture
# sweep directory written by the test itself; the static checks of tools/test.sh (test_checks.py).
add_test(NAME tools_python
         COMMAND ${ECOVIL_PYTHON} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(tools_python PROPERTIES LABELS "python;tools" TIMEOUT 120
                     ENVIRONMENT "ECOVIL_SOURCE_DIR=${PROJECT_SOURCE_DIR};SUMO_HOME=/usr/share/sumo")
