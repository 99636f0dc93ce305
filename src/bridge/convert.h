#pragma once
// Conversions between the bridge's C++ messages (messages.h) and the idlc-generated C types
// ("vil.h"). No heap: the generated messages' bounded sequences point at inline storage owned by
// the Idl*Buffer holders below. Values out of an enum's range map to its "unknown" member.

#include <array>

#include "bridge/messages.h"
#include "vil.h"

namespace ecovil::bridge {

// A generated message with its sequence buffer inline; move and copy are disabled because the
// message points into the holder itself.
template <typename Msg, typename Elem, std::size_t N>
struct IdlSequenceBuffer {
  Msg msg{};
  std::array<Elem, N> storage{};
  IdlSequenceBuffer() = default;
  IdlSequenceBuffer(const IdlSequenceBuffer&) = delete;
  IdlSequenceBuffer& operator=(const IdlSequenceBuffer&) = delete;
};

struct IdlSurroundingsBuffer
    : IdlSequenceBuffer<ecovil_vil_Surroundings, ecovil_vil_SurroundingVehicle,
                        kMaxSurroundingVehicles> {
  IdlSurroundingsBuffer() {
    msg.vehicles._buffer = storage.data();
    msg.vehicles._maximum = static_cast<std::uint32_t>(storage.size());
    msg.vehicles._release = false;
  }
};
struct IdlSpatBuffer
    : IdlSequenceBuffer<ecovil_vil_SignalPhaseTiming, ecovil_vil_GreenWindow, kMaxGreenWindows> {
  IdlSpatBuffer() {
    msg.green_windows._buffer = storage.data();
    msg.green_windows._maximum = static_cast<std::uint32_t>(storage.size());
    msg.green_windows._release = false;
  }
};
struct IdlReferenceBuffer
    : IdlSequenceBuffer<ecovil_vil_EgoReference, ecovil_vil_TrajectoryPoint, kMaxTrajectoryPoints> {
  IdlReferenceBuffer() {
    msg.trajectory._buffer = storage.data();
    msg.trajectory._maximum = static_cast<std::uint32_t>(storage.size());
    msg.trajectory._release = false;
  }
};

void ToIdl(const EgoState& in, ecovil_vil_EgoState* out);
void ToIdl(const Surroundings& in, IdlSurroundingsBuffer* out);
void ToIdl(const SignalTiming& in, IdlSpatBuffer* out);
void ToIdl(const EgoReference& in, IdlReferenceBuffer* out);
void ToIdl(const SessionStatus& in, ecovil_vil_SessionStatus* out);

// Sequence elements beyond the C++ capacity (a foreign writer) are dropped.
void FromIdl(const ecovil_vil_EgoState& in, EgoState* out);
void FromIdl(const ecovil_vil_Surroundings& in, Surroundings* out);
void FromIdl(const ecovil_vil_SignalPhaseTiming& in, SignalTiming* out);
void FromIdl(const ecovil_vil_EgoReference& in, EgoReference* out);
void FromIdl(const ecovil_vil_SessionStatus& in, SessionStatus* out);

}  // namespace ecovil::bridge
