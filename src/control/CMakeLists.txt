ecovil_layer(control PUBLIC_DEPS ecovil_core ecovil_planner Eigen3::Eigen)
