#include "bridge/ros2_names.h"

#include <cstddef>
#include <string_view>

#include "bridge/messages.h"
#include "ecovil_msgs_dds.h"
#include "vil.h"

namespace ecovil::bridge {

std::string TopicName(const char* ecovil_topic, TopicNaming naming) {
  std::string_view t(ecovil_topic);
  if (naming == TopicNaming::kEcovil) return std::string(t);
  constexpr std::string_view kPrefix = "ecovil_";
  if (t.substr(0, kPrefix.size()) == kPrefix) t.remove_prefix(kPrefix.size());
  return "rt/ecovil/" + std::string(t);
}

std::string TypeName(const char* idl_type_name, TopicNaming naming) {
  std::string_view t(idl_type_name);
  if (naming == TopicNaming::kEcovil) return std::string(t);
  const auto last = t.rfind("::");
  if (last != std::string_view::npos) t.remove_prefix(last + 2);
  return std::string(kRos2Package) + "::msg::dds_::" + std::string(t) + "_";
}

namespace {

// The ROS 2 descriptors serialise the ecovil structs: the generated C layouts must be identical,
// member by member (the IDL enums are 4 bytes, the .msg fields int32).
#define ECOVIL_SAME_LAYOUT(T)                                                        \
  static_assert(sizeof(ecovil_vil_##T) == sizeof(ecovil_msgs_msg_dds__##T##_) &&     \
                    alignof(ecovil_vil_##T) == alignof(ecovil_msgs_msg_dds__##T##_), \
                "ecovil::vil::" #T " and ecovil_msgs/msg/" #T " differ in size")
#define ECOVIL_SAME_MEMBER(T, m)                                                              \
  static_assert(offsetof(ecovil_vil_##T, m) == offsetof(ecovil_msgs_msg_dds__##T##_, m##_) && \
                    sizeof(ecovil_vil_##T::m) == sizeof(ecovil_msgs_msg_dds__##T##_::m##_),   \
                "ecovil::vil::" #T "." #m " and ecovil_msgs/msg/" #T "." #m " differ")
// Member by member from the messages' field lists (messages.h; the list order is the IDL's).
#define ECOVIL_SAME_TYPE(T, FIELDS) \
  ECOVIL_SAME_LAYOUT(T);            \
  FIELDS(ECOVIL_SAME_MEMBER_OF, T)
#define ECOVIL_SAME_MEMBER_OF(T, m) ECOVIL_SAME_MEMBER(T, m);
ECOVIL_SAME_TYPE(EgoState, ECOVIL_EGO_STATE_FIELDS);
ECOVIL_SAME_TYPE(SurroundingVehicle, ECOVIL_SURROUNDING_VEHICLE_FIELDS);
ECOVIL_SAME_TYPE(Surroundings, ECOVIL_SURROUNDINGS_FIELDS);
ECOVIL_SAME_TYPE(GreenWindow, ECOVIL_GREEN_WINDOW_FIELDS);
ECOVIL_SAME_TYPE(SignalPhaseTiming, ECOVIL_SIGNAL_TIMING_FIELDS);
ECOVIL_SAME_TYPE(TrajectoryPoint, ECOVIL_TRAJECTORY_POINT_FIELDS);
ECOVIL_SAME_TYPE(EgoReference, ECOVIL_EGO_REFERENCE_FIELDS);
ECOVIL_SAME_TYPE(FaultCounters, ECOVIL_FAULT_COUNTERS_FIELDS);
ECOVIL_SAME_TYPE(TickStats, ECOVIL_TICK_STATS_FIELDS);
ECOVIL_SAME_TYPE(SessionStatus, ECOVIL_SESSION_STATUS_FIELDS);
#undef ECOVIL_SAME_MEMBER_OF
#undef ECOVIL_SAME_TYPE
#undef ECOVIL_SAME_MEMBER
#undef ECOVIL_SAME_LAYOUT

}  // namespace

const dds_topic_descriptor_t* Descriptor(const dds_topic_descriptor_t* idl, TopicNaming naming) {
  if (naming == TopicNaming::kEcovil) return idl;
  if (idl == &ecovil_vil_EgoState_desc) return &ecovil_msgs_msg_dds__EgoState__desc;
  if (idl == &ecovil_vil_Surroundings_desc) return &ecovil_msgs_msg_dds__Surroundings__desc;
  if (idl == &ecovil_vil_SignalPhaseTiming_desc)
    return &ecovil_msgs_msg_dds__SignalPhaseTiming__desc;
  if (idl == &ecovil_vil_EgoReference_desc) return &ecovil_msgs_msg_dds__EgoReference__desc;
  if (idl == &ecovil_vil_SessionStatus_desc) return &ecovil_msgs_msg_dds__SessionStatus__desc;
  return idl;  // not a VIL topic type
}

}  // namespace ecovil::bridge
