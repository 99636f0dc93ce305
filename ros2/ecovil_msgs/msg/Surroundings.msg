# Surroundings: server -> car. Best effort, keep last 1.
# Wire-compatible with ecovil::vil::Surroundings (idl/vil.idl), field for field; with the ROS 2 naming
# option the server publishes it as DDS type ecovil_msgs::msg::dds_::Surroundings_ on topic rt/ecovil/surroundings.
string<=64 ego_id             # DDS key in the IDL
uint64 tick
int64 sim_time_ms
int64 stamp_ns
int16 ego_lane_index          # the ego's lane after this tick's step (0 = rightmost)
SurroundingVehicle[<=64] vehicles
