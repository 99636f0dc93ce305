# DDS layer: generated types from idl/, RAII wrappers over the Cyclone C API, QoS, topics.
ecovil_layer(bridge PUBLIC_DEPS ecovil_core CycloneDDS::ddsc)
