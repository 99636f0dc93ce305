ecovil_layer(sim PUBLIC_DEPS ecovil_core ecovil_control ecovil_planner SUMO::libsumocpp)
