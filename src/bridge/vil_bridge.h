#pragma once
// The two ends of the VIL link (VIL.md): VilBridge is the server's (takes ego states, publishes
// surroundings, SPaT, reference and status), CarBridge the car's (the stand-in car and tests).
// Each owns its participant, the five topics and its readers/writers. Set-up throws DdsError or
// std::invalid_argument; every per-tick call is non-blocking, makes no C++ heap allocation and
// does not throw (DDS errors come back as false / 0).
//
// A server tick (VIL.md "One tick"), with everything constructed before the loop:
//
//   VilBridge bridge({.domain_id = ..., .ego_id = "ego", .qos = {.ego_period_ns = 100'000'000}});
//   EgoMonitor monitor;                       // ego_monitor.h
//   std::array<EgoSample, 8> samples;
//   ...each tick:
//   const std::int64_t now_ns = NowNs();
//   const std::size_t n = bridge.TakeEgoSamples(samples, now_ns);             // 1. take
//   const EgoTick ego = monitor.Update({samples.data(), n}, now_ns, road_distance_fn);  // validate
//   if (ego.health == EgoHealth::kOk)
//     pose = ExtrapolateEgo(ego.newest.state, tick_time_ns, 500'000'000);      //    extrapolate
//   ... 2.-4. inject into SUMO, behaviours, step ...
//   bridge.PublishSurroundings(sur); for (signal in range) bridge.PublishSpat(spat);  // 5.-6.
//   bridge.DisposeSpat(id) for a signal that left the V2I range;
//   bridge.PublishReference(ref)   (a stopping reference while the ego is stale or rejected);
//   monitor.FillFaults(&status.faults);
//   bridge.FillFaults(&status.faults);      // deadline_missed, writer binding counters
//   bridge.PublishStatus(status);
//
// Messages (messages.h) have fixed capacity; build them once and refill them per tick.

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include "bridge/convert.h"
#include "bridge/dds.h"
#include "bridge/messages.h"
#include "bridge/qos.h"
#include "bridge/ros2_names.h"
#include "bridge/writer_guard.h"

namespace ecovil::bridge {

// Nanoseconds since the UNIX epoch, the clock of every *_ns stamp (dds_time()).
[[nodiscard]] inline std::int64_t NowNs() { return dds_time(); }

struct BridgeOptions {
  dds_domainid_t domain_id = DDS_DOMAIN_DEFAULT;
  std::string ego_id = "ego";  // the vehicle id the server follows / the car publishes
  QosOptions qos;
  // A directory of tools/vil-security.sh (DIR/server or DIR/car): DDS Security on (security.h).
  // Empty: plain DDS, nothing authenticated (development on loopback).
  std::string security_dir;
  // Refused writers and incompatible QoS, reported at once (on a DDS listener thread).
  BridgeEventFn on_event;
  // The car side (issue 21, VIL.md "The car believes only the server"): the car binds the first
  // reference writer whose sample is plausible (finite, speed -0.5 .. 60 m/s, |accel| <= 12 m/s^2)
  // and whose participant also writes the session status and the surroundings (as the server
  // does); SPaT, surroundings and status are then taken from that participant only (before a
  // reference is bound: from a participant that writes all three of reference, status and
  // surroundings). A writer of
  // the same participant re-created after this long a silence is followed; another participant
  // only after the bound writer has left (unmatched) and by the same arming rule.
  std::int64_t reference_hand_over_ns = 1'000'000'000;
  // The car: only writers of this participant (GUID prefix, 24 hex digits) are the server, on all
  // four server topics; empty: the arming rule above.
  std::string server_writer_pin;
  TopicNaming naming = TopicNaming::kEcovil;  // kRos2: ROS 2 topic / type names (ros2_names.h)
  // The server's ego binding (issue 21, writer_guard.h). Arming: while nothing is bound, a writer
  // is bound only by a sample within ego_arming->tolerance_m of (x_m, y_m) in the car's track
  // frame with |speed| <= max_speed_mps (the scenario's start pose, `ecovil pose`). Unset: the
  // first sample binds.
  struct ArmingPose {
    double x_m = 0.0;
    double y_m = 0.0;
    double tolerance_m = 5.0;
    double max_speed_mps = 3.0;
  };
  std::optional<ArmingPose> ego_arming;
  // Only writers of this participant (GUID prefix, 24 hex digits) may drive the ego; empty: any.
  std::string ego_writer_pin;
  // After the first binding only writers of the bound participant are bound (no automatic
  // hand-over to another participant); false: the old rule (any writer after one deadline).
  bool ego_same_participant_only = true;
  // Per-car identities (issue 21, security.h CarPartition): the DDS partition of the ego state,
  // "car_NAME" for car NAME; the server's ego reader and the car's ego writer use it. Empty: the
  // default partition. Under --security the permissions of tools/vil-security.sh add-car let car
  // NAME publish the ego state in car_NAME only, so a server reading car_NAME binds that car's
  // identity and DDS Security refuses every other one (the generic DIR/car publishes in the
  // default partition and never matches).
  std::string ego_partition;
  // With ego_partition set: a candidate is bound only once its samples have passed arming for
  // this long (WriterGuardOptions::claim_window_ns), so that two participants with one car's
  // identity (copied files) are both seen and neither is bound. Without a partition: no window
  // (the first passing sample binds).
  std::int64_t ego_claim_window_ns = 1'000'000'000;
  // Nothing is bound without the operator's ConfirmEgo (WriterGuardOptions::require_confirmation).
  bool ego_require_confirmation = false;
  // The participant's entity name, announced in discovery (the server's operator output shows
  // it, bridge/participant_info.h); empty: "ecovil_server" (VilBridge), "ecovil_car <ego_id>"
  // (CarBridge).
  std::string participant_name;
};

// The car's reader limits (QoS resource limits; a flood of distinct keys cannot grow memory
// beyond them, whoever sends it): SPaT instances (signals) and session status instances.
inline constexpr std::int32_t kCarMaxSpatSignals = 64;
inline constexpr std::int32_t kCarMaxStatusSessions = 2;

// The five topics of one participant.
class VilTopics {
 public:
  VilTopics(const Participant& participant, const QosOptions& qos,
            TopicNaming naming = TopicNaming::kEcovil);
  Topic ego_state;
  Topic surroundings;
  Topic spat;
  Topic ego_reference;
  Topic session_status;
};

class VilBridge {
 public:
  explicit VilBridge(const BridgeOptions& options);

  // Copies up to out.size() newly arrived samples of the configured ego id from the bound writer
  // into out (oldest first) and stamps them with arrival_ns. Samples of other vehicle ids and of
  // other writers never reach the reader (WriterGuard, counted there). Never blocks. Returns the
  // number written.
  std::size_t TakeEgoSamples(std::span<EgoSample> out, std::int64_t arrival_ns);

  [[nodiscard]] bool PublishSurroundings(const Surroundings& msg);
  [[nodiscard]] bool PublishSpat(const SignalTiming& msg);
  // Disposes a signal's instance (it left the V2I range); late joiners no longer receive it.
  [[nodiscard]] bool DisposeSpat(std::string_view signal_id);
  [[nodiscard]] bool PublishReference(const EgoReference& msg);
  [[nodiscard]] bool PublishStatus(const SessionStatus& msg);

  // Deadline-missed status of the ego-state reader (total count over all instances).
  [[nodiscard]] DeadlineMissed EgoDeadlineMissed() const {
    return ego_reader_.RequestedDeadlineMissed();
  }
  // Matched ego-state writers right now: more than one means a second publisher exists.
  [[nodiscard]] MatchedCount EgoWriters() const { return ego_reader_.Matched(); }
  // Car writers rejected for incompatible QoS (typically: no deadline offered).
  [[nodiscard]] std::uint32_t EgoIncompatibleQos() const {
    return ego_reader_.IncompatibleQosCount();
  }
  [[nodiscard]] MatchedCount ReferenceReaders() const { return reference_writer_.Matched(); }
  [[nodiscard]] std::uint64_t unknown_vehicle_samples() const {
    return ego_guard_.Counters().other_key;
  }
  [[nodiscard]] WriterGuardCounters EgoWriterCounters() const { return ego_guard_.Counters(); }
  // The bound ego writer's GUID, "" when none (allocates: for operator output).
  [[nodiscard]] std::string BoundEgoWriterText() const { return ego_guard_.BoundWriterText(); }
  // The tick's feedback to the writer binding: this writer's sample was accepted (see
  // WriterGuard::NoteAccepted).
  void NoteAcceptedEgoWriter(std::uint64_t publication_handle) {
    ego_guard_.NoteAccepted(publication_handle);
  }
  // The operator's decisions on the ego binding (WriterGuard::Pending / Confirm / Release).
  // The participant waiting to be bound (claim window, confirmation, first of two claimants).
  bool PendingEgoParticipant(GuidPrefix* participant) const {
    return ego_guard_.Pending(participant);
  }
  // The second of two claimants while nothing is bound.
  bool RivalEgoParticipant(GuidPrefix* participant) const { return ego_guard_.Rival(participant); }
  // That participant's next sample at the start pose binds; false when it has no verified writer.
  bool ConfirmEgo(const GuidPrefix& participant) { return ego_guard_.Confirm(participant); }
  // Unbinds now: the ego must arm again (and be confirmed again with ego_require_confirmation).
  void ReleaseEgo() { ego_guard_.Release(); }
  // The ego state's partition ("" the default).
  [[nodiscard]] const std::string& ego_partition() const { return ego_partition_; }
  // Readers of the server's topics not matched for an incompatible QoS.
  [[nodiscard]] std::uint64_t OutputIncompatibleQos() const;
  [[nodiscard]] bool secure() const { return secure_; }
  // Writes the bridge's counters (deadline_missed of the ego only, rejected_unknown_vehicle,
  // rejected_foreign_writer, writer_hand_overs, refused_writers); others untouched.
  void FillFaults(FaultCounters* faults) const;
  [[nodiscard]] const std::string& ego_id() const { return ego_id_; }
  [[nodiscard]] const Participant& participant() const { return participant_; }
  // This participant's GUID prefix, as a car pins it (`ecovil_standin --server-writer`).
  [[nodiscard]] std::string ParticipantPrefixText() const;
  [[nodiscard]] dds_entity_t ego_reader_handle() const { return ego_reader_.handle(); }

 private:
  std::string ego_id_;
  std::string ego_partition_;
  bool secure_;
  // Declaration order = construction order; the participant is destroyed last, the guard and the
  // listeners after it (they must outlive the reader and writers that call them).
  WriterGuard ego_guard_;
  WriterEvents surroundings_events_, spat_events_, reference_events_, status_events_;
  Participant participant_;
  VilTopics topics_;
  Subscriber ego_subscriber_;  // in options.ego_partition
  Reader<ecovil_vil_EgoState> ego_reader_;
  // The SPaT writer last: a car that joins late learns the server's reference, status and
  // surroundings writers (discovery announces them in creation order) before the SPaT history
  // arrives, which its filter takes from the server's participant only (CarBridge).
  Writer<ecovil_vil_EgoReference> reference_writer_;
  Writer<ecovil_vil_SessionStatus> status_writer_;
  Writer<ecovil_vil_Surroundings> surroundings_writer_;
  Writer<ecovil_vil_SignalPhaseTiming> spat_writer_;
  IdlSurroundingsBuffer surroundings_buf_;
  IdlSpatBuffer spat_buf_;
  IdlReferenceBuffer reference_buf_;
  ecovil_vil_SessionStatus status_buf_{};
};

class CarBridge {
 public:
  explicit CarBridge(const BridgeOptions& options);

  [[nodiscard]] bool PublishEgoState(const EgoState& msg);

  // Newest sample for this car's id since the last call; false when none arrived.
  bool TakeReference(EgoReference* out);
  bool TakeSurroundings(Surroundings* out);
  bool TakeStatus(SessionStatus* out);
  // Every signal's SPaT that arrived since the last call (one per signal with keep-last-1).
  std::size_t TakeSpat(std::span<SignalTiming> out);

  // Blocks until a reference, surroundings, SPaT or status sample is available, or timeout.
  int WaitForData(std::int64_t timeout_ns) const { return waitset_.Wait(timeout_ns); }
  [[nodiscard]] MatchedCount EgoStateReaders() const { return ego_writer_.Matched(); }
  [[nodiscard]] MatchedCount ReferenceWriters() const { return reference_reader_.Matched(); }
  // The reference comes from one writer only (the server's, BridgeOptions::server_writer_pin or
  // the arming rule); SPaT, surroundings and status from that writer's participant only.
  [[nodiscard]] WriterGuardCounters ReferenceWriterCounters() const {
    return reference_guard_.Counters();
  }
  [[nodiscard]] WriterGuardCounters SpatWriterCounters() const { return spat_guard_.Counters(); }
  [[nodiscard]] WriterGuardCounters SurroundingsWriterCounters() const {
    return surroundings_guard_.Counters();
  }
  [[nodiscard]] WriterGuardCounters StatusWriterCounters() const {
    return status_guard_.Counters();
  }
  // The bound server reference writer's GUID, "" when none (allocates: operator output).
  [[nodiscard]] std::string BoundServerText() const { return reference_guard_.BoundWriterText(); }
  [[nodiscard]] std::uint64_t EgoStateIncompatibleQos() const {
    return ego_events_.incompatible_qos();
  }
  [[nodiscard]] const std::string& ego_id() const { return ego_id_; }
  [[nodiscard]] const Participant& participant() const { return participant_; }

 private:
  std::string ego_id_;
  // Followers first: the reference guard's arming asks them for the server's other writers.
  WriterGuard surroundings_guard_, spat_guard_, status_guard_;
  WriterGuard reference_guard_;
  WriterEvents ego_events_;
  Participant participant_;
  VilTopics topics_;
  Publisher ego_publisher_;  // in options.ego_partition
  Writer<ecovil_vil_EgoState> ego_writer_;
  // Created in this order: a transient-local reader (status, SPaT) gets a server's history when it
  // matches, and its filter then asks the reference, surroundings and status guards about that
  // server's writers, which must be matched (verified) already.
  Reader<ecovil_vil_EgoReference> reference_reader_;
  Reader<ecovil_vil_Surroundings> surroundings_reader_;
  Reader<ecovil_vil_SessionStatus> status_reader_;
  Reader<ecovil_vil_SignalPhaseTiming> spat_reader_;
  WaitSet waitset_;
};

}  // namespace ecovil::bridge
