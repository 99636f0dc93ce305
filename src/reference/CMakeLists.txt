ecovil_layer(reference PUBLIC_DEPS ecovil_core ecovil_planner ecovil_control PkgConfig::IPOPT)
