#include "bridge/participant_info.h"

#include <algorithm>
#include <array>
#include <cstring>

namespace ecovil::bridge {
namespace {

// A participant's property, "" when it announced none. Announced values are text of any length
// from anyone: kept to kMaxChars printable characters, so that one cannot flood operator output.
constexpr std::size_t kMaxChars = 96;

std::string Bounded(const char* text) {
  std::string s;
  for (const char* c = text; *c != '\0' && s.size() < kMaxChars; ++c) {
    const auto u = static_cast<unsigned char>(*c);
    s.push_back(u >= 0x20 && u < 0x7f ? *c : '?');
  }
  if (std::strlen(text) > kMaxChars) s += "...";
  return s;
}

std::string Property(const dds_qos_t* qos, const char* name) {
  char* value = nullptr;
  if (!dds_qget_prop(qos, name, &value) || value == nullptr) return "";
  std::string s = Bounded(value);
  dds_free(value);
  return s;
}

}  // namespace

ParticipantDirectory::ParticipantDirectory(const Participant& participant)
    : reader_(CheckDds(dds_create_reader(participant.handle(), DDS_BUILTIN_TOPIC_DCPSPARTICIPANT,
                                         nullptr, nullptr),
                       "dds_create_reader(DCPSParticipant)")) {}

std::optional<ParticipantInfo> ParticipantDirectory::Find(const GuidPrefix& prefix) const {
  // Read (not take) every participant's latest announcement, loaned, and pick the prefix. A
  // domain of the VIL has a handful of participants; kBatch bounds one read.
  constexpr int kBatch = 64;
  std::array<void*, kBatch> samples{};
  std::array<dds_sample_info_t, kBatch> infos{};
  const dds_return_t n = dds_read(reader_.handle(), samples.data(), infos.data(), kBatch, kBatch);
  if (n <= 0) return std::nullopt;
  std::optional<ParticipantInfo> found;
  for (dds_return_t i = 0; i < n && !found; ++i) {
    const auto* p = static_cast<const dds_builtintopic_participant_t*>(samples[i]);
    if (p == nullptr || std::memcmp(p->key.v, prefix.data(), prefix.size()) != 0) continue;
    ParticipantInfo info;
    info.prefix = prefix;
    info.alive = infos[i].instance_state == DDS_IST_ALIVE;
    if (infos[i].valid_data && p->qos != nullptr) {
      char* name = nullptr;
      if (dds_qget_entity_name(p->qos, &name) && name != nullptr) {
        info.name = Bounded(name);
        dds_free(name);
      }
      info.host = Property(p->qos, "__Hostname");
      info.process = Property(p->qos, "__ProcessName");
      info.pid = Property(p->qos, "__Pid");
      info.addresses = Property(p->qos, "__NetworkAddresses");
    }
    found = std::move(info);
  }
  (void)dds_return_loan(reader_.handle(), samples.data(), n);
  return found;
}

std::string DescribeParticipant(const ParticipantInfo& info) {
  std::string s = "participant " + GuidPrefixText(info.prefix);
  const bool announced = !info.name.empty() || !info.host.empty() || !info.process.empty() ||
                         !info.pid.empty() || !info.addresses.empty();
  if (!info.name.empty()) s += ", name '" + info.name + "'";
  if (!info.host.empty()) s += ", host " + info.host;
  if (!info.process.empty()) s += ", process " + info.process;
  if (!info.pid.empty()) s += " pid " + info.pid;
  if (!info.addresses.empty()) s += ", locators " + info.addresses;
  s += announced ? " (claimed by the participant)" : " (it announced no name, host or process)";
  if (!info.alive) s += ", gone";
  return s;
}

}  // namespace ecovil::bridge
