ecovil_layer(experiment PUBLIC_DEPS ecovil_core ecovil_sim ecovil_control
             nlohmann_json::nlohmann_json)
