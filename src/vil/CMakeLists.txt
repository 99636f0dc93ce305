# Vehicle-in-the-loop session (VIL.md): frame transform, the tick, recording and replay, the
# real-time server loop over the DDS bridge.
ecovil_layer(vil PUBLIC_DEPS ecovil_experiment ecovil_bridge ecovil_sim ecovil_core
             PRIVATE_DEPS nlohmann_json::nlohmann_json)
