#pragma once
// Runs the stand-in car over DDS (CarBridge) on an absolute-deadline loop.

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <string>

#include "standin/standin_car.h"

namespace ecovil::standin {

struct RunSummary {
  std::uint64_t samples_published = 0;
  std::uint64_t samples_dropped = 0;  // measured during a dropout / restart gap (not sent)
  std::uint64_t references_received = 0;
  std::uint64_t references_from_other_writers = 0;  // dropped: not the bound (server's) writer
  // Samples refused on the other server topics: not of the server's participant (or another key).
  std::uint64_t spat_refused = 0;
  std::uint64_t surroundings_refused = 0;
  std::uint64_t status_refused = 0;
  std::uint64_t claimants = 0;  // writers refused on the server topics (each warned once)
  std::uint64_t spat_received = 0;
  std::uint64_t surroundings_received = 0;
  std::uint64_t status_received = 0;
  std::uint64_t phase_stamps_refused = 0;  // surroundings stamps too far from now for the phase
  std::string server_writer;               // the bound server reference writer's GUID ("" none)
  std::uint64_t restarts = 0;
  std::uint64_t nan_injected = 0;
  std::uint64_t jumps_injected = 0;
  std::uint64_t overruns = 0;  // loop iterations that woke after the next deadline
  double final_position_m = 0.0;
  double final_speed_mps = 0.0;
  double elapsed_s = 0.0;
  bool stopped_by_signal = false;
};

// Runs until options.duration_s (if > 0) or until *stop becomes true (a signal handler sets it).
// Throws bridge::DdsError when DDS cannot be set up.
RunSummary RunStandin(const StandinOptions& options, const std::atomic<bool>& stop);

// key=value lines, one per field (parsed by the tests).
void PrintSummary(const RunSummary& summary, std::FILE* out);

}  // namespace ecovil::standin
