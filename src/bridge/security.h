#pragma once
// DDS Security with Cyclone's builtin plugins (authentication, access control, cryptography;
// Debian ships them in libddsc0debian under /usr/lib/<arch>/libddsc0debian/). An identity
// directory, as tools/vil-security.sh init DIR makes them (DIR/server, DIR/car), holds:
//
//   identity_ca.pem     the project CA (trust anchor of identities)
//   permissions_ca.pem  the same CA (signs governance and permissions)
//   governance.p7s      signed governance: no unauthenticated participants, every VIL topic
//                       with read/write access control, data encrypted and signed
//   identity.pem        this participant's certificate, signed by the CA
//   identity_key.pem    its private key
//   permissions.p7s     signed permissions of this subject (server: write surroundings, SPaT,
//                       reference, status, read ego state; car: the reverse)
//
// SecureParticipantQos turns that into the participant's dds.sec.* properties.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>

#include "bridge/dds.h"
#include "bridge/ros2_names.h"

namespace ecovil::bridge {

inline constexpr const char* kSecurityFiles[] = {"identity_ca.pem",  "permissions_ca.pem",
                                                 "governance.p7s",   "identity.pem",
                                                 "identity_key.pem", "permissions.p7s"};

// The directory holding libdds_security_{auth,ac,crypto}.so; empty when none is installed.
// ECOVIL_DDS_SECURITY_LIB_DIR overrides the search.
[[nodiscard]] std::string SecurityPluginDir();

// The DDS domain ids `ecovil serve --domain` accepts and the governance of tools/vil-security.sh
// covers by default (--domains MIN-MAX narrows it): Cyclone 0.10's governance parser refuses ids
// above 230 ("Can not parse governance file"), though its port mapping would take 231 and 232.
inline constexpr int kMaxDomainId = 230;

// Why DDS Security cannot run with this topic naming, or "" when it can: the permissions of
// tools/vil-security.sh grant the ecovil_* topics, not the ROS 2 names rt/ecovil/* (whose
// security is SROS 2's enclaves, not this project's permissions).
[[nodiscard]] std::string SecurityNamingProblem(TopicNaming naming);

// Per-car identities (issue 21; tools/vil-security.sh add-car DIR NAME): car NAME has the
// certificate subject C=DE,O=ecovil,CN=NAME, and its signed permissions let it publish the ego
// state only in the DDS partition car_NAME. A server configured for car NAME reads the ego state
// in that partition only (BridgeOptions::ego_partition), so DDS Security refuses every other
// identity's ego writer there: the binding by subject, as Cyclone 0.10 gives the application no
// remote certificate subject.
//
// "car_NAME" for a car name of 1..64 of A-Z a-z 0-9 _ - (not "server" or "ca", the rule of
// vil-security.sh). Throws std::invalid_argument naming the bad name.
[[nodiscard]] std::string CarPartition(std::string_view car_name);
// The car name of `--ego-subject`: "NAME", "CN=NAME" or the whole subject "C=DE,O=ecovil,CN=NAME"
// (spaces after ',' allowed). Throws std::invalid_argument naming the bad subject.
[[nodiscard]] std::string CarNameOfSubject(std::string_view subject);

// Participant QoS with the security properties of identity_dir. Throws std::invalid_argument
// naming the missing file, or saying the plugins are not installed.
[[nodiscard]] Qos SecureParticipantQos(const std::string& identity_dir);

// Counts Cyclone's own reports of refused security handshakes and access-control denials (its
// log, warnings and errors), process-wide, and keeps the last one. Install() before the first
// participant; the counters are lock-free and safe from any thread.
class SecurityLog {
 public:
  static void Install();
  // Refusing participants so far (distinct RefusalKey), not log lines.
  [[nodiscard]] static std::uint64_t refusals();
  // The last refusal line (copied under a spin-free seqlock; may be empty).
  [[nodiscard]] static std::string last();
  // Whether a log line is a security refusal (public for the unit test).
  [[nodiscard]] static bool IsRefusal(const char* message);
  // How much of a sink's message is Cyclone's header (0 when it is not there; unit test).
  [[nodiscard]] static std::size_t HeaderSize(const char* message, std::size_t size,
                                              std::size_t hdrsize);
  // Who a refusal line is about (refusals() counts distinct keys: participants, not lines): its
  // first GUID prefix, else its certificate subject, else the whole line (unit test).
  [[nodiscard]] static std::uint64_t RefusalKey(const char* text, std::size_t size);
};

}  // namespace ecovil::bridge
