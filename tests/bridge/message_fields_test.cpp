// The messages' field lists (bridge/messages.h) against the contract (idl/vil.idl and the ROS 2
// .msg files: same members, same order), and a round trip through the generated C types of every
// member of every message, each set to its own value.

#include <gtest/gtest.h>

#include <algorithm>
#include <regex>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "bridge/convert.h"
#include "bridge/messages.h"
#include "testing/text.h"

namespace ecovil::bridge {
namespace {

#define ECOVIL_NAME_OF(C, name) #name,
const std::vector<std::string> kEgoState = {ECOVIL_EGO_STATE_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kSurroundingVehicle = {
    ECOVIL_SURROUNDING_VEHICLE_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kSurroundings = {ECOVIL_SURROUNDINGS_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kGreenWindow = {ECOVIL_GREEN_WINDOW_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kSignalTiming = {ECOVIL_SIGNAL_TIMING_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kTrajectoryPoint = {
    ECOVIL_TRAJECTORY_POINT_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kEgoReference = {ECOVIL_EGO_REFERENCE_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kFaultCounters = {ECOVIL_FAULT_COUNTERS_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kTickStats = {ECOVIL_TICK_STATS_FIELDS(ECOVIL_NAME_OF, )};
const std::vector<std::string> kSessionStatus = {ECOVIL_SESSION_STATUS_FIELDS(ECOVIL_NAME_OF, )};
#undef ECOVIL_NAME_OF

std::string ReadSource(const std::string& rel) {
  const std::string text = ecovil::testing::ReadText(std::string(ECOVIL_SOURCE_DIR) + "/" + rel);
  EXPECT_FALSE(text.empty()) << rel;
  return text;
}

// Member names of `struct <name> { ... };` in the IDL, in order (comments and annotations removed).
std::vector<std::string> IdlMembers(const std::string& idl, const std::string& name) {
  const std::string text = std::regex_replace(idl, std::regex("//[^\n]*"), "");
  std::smatch m;
  EXPECT_TRUE(std::regex_search(text, m, std::regex("struct\\s+" + name + "\\s*\\{([^}]*)\\}")))
      << name;
  std::vector<std::string> members;
  const std::string body = m[1];
  const std::regex member("([A-Za-z_][A-Za-z0-9_]*)\\s*;");
  for (auto it = std::sregex_iterator(body.begin(), body.end(), member);
       it != std::sregex_iterator(); ++it)
    members.push_back((*it)[1]);
  return members;
}

// Field names of a ROS 2 .msg file, in order (constants `TYPE NAME=value` excluded).
std::vector<std::string> MsgFields(const std::string& msg) {
  std::vector<std::string> fields;
  std::istringstream in(msg);
  std::string line;
  const std::regex field("^\\s*[A-Za-z0-9_/<=\\[\\]]+\\s+([a-z_][a-z0-9_]*)\\s*(#.*)?$");
  for (std::smatch m; std::getline(in, line);) {
    if (std::regex_match(line, m, field)) fields.push_back(m[1]);
  }
  return fields;
}

TEST(MessageFields, ListsMatchTheIdlAndTheRos2MessagesMemberForMember) {
  const std::string idl = ReadSource("idl/vil.idl");
  const std::vector<std::pair<std::string, const std::vector<std::string>*>> types = {
      {"EgoState", &kEgoState},
      {"SurroundingVehicle", &kSurroundingVehicle},
      {"Surroundings", &kSurroundings},
      {"GreenWindow", &kGreenWindow},
      {"SignalPhaseTiming", &kSignalTiming},
      {"TrajectoryPoint", &kTrajectoryPoint},
      {"EgoReference", &kEgoReference},
      {"FaultCounters", &kFaultCounters},
      {"TickStats", &kTickStats},
      {"SessionStatus", &kSessionStatus}};
  for (const auto& [name, list] : types) {
    EXPECT_EQ(IdlMembers(idl, name), *list) << "idl/vil.idl struct " << name;
    EXPECT_EQ(MsgFields(ReadSource("ros2/ecovil_msgs/msg/" + name + ".msg")), *list)
        << name << ".msg";
  }
  EXPECT_EQ(kFaultCounters.size(), static_cast<std::size_t>(kFaultCounterCount));
  EXPECT_EQ(kFaultCounterCount, 19);
}

// ---- every member its own value -----------------------------------------------------------------
template <typename E>
constexpr int kEnumValues = 0;
template <>
constexpr int kEnumValues<VehicleKind> = 3;
template <>
constexpr int kEnumValues<PhaseState> = 10;
template <>
constexpr int kEnumValues<ReferenceMode> = 3;
template <>
constexpr int kEnumValues<EgoHealth> = 4;

void Fill(FixedId& v, int& k) { v = FixedId("id-" + std::to_string(++k)); }
void Fill(bool& v, int&) { v = true; }  // the default is false
template <typename T>
requires std::is_arithmetic_v<T>
void Fill(T& v, int& k) {
  v = static_cast<T>(++k);
  if constexpr (std::is_floating_point_v<T>) v += 0.25;  // not an integer either
}
template <typename E>
requires std::is_enum_v<E>
void Fill(E& v, int& k) {
  v = static_cast<E>(1 + (++k) % (kEnumValues<E> - 1));  // never the default (0)
}
void Fill(SurroundingVehicle& v, int& k);
void Fill(GreenWindow& v, int& k);
void Fill(TrajectoryPoint& v, int& k);
void Fill(FaultCounters& v, int& k);
void Fill(TickStats& v, int& k);
template <typename T, std::size_t N>
void Fill(FixedVector<T, N>& v, int& k) {
  v.resize(N);  // full: every element crosses, and FromIdl must keep all of them
  for (auto& e : v) Fill(e, k);
}
#define ECOVIL_FILL_MEMBER(C, name) Fill(v.name, k);
#define ECOVIL_FILL(Type, FIELDS) \
  void Fill(Type& v, int& k) { FIELDS(ECOVIL_FILL_MEMBER, ) }
ECOVIL_FILL(SurroundingVehicle, ECOVIL_SURROUNDING_VEHICLE_FIELDS)
ECOVIL_FILL(GreenWindow, ECOVIL_GREEN_WINDOW_FIELDS)
ECOVIL_FILL(TrajectoryPoint, ECOVIL_TRAJECTORY_POINT_FIELDS)
ECOVIL_FILL(FaultCounters, ECOVIL_FAULT_COUNTERS_FIELDS)
ECOVIL_FILL(TickStats, ECOVIL_TICK_STATS_FIELDS)
ECOVIL_FILL(EgoState, ECOVIL_EGO_STATE_FIELDS)
ECOVIL_FILL(Surroundings, ECOVIL_SURROUNDINGS_FIELDS)
ECOVIL_FILL(SignalTiming, ECOVIL_SIGNAL_TIMING_FIELDS)
ECOVIL_FILL(EgoReference, ECOVIL_EGO_REFERENCE_FIELDS)
ECOVIL_FILL(SessionStatus, ECOVIL_SESSION_STATUS_FIELDS)
#undef ECOVIL_FILL
#undef ECOVIL_FILL_MEMBER

// Each member differs from the default-constructed message's (so Fill reached it) — checked
// through operator== (defaulted: every member, independent of the lists).
template <typename Msg>
void ExpectEveryMemberSet(const Msg& m) {
  EXPECT_FALSE(m == Msg{});
}

template <typename Msg, typename Idl>
Msg RoundTrip(const Msg& in, Idl* idl) {
  ToIdl(in, idl);
  Msg out;
  if constexpr (std::is_class_v<Idl> && requires { idl->msg; }) {
    FromIdl(idl->msg, &out);
  } else {
    FromIdl(*idl, &out);
  }
  return out;
}

TEST(MessageFields, EveryMemberOfEveryMessageRoundTripsThroughTheIdlTypes) {
  int k = 0;
  EgoState ego;
  Fill(ego, k);
  ecovil_vil_EgoState ego_idl{};
  EXPECT_EQ(RoundTrip(ego, &ego_idl), ego);

  Surroundings sur;
  Fill(sur, k);
  IdlSurroundingsBuffer sur_idl;
  EXPECT_EQ(RoundTrip(sur, &sur_idl), sur);
  EXPECT_EQ(sur.vehicles.size(), kMaxSurroundingVehicles);

  SignalTiming spat;
  Fill(spat, k);
  IdlSpatBuffer spat_idl;
  EXPECT_EQ(RoundTrip(spat, &spat_idl), spat);

  EgoReference ref;
  Fill(ref, k);
  IdlReferenceBuffer ref_idl;
  EXPECT_EQ(RoundTrip(ref, &ref_idl), ref);

  SessionStatus status;
  Fill(status, k);
  ecovil_vil_SessionStatus status_idl{};
  EXPECT_EQ(RoundTrip(status, &status_idl), status);
  // The IDL side holds the values themselves, not only something that converts back.
  EXPECT_EQ(status_idl.faults.security_refusals, status.faults.security_refusals);
  EXPECT_EQ(status_idl.faults.rejected_implausible_accel, status.faults.rejected_implausible_accel);
  EXPECT_EQ(status_idl.tick_stats.wake_late_max_ns, status.tick_stats.wake_late_max_ns);
  EXPECT_EQ(spat_idl.msg.green_windows._length, kMaxGreenWindows);
  EXPECT_EQ(spat_idl.msg.green_windows._buffer[kMaxGreenWindows - 1].end_ms,
            spat.green_windows[kMaxGreenWindows - 1].end_ms);
  EXPECT_EQ(spat_idl.msg.green_windows._buffer[kMaxGreenWindows - 1].latest_start_ms,
            spat.green_windows[kMaxGreenWindows - 1].latest_start_ms);
  EXPECT_EQ(spat_idl.msg.green_windows._buffer[kMaxGreenWindows - 1].max_end_ms,
            spat.green_windows[kMaxGreenWindows - 1].max_end_ms);
  EXPECT_TRUE(spat_idl.msg.actuated);
}

// The SPaT bounds of actuated signals (J2735 minEndTime / maxEndTime) are in the contract.
TEST(MessageFields, SpatCarriesTheActuatedBounds) {
  const std::vector<std::string> window = {"start_ms", "end_ms", "latest_start_ms", "max_end_ms"};
  EXPECT_EQ(kGreenWindow, window);
  EXPECT_NE(std::find(kSignalTiming.begin(), kSignalTiming.end(), "actuated"), kSignalTiming.end());
  EXPECT_NE(std::find(kSignalTiming.begin(), kSignalTiming.end(), "max_end_time_ms"),
            kSignalTiming.end());
}

// A changed member is seen by the comparison the round trip relies on, for every member: the
// filled message differs from its copy with any single member reset.
TEST(MessageFields, EqualityTheRoundTripReliesOnSeesEveryMember) {
  int k = 0;
  SessionStatus s;
  Fill(s, k);
  ExpectEveryMemberSet(s);
#define ECOVIL_RESET_ONE(C, name)                   \
  {                                                 \
    SessionStatus t = s;                            \
    t.name = decltype(t.name){};                    \
    EXPECT_FALSE(t == s) << "SessionStatus." #name; \
  }
  ECOVIL_SESSION_STATUS_FIELDS(ECOVIL_RESET_ONE, )
#undef ECOVIL_RESET_ONE
#define ECOVIL_RESET_COUNTER(C, name)               \
  {                                                 \
    SessionStatus t = s;                            \
    t.faults.name = 0;                              \
    EXPECT_FALSE(t == s) << "FaultCounters." #name; \
  }
  ECOVIL_FAULT_COUNTERS_FIELDS(ECOVIL_RESET_COUNTER, )
#undef ECOVIL_RESET_COUNTER
  Surroundings sur;
  Fill(sur, k);
#define ECOVIL_RESET_VEHICLE_MEMBER(C, name)               \
  {                                                        \
    Surroundings t = sur;                                  \
    t.vehicles[kMaxSurroundingVehicles - 1].name = {};     \
    EXPECT_FALSE(t == sur) << "SurroundingVehicle." #name; \
  }
  ECOVIL_SURROUNDING_VEHICLE_FIELDS(ECOVIL_RESET_VEHICLE_MEMBER, )
#undef ECOVIL_RESET_VEHICLE_MEMBER
}

TEST(MessageFields, EveryFaultCounterIsVisitedOnceInListOrder) {
  FaultCounters f;
  int k = 0;
  Fill(f, k);
  std::vector<std::string> names;
  std::uint64_t expected = 0;
  ForEachFaultCounter(f, [&](const char* name, std::uint64_t v) {
    names.emplace_back(name);
    EXPECT_EQ(v, ++expected) << name;  // Fill numbered them 1, 2, ... in list order
  });
  EXPECT_EQ(names, kFaultCounters);
}

}  // namespace
}  // namespace ecovil::bridge
