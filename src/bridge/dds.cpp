#include "bridge/dds.h"

namespace ecovil::bridge {

DdsError::DdsError(const std::string& what, dds_return_t code)
    : std::runtime_error(what + ": " + dds_strretcode(code)), code_(code) {}

dds_entity_t CheckDds(dds_entity_t handle_or_rc, const char* what) {
  if (handle_or_rc < 0) throw DdsError(what, handle_or_rc);
  return handle_or_rc;
}

Participant::Participant(dds_domainid_t domain_id, const Qos* qos)
    : entity_(CheckDds(
          dds_create_participant(domain_id, qos != nullptr ? qos->get() : nullptr, nullptr),
          "dds_create_participant")) {}

Topic::Topic(const Participant& participant, const dds_topic_descriptor_t* descriptor,
             const char* name, const Qos& qos)
    : entity_(CheckDds(dds_create_topic(participant.handle(), descriptor, name, qos.get(), nullptr),
                       "dds_create_topic")) {}

namespace {
// A publisher / subscriber QoS with one partition name, or none for the default partition.
Qos PartitionQos(const std::string& partition) {
  Qos q;
  if (!partition.empty()) dds_qset_partition1(q.get(), partition.c_str());
  return q;
}
}  // namespace

Publisher::Publisher(const Participant& participant, const std::string& partition)
    : entity_(CheckDds(
          dds_create_publisher(participant.handle(), PartitionQos(partition).get(), nullptr),
          "dds_create_publisher")) {}

Subscriber::Subscriber(const Participant& participant, const std::string& partition)
    : entity_(CheckDds(
          dds_create_subscriber(participant.handle(), PartitionQos(partition).get(), nullptr),
          "dds_create_subscriber")) {}

WaitSet::WaitSet(const Participant& participant)
    : waitset_(CheckDds(dds_create_waitset(participant.handle()), "dds_create_waitset")) {}

void WaitSet::Attach(dds_entity_t reader) {
  Entity cond(
      CheckDds(dds_create_readcondition(reader, DDS_ANY_STATE), "dds_create_readcondition"));
  CheckDds(dds_waitset_attach(waitset_.handle(), cond.handle(), cond.handle()),
           "dds_waitset_attach");
  conditions_.push_back(std::move(cond));
}

int WaitSet::Wait(std::int64_t timeout_ns) const {
  return dds_waitset_wait(waitset_.handle(), nullptr, 0, timeout_ns);
}

void WaitSet::Trigger() const { (void)dds_waitset_set_trigger(waitset_.handle(), true); }

}  // namespace ecovil::bridge
