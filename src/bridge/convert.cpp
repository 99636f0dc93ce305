#include "bridge/convert.h"

#include <cstring>
#include <string_view>
#include <type_traits>

// Every conversion is generated from the messages' field lists (messages.h): Put copies a C++
// member into the generated C member of the same name, Get the other way, by the member's type
// (id, number, enum, nested struct, bounded sequence).
namespace ecovil::bridge {
namespace {

static_assert(ecovil_vil_kMaxIdLength == kMaxIdLength);
static_assert(sizeof(ecovil_vil_Id) == kMaxIdLength + 1);
static_assert(ecovil_vil_kMaxSurroundingVehicles == kMaxSurroundingVehicles);
static_assert(ecovil_vil_kMaxGreenWindows == kMaxGreenWindows);
static_assert(ecovil_vil_kMaxTrajectoryPoints == kMaxTrajectoryPoints);

// ---- a field list covers its struct: the number of members of an aggregate ----------------------
struct AnyMember {
  template <typename T>
  constexpr operator T() const;  // NOLINT(google-explicit-constructor): only in unevaluated use
};
template <typename T, typename... Members>
constexpr std::size_t MemberCount() {
  if constexpr (requires { T{Members{}..., AnyMember{}}; }) {
    return MemberCount<T, Members..., AnyMember>();
  } else {
    return sizeof...(Members);
  }
}
#define ECOVIL_COUNT_MEMBER(C, name) +1
#define ECOVIL_LIST_COVERS(Type, FIELDS)                                \
  static_assert(MemberCount<Type>() == 0 FIELDS(ECOVIL_COUNT_MEMBER, ), \
                #Type ": a member is missing from " #FIELDS " (messages.h)")
ECOVIL_LIST_COVERS(EgoState, ECOVIL_EGO_STATE_FIELDS);
ECOVIL_LIST_COVERS(SurroundingVehicle, ECOVIL_SURROUNDING_VEHICLE_FIELDS);
ECOVIL_LIST_COVERS(Surroundings, ECOVIL_SURROUNDINGS_FIELDS);
ECOVIL_LIST_COVERS(GreenWindow, ECOVIL_GREEN_WINDOW_FIELDS);
ECOVIL_LIST_COVERS(SignalTiming, ECOVIL_SIGNAL_TIMING_FIELDS);
ECOVIL_LIST_COVERS(TrajectoryPoint, ECOVIL_TRAJECTORY_POINT_FIELDS);
ECOVIL_LIST_COVERS(EgoReference, ECOVIL_EGO_REFERENCE_FIELDS);
ECOVIL_LIST_COVERS(FaultCounters, ECOVIL_FAULT_COUNTERS_FIELDS);
ECOVIL_LIST_COVERS(TickStats, ECOVIL_TICK_STATS_FIELDS);
ECOVIL_LIST_COVERS(SessionStatus, ECOVIL_SESSION_STATUS_FIELDS);
#undef ECOVIL_LIST_COVERS
#undef ECOVIL_COUNT_MEMBER

// ---- ids
// -----------------------------------------------------------------------------------------
void Put(const FixedId& in, ecovil_vil_Id& out) {
  const std::string_view s = in.view();
  std::memcpy(out, s.data(), s.size());
  out[s.size()] = '\0';
}
// The generated id is a char[65]; a foreign writer's string is NUL-terminated by the
// deserialiser, strnlen guards anyway.
void Get(const ecovil_vil_Id& in, FixedId& out) {
  out = FixedId(std::string_view(in, strnlen(in, sizeof(ecovil_vil_Id))));
}

// ---- numbers and booleans (lane_index: int <-> the IDL's short) ---------------------------------
template <typename A, typename B>
requires(std::is_arithmetic_v<A>&& std::is_arithmetic_v<B>) void Put(const A& in, B& out) {
  out = static_cast<B>(in);
}
template <typename A, typename B>
requires(std::is_arithmetic_v<A>&& std::is_arithmetic_v<B>) void Get(const B& in, A& out) {
  out = static_cast<A>(in);
}

// ---- enums: same order as the IDL's; a value out of range (a foreign writer) reads as the first
// member ("unknown": kHv, kUnavailable, kFreeFlow, kNoData) -------------------------------------
template <typename E>
struct EnumCount;
template <>
struct EnumCount<VehicleKind> {
  static constexpr int kValue = 3;
};
template <>
struct EnumCount<PhaseState> {
  static constexpr int kValue = 10;
};
template <>
struct EnumCount<ReferenceMode> {
  static constexpr int kValue = 3;
};
template <>
struct EnumCount<EgoHealth> {
  static constexpr int kValue = 4;
};
static_assert(static_cast<int>(VehicleKind::kHv) == ecovil_vil_VEHICLE_KIND_HV);
static_assert(static_cast<int>(VehicleKind::kCav) == ecovil_vil_VEHICLE_KIND_CAV);
static_assert(static_cast<int>(PhaseState::kCautionConflictingTraffic) ==
              ecovil_vil_PHASE_CAUTION_CONFLICTING_TRAFFIC);
static_assert(static_cast<int>(PhaseState::kStopAndRemain) == ecovil_vil_PHASE_STOP_AND_REMAIN);
static_assert(static_cast<int>(ReferenceMode::kStopping) == ecovil_vil_REFERENCE_MODE_STOPPING);
static_assert(static_cast<int>(EgoHealth::kRejected) == ecovil_vil_EGO_HEALTH_REJECTED);

template <typename E, typename CEnum>
requires(std::is_enum_v<E>&& std::is_enum_v<CEnum>) void Put(const E& in, CEnum& out) {
  out = static_cast<CEnum>(in);
}
// Reads the generated C enum as its integer: loading an out-of-range value through the C++ enum
// type would be undefined behaviour.
template <typename E, typename CEnum>
requires(std::is_enum_v<E>&& std::is_enum_v<CEnum>) void Get(const CEnum& in, E& out) {
  std::underlying_type_t<CEnum> raw{};
  static_assert(sizeof(raw) == sizeof(in));
  std::memcpy(&raw, &in, sizeof(raw));
  const int v = static_cast<int>(raw);
  out = (v >= 0 && v < EnumCount<E>::kValue) ? static_cast<E>(v) : static_cast<E>(0);
}

// The struct conversions (defined below) are declared first: the sequence templates call them.
#define ECOVIL_DECLARE_CONVERSIONS(Type, IdlType) \
  void Put(const Type& in, IdlType& out);         \
  void Get(const IdlType& in, Type& out);
ECOVIL_DECLARE_CONVERSIONS(SurroundingVehicle, ecovil_vil_SurroundingVehicle)
ECOVIL_DECLARE_CONVERSIONS(GreenWindow, ecovil_vil_GreenWindow)
ECOVIL_DECLARE_CONVERSIONS(TrajectoryPoint, ecovil_vil_TrajectoryPoint)
#undef ECOVIL_DECLARE_CONVERSIONS

// ---- bounded sequences: the generated message's buffer is the holder's inline storage
// (convert.h); elements beyond either side's capacity are dropped
// ------------------------------------------
template <typename T, std::size_t N, typename Seq>
requires requires(Seq s) {
  s._buffer;
  s._maximum;
}
void Put(const FixedVector<T, N>& in, Seq& out) {
  const std::size_t count = in.size() < out._maximum ? in.size() : out._maximum;
  for (std::size_t i = 0; i < count; ++i) Put(in[i], out._buffer[i]);
  out._length = static_cast<std::uint32_t>(count);
}
template <typename T, std::size_t N, typename Seq>
requires requires(Seq s) {
  s._buffer;
  s._maximum;
}
void Get(const Seq& in, FixedVector<T, N>& out) {
  out.clear();
  for (std::uint32_t i = 0; i < in._length; ++i) {
    T v;
    Get(in._buffer[i], v);
    if (!out.push_back(v)) break;
  }
}

// ---- structs: one Put / Get pair per message, member by member from its field list
// ---------------
#define ECOVIL_PUT_MEMBER(C, name) Put(in.name, out.name);
#define ECOVIL_GET_MEMBER(C, name) Get(in.name, out.name);
#define ECOVIL_CONVERSIONS(Type, IdlType, FIELDS)                        \
  void Put(const Type& in, IdlType& out) { FIELDS(ECOVIL_PUT_MEMBER, ) } \
  void Get(const IdlType& in, Type& out) { FIELDS(ECOVIL_GET_MEMBER, ) }
ECOVIL_CONVERSIONS(SurroundingVehicle, ecovil_vil_SurroundingVehicle,
                   ECOVIL_SURROUNDING_VEHICLE_FIELDS)
ECOVIL_CONVERSIONS(GreenWindow, ecovil_vil_GreenWindow, ECOVIL_GREEN_WINDOW_FIELDS)
ECOVIL_CONVERSIONS(TrajectoryPoint, ecovil_vil_TrajectoryPoint, ECOVIL_TRAJECTORY_POINT_FIELDS)
ECOVIL_CONVERSIONS(FaultCounters, ecovil_vil_FaultCounters, ECOVIL_FAULT_COUNTERS_FIELDS)
ECOVIL_CONVERSIONS(TickStats, ecovil_vil_TickStats, ECOVIL_TICK_STATS_FIELDS)
ECOVIL_CONVERSIONS(EgoState, ecovil_vil_EgoState, ECOVIL_EGO_STATE_FIELDS)
ECOVIL_CONVERSIONS(Surroundings, ecovil_vil_Surroundings, ECOVIL_SURROUNDINGS_FIELDS)
ECOVIL_CONVERSIONS(SignalTiming, ecovil_vil_SignalPhaseTiming, ECOVIL_SIGNAL_TIMING_FIELDS)
ECOVIL_CONVERSIONS(EgoReference, ecovil_vil_EgoReference, ECOVIL_EGO_REFERENCE_FIELDS)
ECOVIL_CONVERSIONS(SessionStatus, ecovil_vil_SessionStatus, ECOVIL_SESSION_STATUS_FIELDS)
#undef ECOVIL_CONVERSIONS
#undef ECOVIL_GET_MEMBER
#undef ECOVIL_PUT_MEMBER

}  // namespace

void ToIdl(const EgoState& in, ecovil_vil_EgoState* out) { Put(in, *out); }
void ToIdl(const Surroundings& in, IdlSurroundingsBuffer* out) { Put(in, out->msg); }
void ToIdl(const SignalTiming& in, IdlSpatBuffer* out) { Put(in, out->msg); }
void ToIdl(const EgoReference& in, IdlReferenceBuffer* out) { Put(in, out->msg); }
void ToIdl(const SessionStatus& in, ecovil_vil_SessionStatus* out) { Put(in, *out); }

void FromIdl(const ecovil_vil_EgoState& in, EgoState* out) { Get(in, *out); }
void FromIdl(const ecovil_vil_Surroundings& in, Surroundings* out) { Get(in, *out); }
void FromIdl(const ecovil_vil_SignalPhaseTiming& in, SignalTiming* out) { Get(in, *out); }
void FromIdl(const ecovil_vil_EgoReference& in, EgoReference* out) { Get(in, *out); }
void FromIdl(const ecovil_vil_SessionStatus& in, SessionStatus* out) { Get(in, *out); }

}  // namespace ecovil::bridge
