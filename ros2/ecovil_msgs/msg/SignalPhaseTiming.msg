# SPaT: server -> car, one instance per signal in V2I range. Reliable, transient local.
# Wire-compatible with ecovil::vil::SignalPhaseTiming (idl/vil.idl), field for field; with the ROS 2 naming
# option the server publishes it as DDS type ecovil_msgs::msg::dds_::SignalPhaseTiming_ on topic rt/ecovil/spat.
int32 PHASE_UNAVAILABLE=0     # MovementPhaseState after SAE J2735
int32 PHASE_DARK=1
int32 PHASE_STOP_THEN_PROCEED=2
int32 PHASE_STOP_AND_REMAIN=3
int32 PHASE_PRE_MOVEMENT=4
int32 PHASE_PERMISSIVE_MOVEMENT_ALLOWED=5
int32 PHASE_PROTECTED_MOVEMENT_ALLOWED=6
int32 PHASE_PERMISSIVE_CLEARANCE=7
int32 PHASE_PROTECTED_CLEARANCE=8
int32 PHASE_CAUTION_CONFLICTING_TRAFFIC=9
string<=64 signal_id          # DDS key in the IDL
int64 sim_time_ms
int64 stamp_ns
float64 route_position_m      # stop line, along the ego's route
float64 distance_from_ego_m
int32 event_state             # PHASE_*
int64 min_end_time_ms         # J2735 minEndTime of the current state
int64 max_end_time_ms         # J2735 maxEndTime (= min for fixed time)
int64 likely_end_time_ms      # = min_end_time_ms
int64 time_to_change_ms
int32 cycle_ms                # 0 when not periodic (actuated)
bool actuated                 # min and max end times may differ
GreenWindow[<=8] green_windows
