#pragma once
// Helpers of the DDS tests: loopback-only configuration (tests/bridge/loopback.xml), polling with
// a deadline and the domain id of each test.

#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>

namespace ecovil::bridge::testing {

// Must run before the first participant of the process is created. Overrides any CYCLONEDDS_URI:
// test traffic stays on loopback.
inline void UseLoopbackConfig() {
  static const std::string uri =
      std::string("file://") + ECOVIL_SOURCE_DIR + "/tests/bridge/loopback.xml";
  ::setenv("CYCLONEDDS_URI", uri.c_str(), 1);
}

// Polls pred every 5 ms until it is true or timeout_ms passed; returns its last value.
template <typename Pred>
bool WaitUntil(Pred&& pred, int timeout_ms = 5000) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  while (std::chrono::steady_clock::now() < end) {
    if (pred()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return pred();
}

// Domain ids of the DDS tests. Every test that creates a participant (or starts `ecovil serve` or
// the stand-in) has its own slot k in 0 .. kTestDomainSlots - 1, so parallel ctest runs of one
// suite do not collide, and uses TestDomain(k) = base + k, where the base is the checkout's, so two
// suites on one machine (two checkouts, or a CI job beside a developer) do not collide either:
//   ECOVIL_DDS_DOMAIN_BASE (environment), an integer 0 .. kMaxTestDomainBase, if set; else
//   one of 40, 80, 120, 160 chosen by a hash of the source directory (ECOVIL_SOURCE_DIR).
// Ids stay within Cyclone's 0 .. 232 and within 0 .. 230, the domains the test governance of
// tools/vil-security.sh covers. By default they are 40 .. 199: below stay ids of sessions started
// by hand (README: --domain 7), above the fixed ids of tests/gui (213), tests/app (214) and
// tools/vil_bench.sh (219).
inline constexpr int kTestDomainSlots = 40;
inline constexpr int kMaxTestDomainBase = 230 - (kTestDomainSlots - 1);  // 191
// The slots of each suite.
inline constexpr int kBridgeDomains = 0;    // vil_bridge_dds_test: 0 .. 10
inline constexpr int kStandinDomains = 12;  // standin_dds_test: 12 .. 18
inline constexpr int kRos2Domains = 20;     // ros2_names_dds_test: 20, 21
inline constexpr int kBenchDomains = 22;    // bridge_bench (not a ctest test): 22, 23
inline constexpr int kVilDomains =
    24;  // tests/vil: 24 .. 37 (the old 200 .. 212; 37: vil_arming_test)

// The base for a value of ECOVIL_DDS_DOMAIN_BASE (null: unset) and a source directory. Throws
// std::invalid_argument naming the variable for a value that is not an integer in range.
inline int TestDomainBaseFor(const char* env, std::string_view source_dir) {
  if (env != nullptr) {
    const std::string v(env);
    std::size_t used = 0;
    long base = -1;
    try {
      base = std::stol(v, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const bool digits = !v.empty() && v.find_first_not_of("0123456789") == std::string::npos;
    if (!digits || used != v.size() || base < 0 || base > kMaxTestDomainBase) {
      throw std::invalid_argument("ECOVIL_DDS_DOMAIN_BASE: '" + v + "' is not an integer in 0 .. " +
                                  std::to_string(kMaxTestDomainBase) +
                                  " (the DDS tests use base .. base + " +
                                  std::to_string(kTestDomainSlots - 1) + ")");
    }
    return static_cast<int>(base);
  }
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a 64
  for (const char c : source_dir) {
    h ^= static_cast<unsigned char>(c);
    h *= 1099511628211ull;
  }
  return kTestDomainSlots * (1 + static_cast<int>(h % 4));  // 40, 80, 120 or 160
}

inline int TestDomainBase() {
  static const int base =
      TestDomainBaseFor(std::getenv("ECOVIL_DDS_DOMAIN_BASE"), ECOVIL_SOURCE_DIR);
  return base;
}

// The domain id of slot k (0 .. kTestDomainSlots - 1) of this checkout.
inline int TestDomain(int slot) {
  if (slot < 0 || slot >= kTestDomainSlots) {
    throw std::invalid_argument("TestDomain: slot " + std::to_string(slot) + " outside 0 .. " +
                                std::to_string(kTestDomainSlots - 1));
  }
  return TestDomainBase() + slot;
}

}  // namespace ecovil::bridge::testing
