#pragma once
// Who a remote DDS participant says it is (issue 21, the operator's view of the ego binding): its
// entry in Cyclone's DCPSParticipant built-in topic, looked up by GUID prefix. Cyclone DDS 0.10
// announces, for every participant, the properties __Hostname, __ProcessName, __Pid and
// __NetworkAddresses (its locators, "udp/127.0.0.1:7410@1"; "localprocess" for one of this
// process), and the participant's entity name when it was created with one
// (dds_qset_entity_name). Checked with two processes on loopback and with the Cyclone C API.
// Under DDS Security (tools/vil-security.sh governance) Cyclone 0.10.2 announces only the entity
// name and __NetworkAddresses: no host, process or pid (checked with ecovil serve --security and
// the stand-in).
//
// Every one of these is a claim: the participant fills them in itself (a stranger can announce
// another host name or process); only the GUID prefix is what the binding is keyed on, and under
// DDS Security only the permissions (the partition car_NAME, security.h) say which certificate
// may write. Operator output marks them "claimed".
//
// Set-up and lookups allocate: call them when the binding changes or a claimant appears, never in
// the tick's measured compute.

#include <optional>
#include <string>

#include "bridge/dds.h"
#include "bridge/writer_guard.h"

namespace ecovil::bridge {

struct ParticipantInfo {
  GuidPrefix prefix{};
  bool alive = true;      // false: the participant has left (its last announcement)
  std::string name;       // entity name, "" when it announced none
  std::string host;       // __Hostname
  std::string process;    // __ProcessName
  std::string pid;        // __Pid
  std::string addresses;  // __NetworkAddresses
};

// A reader of the DCPSParticipant built-in topic on one participant (the server's).
class ParticipantDirectory {
 public:
  // Throws DdsError.
  explicit ParticipantDirectory(const Participant& participant);
  // The participant with this GUID prefix as discovered so far; nullopt when unknown.
  [[nodiscard]] std::optional<ParticipantInfo> Find(const GuidPrefix& prefix) const;

 private:
  Entity reader_;
};

// One line for operator output: "participant P, name 'x', host h, process p pid n, locators l
// (claimed by the participant)"; fields it did not announce are left out.
[[nodiscard]] std::string DescribeParticipant(const ParticipantInfo& info);

}  // namespace ecovil::bridge
