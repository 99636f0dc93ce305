# The SUMO adapter depends on core and libsumo only (hosted controllers are experiment glue).
ecovil_layer(sim PUBLIC_DEPS ecovil_core SUMO::libsumocpp)
# Debian's libsumocpp is built with sumo-gui inside (libsumo's GUI mode, `ecovil run --gui`); this
# exposes libsumo::GUI's view functions (screenshot, trackVehicle, setBoundary) in its header.
target_compile_definitions(ecovil_sim PRIVATE HAVE_LIBSUMOGUI)
