#include "bridge/vil_bridge.h"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <cstring>
#include <memory>
#include <stdexcept>

#include "bridge/ego_validator.h"
#include "bridge/security.h"
#include "core/check.h"

namespace ecovil::bridge {
namespace {

const std::string& CheckedEgoId(const BridgeOptions& o) {
  if (o.ego_id.empty() || o.ego_id.size() > kMaxIdLength)
    throw std::invalid_argument("BridgeOptions: ego_id must have 1.." +
                                std::to_string(kMaxIdLength) + " characters");
  core::RequireValid(o.qos, "BridgeOptions.qos");
  if (o.ego_claim_window_ns < 0)
    throw std::invalid_argument("BridgeOptions: ego_claim_window_ns must be >= 0");
  if (!o.ego_partition.empty() && (o.ego_partition.size() > 128 ||
                                   o.ego_partition.find_first_of("*?[]\\") != std::string::npos))
    throw std::invalid_argument("BridgeOptions: ego_partition '" + o.ego_partition +
                                "': a partition name without wildcards, at most 128 characters "
                                "(CarPartition makes car_NAME)");
  return o.ego_id;
}

bool IdEquals(const ecovil_vil_Id id, const std::string& s) {
  return strnlen(id, sizeof(ecovil_vil_Id)) == s.size() && std::memcmp(id, s.data(), s.size()) == 0;
}

Qos ParticipantQos(const BridgeOptions& o) {
  return o.security_dir.empty() ? Qos() : SecureParticipantQos(o.security_dir);
}

Participant MakeParticipant(const BridgeOptions& o, const std::string& default_name) {
  const Qos q = ParticipantQos(o);
  const std::string& name = o.participant_name.empty() ? default_name : o.participant_name;
  dds_qset_entity_name(q.get(), name.c_str());
  return Participant(o.domain_id, &q);
}

WriterGuardOptions EgoGuardOptions(const BridgeOptions& o) {
  WriterGuardOptions g;
  g.key = o.ego_id;
  g.type_name = Descriptor(&ecovil_vil_EgoState_desc, o.naming)->m_typename;
  g.what = "ego state";
  // Hand-over after one deadline of silence (the reader's staleness threshold); without a
  // deadline QoS, three periods.
  const std::int64_t deadline_ns = EgoDeadlineNs(o.qos);
  g.hand_over_after_ns = deadline_ns == DDS_INFINITY ? 3 * o.qos.ego_period_ns : deadline_ns;
  g.on_event = o.on_event;
  g.same_participant_only = o.ego_same_participant_only;
  g.pin_guid_prefix = o.ego_writer_pin;
  g.require_confirmation = o.ego_require_confirmation;
  g.claim_window_ns = o.ego_partition.empty() ? 0 : o.ego_claim_window_ns;
  if (o.ego_arming) {
    const BridgeOptions::ArmingPose a = *o.ego_arming;
    g.arm = [a](const void* sample) {
      const auto* s = static_cast<const ecovil_vil_EgoState*>(sample);
      // NaN fails both comparisons: not armed.
      return std::hypot(s->x_m - a.x_m, s->y_m - a.y_m) <= a.tolerance_m &&
             std::abs(s->speed_mps) <= a.max_speed_mps;
    };
  }
  g.describe = [](const void* sample) {
    const auto* s = static_cast<const ecovil_vil_EgoState*>(sample);
    char buf[160];
    std::snprintf(buf, sizeof buf, "x %s m, y %s m, %s m/s, publisher_id %016llx",
                  BoundedNumber(s->x_m).data(), BoundedNumber(s->y_m).data(),
                  BoundedNumber(s->speed_mps).data(),
                  static_cast<unsigned long long>(s->publisher_id));
    return std::string(buf);
  };
  return g;
}

// The car's reference binding (BridgeOptions::server_writer_pin / reference_hand_over_ns).
// surroundings / status: the follower guards that know the server's other writers.
WriterGuardOptions ReferenceGuardOptions(const BridgeOptions& o, const WriterGuard* surroundings,
                                         const WriterGuard* status) {
  WriterGuardOptions g;
  g.key = o.ego_id;
  g.type_name = Descriptor(&ecovil_vil_EgoReference_desc, o.naming)->m_typename;
  g.what = "ego reference";
  g.hand_over_after_ns = o.reference_hand_over_ns;
  g.on_event = o.on_event;
  g.pin_guid_prefix = o.server_writer_pin;
  g.same_participant_only = true;
  g.release_when_gone = true;
  g.arm = [](const void* sample) {
    const auto* r = static_cast<const ecovil_vil_EgoReference*>(sample);
    // NaN fails every comparison: not plausible.
    return r->speed_mps >= -0.5 && r->speed_mps <= 60.0 && std::abs(r->accel_mps2) <= 12.0;
  };
  g.arm_participant = [surroundings, status](const GuidPrefix& p) {
    return surroundings->HasWriterOf(p) && status->HasWriterOf(p);
  };
  g.describe = [](const void* sample) {
    const auto* r = static_cast<const ecovil_vil_EgoReference*>(sample);
    char buf[96];
    std::snprintf(buf, sizeof buf, "speed %s m/s, accel %s m/s^2",
                  BoundedNumber(r->speed_mps).data(), BoundedNumber(r->accel_mps2).data());
    return std::string(buf);
  };
  return g;
}

// A car reader that takes its topic from the server's participant only (the reference binding).
WriterGuardOptions FollowerGuardOptions(const BridgeOptions& o, const dds_topic_descriptor_t* desc,
                                        const char* what, bool any_key,
                                        const WriterGuard* reference) {
  WriterGuardOptions g;
  g.key = o.ego_id;
  g.any_key = any_key;
  g.type_name = Descriptor(desc, o.naming)->m_typename;
  g.what = what;
  g.on_event = o.on_event;
  g.pin_guid_prefix = o.server_writer_pin;
  g.follow = reference;
  return g;
}

// Keep-last-1 readers with resource limits: at most `instances` instances of one sample each.
Qos Limited(Qos q, std::int32_t instances) {
  dds_qset_resource_limits(q.get(), instances, instances, 1);
  return q;
}

// Installs the guard's filter on the reader's topic entity and returns it (for the reader's
// constructor: the filter must be in place before the reader exists).
const Topic& Filtered(const Topic& topic, WriterGuard* guard) {
  guard->InstallFilter(topic.handle());
  return topic;
}

}  // namespace

// Names and types as `naming` says (bridge/ros2_names.h).
VilTopics::VilTopics(const Participant& p, const QosOptions& qos, TopicNaming n)
    : ego_state(p, Descriptor(&ecovil_vil_EgoState_desc, n), TopicName(kEgoStateTopic, n).c_str(),
                EgoStateQos(qos, /*for_reader=*/true)),
      surroundings(p, Descriptor(&ecovil_vil_Surroundings_desc, n),
                   TopicName(kSurroundingsTopic, n).c_str(), SurroundingsQos()),
      spat(p, Descriptor(&ecovil_vil_SignalPhaseTiming_desc, n), TopicName(kSpatTopic, n).c_str(),
           SpatQos(qos)),
      ego_reference(p, Descriptor(&ecovil_vil_EgoReference_desc, n),
                    TopicName(kEgoReferenceTopic, n).c_str(), EgoReferenceQos(qos)),
      session_status(p, Descriptor(&ecovil_vil_SessionStatus_desc, n),
                     TopicName(kSessionStatusTopic, n).c_str(), SessionStatusQos(qos)) {}

// ---- server
// ----------------------------------------------------------------------------------------

VilBridge::VilBridge(const BridgeOptions& o)
    : ego_id_(CheckedEgoId(o)),
      ego_partition_(o.ego_partition),
      secure_(!o.security_dir.empty()),
      ego_guard_(EgoGuardOptions(o), offsetof(ecovil_vil_EgoState, vehicle_id),
                 sizeof(ecovil_vil_Id)),
      surroundings_events_("surroundings", o.on_event),
      spat_events_("SPaT", o.on_event),
      reference_events_("ego reference", o.on_event),
      status_events_("session status", o.on_event),
      participant_(MakeParticipant(o, "ecovil_server")),
      topics_(participant_, o.qos, o.naming),
      ego_subscriber_(participant_, o.ego_partition),
      ego_reader_(ego_subscriber_, Filtered(topics_.ego_state, &ego_guard_),
                  EgoStateQos(o.qos, /*for_reader=*/true), ego_guard_.listener()),
      reference_writer_(participant_, topics_.ego_reference, EgoReferenceQos(o.qos),
                        reference_events_.listener()),
      status_writer_(participant_, topics_.session_status, SessionStatusQos(o.qos),
                     status_events_.listener()),
      surroundings_writer_(participant_, topics_.surroundings, SurroundingsQos(),
                           surroundings_events_.listener()),
      spat_writer_(participant_, topics_.spat, SpatQos(o.qos), spat_events_.listener()) {}

std::string VilBridge::ParticipantPrefixText() const {
  dds_guid_t g{};
  if (dds_get_guid(participant_.handle(), &g) < 0) return "";
  GuidPrefix p{};
  std::memcpy(p.data(), g.v, p.size());
  return GuidPrefixText(p);
}

std::uint64_t VilBridge::OutputIncompatibleQos() const {
  return surroundings_events_.incompatible_qos() + spat_events_.incompatible_qos() +
         reference_events_.incompatible_qos() + status_events_.incompatible_qos();
}

void VilBridge::FillFaults(FaultCounters* f) const {
  const WriterGuardCounters g = ego_guard_.Counters();
  // Only the ego's instance exists in the reader (the filter), so this is the ego's deadline.
  f->deadline_missed = EgoDeadlineMissed().total;
  f->rejected_unknown_vehicle = g.other_key;
  f->rejected_foreign_writer = g.foreign_writer + g.unverified_writer;
  f->writer_hand_overs = g.hand_overs;
  f->refused_writers = g.type_mismatch + g.incompatible_qos + OutputIncompatibleQos();
  f->security_refusals = secure_ ? SecurityLog::refusals() : 0;
}

std::size_t VilBridge::TakeEgoSamples(std::span<EgoSample> out, std::int64_t arrival_ns) {
  std::size_t n = 0;
  (void)ego_reader_.TakeEach(
      [&](const ecovil_vil_EgoState& s, const dds_sample_info_t& info) {
        if (!IdEquals(s.vehicle_id, ego_id_)) return;  // the filter already drops them
        // Admitted while its writer was bound, but no longer bound (the operator's release, a
        // hand-over): not the ego any more.
        if (info.publication_handle != ego_guard_.bound_writer()) return;
        EgoSample& e = out[n++];
        FromIdl(s, &e.state);
        e.arrival_ns = arrival_ns;
        e.source_stamp_ns = info.source_timestamp;
        e.publication_handle = info.publication_handle;
      },
      static_cast<int>(out.size()));
  return n;
}

bool VilBridge::PublishSurroundings(const Surroundings& msg) {
  ToIdl(msg, &surroundings_buf_);
  return surroundings_writer_.Write(surroundings_buf_.msg);
}

bool VilBridge::PublishSpat(const SignalTiming& msg) {
  ToIdl(msg, &spat_buf_);
  return spat_writer_.Write(spat_buf_.msg);
}

bool VilBridge::DisposeSpat(std::string_view signal_id) {
  SignalTiming key;
  key.signal_id = FixedId(signal_id);
  ToIdl(key, &spat_buf_);
  // Also unregistered: a reader (the car's, limited to kCarMaxSpatSignals instances) frees the
  // instance once it has taken the disposal, so a long corridor's signals do not pile up there.
  const bool disposed = spat_writer_.Dispose(spat_buf_.msg);
  return dds_unregister_instance(spat_writer_.handle(), &spat_buf_.msg) >= 0 && disposed;
}

bool VilBridge::PublishReference(const EgoReference& msg) {
  ToIdl(msg, &reference_buf_);
  return reference_writer_.Write(reference_buf_.msg);
}

bool VilBridge::PublishStatus(const SessionStatus& msg) {
  ToIdl(msg, &status_buf_);
  return status_writer_.Write(status_buf_);
}

// ---- car
// -------------------------------------------------------------------------------------------

CarBridge::CarBridge(const BridgeOptions& o)
    : ego_id_(CheckedEgoId(o)),
      surroundings_guard_(FollowerGuardOptions(o, &ecovil_vil_Surroundings_desc, "surroundings",
                                               /*any_key=*/false, &reference_guard_),
                          offsetof(ecovil_vil_Surroundings, ego_id), sizeof(ecovil_vil_Id)),
      spat_guard_(FollowerGuardOptions(o, &ecovil_vil_SignalPhaseTiming_desc, "SPaT",
                                       /*any_key=*/true, &reference_guard_),
                  offsetof(ecovil_vil_SignalPhaseTiming, signal_id), sizeof(ecovil_vil_Id)),
      status_guard_(FollowerGuardOptions(o, &ecovil_vil_SessionStatus_desc, "session status",
                                         /*any_key=*/true, &reference_guard_),
                    offsetof(ecovil_vil_SessionStatus, session_id), sizeof(ecovil_vil_Id)),
      reference_guard_(ReferenceGuardOptions(o, &surroundings_guard_, &status_guard_),
                       offsetof(ecovil_vil_EgoReference, vehicle_id), sizeof(ecovil_vil_Id)),
      ego_events_("ego state", o.on_event),
      participant_(MakeParticipant(o, "ecovil_car " + o.ego_id)),
      topics_(participant_, o.qos, o.naming),
      ego_publisher_(participant_, o.ego_partition),
      ego_writer_(ego_publisher_, topics_.ego_state, EgoStateQos(o.qos, /*for_reader=*/false),
                  ego_events_.listener()),
      reference_reader_(participant_, Filtered(topics_.ego_reference, &reference_guard_),
                        EgoReferenceReaderQos(o.qos), reference_guard_.listener()),
      surroundings_reader_(participant_, Filtered(topics_.surroundings, &surroundings_guard_),
                           Limited(SurroundingsQos(), 1), surroundings_guard_.listener()),
      status_reader_(participant_, Filtered(topics_.session_status, &status_guard_),
                     Limited(SessionStatusQos(o.qos), kCarMaxStatusSessions),
                     status_guard_.listener()),
      spat_reader_(participant_, Filtered(topics_.spat, &spat_guard_),
                   Limited(SpatQos(o.qos), kCarMaxSpatSignals), spat_guard_.listener()),
      waitset_(participant_) {
  waitset_.Attach(surroundings_reader_.handle());
  waitset_.Attach(spat_reader_.handle());
  waitset_.Attach(reference_reader_.handle());
  waitset_.Attach(status_reader_.handle());
}

bool CarBridge::PublishEgoState(const EgoState& msg) {
  ecovil_vil_EgoState s{};
  ToIdl(msg, &s);
  return ego_writer_.Write(s);
}

bool CarBridge::TakeReference(EgoReference* out) {
  bool got = false;
  (void)reference_reader_.TakeEach([&](const ecovil_vil_EgoReference& s, const dds_sample_info_t&) {
    if (!IdEquals(s.vehicle_id, ego_id_)) return;
    FromIdl(s, out);
    got = true;
  });
  return got;
}

bool CarBridge::TakeSurroundings(Surroundings* out) {
  bool got = false;
  (void)surroundings_reader_.TakeEach(
      [&](const ecovil_vil_Surroundings& s, const dds_sample_info_t&) {
        if (!IdEquals(s.ego_id, ego_id_)) return;
        FromIdl(s, out);
        got = true;
      });
  return got;
}

bool CarBridge::TakeStatus(SessionStatus* out) {
  bool got = false;
  (void)status_reader_.TakeEach([&](const ecovil_vil_SessionStatus& s, const dds_sample_info_t&) {
    FromIdl(s, out);
    got = true;
  });
  return got;
}

std::size_t CarBridge::TakeSpat(std::span<SignalTiming> out) {
  std::size_t n = 0;
  (void)spat_reader_.TakeEach([&](const ecovil_vil_SignalPhaseTiming& s,
                                  const dds_sample_info_t&) { FromIdl(s, &out[n++]); },
                              static_cast<int>(out.size()));
  return n;
}

}  // namespace ecovil::bridge
