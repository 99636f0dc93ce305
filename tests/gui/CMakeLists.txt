# The live view (`ecovil run --gui`, libsumo's GUI mode) under a virtual X display (Xvfb, package
# xvfb): the screenshot shows the ego and the vehicle kinds in their colours, and the GUI run's
# outputs equal a headless run's. Labels slow;gui; about 10 s.
find_program(XVFB Xvfb)
if(XVFB)
  add_test(NAME gui_live_view_screenshot
           COMMAND ${ECOVIL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.py $<TARGET_FILE:ecovil>
                   ${PROJECT_SOURCE_DIR}/scenarios/synthetic.yaml ${XVFB})
  set_tests_properties(gui_live_view_screenshot PROPERTIES LABELS "slow;gui" TIMEOUT 120
                       ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
  # `ecovil serve --gui` with the stand-in car on loopback DDS (domain 213): screenshot colours,
  # the ego tracked, the session and its recording complete. About 20 s (a 16 s real-time session).
  add_test(NAME gui_serve_view_screenshot
           COMMAND ${ECOVIL_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/serve_view_test.py $<TARGET_FILE:ecovil>
                   $<TARGET_FILE:ecovil_standin> ${PROJECT_SOURCE_DIR}/scenarios/vil-short.yaml
                   ${PROJECT_SOURCE_DIR}/tests/bridge/loopback.xml ${XVFB})
  set_tests_properties(gui_serve_view_screenshot PROPERTIES LABELS "slow;gui;dds" TIMEOUT 120
                       ENVIRONMENT "SUMO_HOME=/usr/share/sumo")
else()
  message(STATUS "Xvfb not found: the sumo-gui live-view test is not registered (install xvfb)")
endif()
