#pragma once
// Replay of a recorded session (`ecovil replay`, VIL.md "Recording and replay"): rebuilds the
// session from the recording's header, feeds every recorded tick's inputs (keyed by tick number,
// not wall time) without DDS or real time, and compares each tick's outputs with the recorded ones.

#include <cstdint>
#include <string>

#include "experiment/run.h"

namespace ecovil::vil {

struct ReplayOptions {
  std::string recording_path;
  std::string out_dir;  // required
  bool plot = true;
  std::vector<std::string> command_line;
};

struct ReplaySummary {
  std::uint64_t ticks = 0;
  std::uint64_t ticks_compared = 0;  // with a recorded output
  std::uint64_t mismatches = 0;      // ticks whose outputs differ from the recording
  std::uint64_t first_mismatch_tick = 0;
  bool recording_complete = false;  // the session ended cleanly
  std::size_t bytes_ignored = 0;
  experiment::RunResult result;
};

// Throws std::runtime_error for an unreadable recording.
ReplaySummary Replay(const ReplayOptions& options);

}  // namespace ecovil::vil
