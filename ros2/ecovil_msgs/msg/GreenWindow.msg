# A green window of SignalPhaseTiming, absolute sim times.
# Wire-compatible with ecovil::vil::GreenWindow (idl/vil.idl), field for field; with the ROS 2 naming
# option the server publishes it as DDS type ecovil_msgs::msg::dds_::GreenWindow_ .
int64 start_ms          # green onset (actuated: the earliest)
int64 end_ms            # end of the amber after it: [start_ms, end_ms) is green + amber (actuated: the earliest, J2735 minEndTime)
int64 latest_start_ms   # latest possible onset; = start_ms for fixed time
int64 max_end_ms        # latest possible end (J2735 maxEndTime); = end_ms for fixed time
