#pragma once
// Helpers of the DDS tests: loopback-only configuration (tests/bridge/loopback.xml, a copy of
// shared/dds/loopback.xml) and polling with a deadline.

#include <chrono>
#include <cstdlib>
#include <string>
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

// Domain ids of the bridge tests: 150.. (each test its own, so parallel ctest runs don't collide).
inline constexpr int kBridgeDomainBase = 150;

}  // namespace ecovil::bridge::testing
