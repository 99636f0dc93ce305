# Python module `ecovil` (pybind11): the native part _ecovil (planner, scenario runs) plus the
# pure-Python package (run / sweep loaders). The build tree gets an importable copy in
# <build>/python (PYTHONPATH for the tests); install() puts it into Debian's dist-packages.
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${ECOVIL_PYTHON})
find_package(pybind11 CONFIG REQUIRED)

set(_pkg ${PROJECT_BINARY_DIR}/python/ecovil)
pybind11_add_module(_ecovil module.cpp)
target_link_libraries(_ecovil PRIVATE ecovil_core ecovil_planner ecovil_experiment)
set_target_properties(_ecovil PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${_pkg})
# The pure-Python files next to the extension (copied at build time, so edits are picked up), with
# the type stubs (*.pyi) and the PEP 561 marker py.typed.
file(GLOB _py CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/ecovil/*.py
     ${CMAKE_CURRENT_SOURCE_DIR}/ecovil/*.pyi ${CMAKE_CURRENT_SOURCE_DIR}/ecovil/py.typed)
add_custom_command(TARGET _ecovil POST_BUILD
                   COMMAND ${CMAKE_COMMAND} -E copy_if_different ${_py} ${_pkg}/)

set(ECOVIL_PYTHON_INSTALL_DIR lib/python3/dist-packages/ecovil CACHE STRING
    "where install() puts the Python package (relative to the prefix)")
install(TARGETS _ecovil LIBRARY DESTINATION ${ECOVIL_PYTHON_INSTALL_DIR})
install(FILES ${_py} DESTINATION ${ECOVIL_PYTHON_INSTALL_DIR})
