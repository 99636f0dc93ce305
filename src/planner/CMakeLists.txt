ecovil_layer(planner PUBLIC_DEPS ecovil_core)
