#pragma once
// Child processes without a shell: fork + exec of an argument vector, so no path or name is ever
// parsed by /bin/sh (netconvert, the Python plotting and report scripts, git). A child never
// outlives this process (PR_SET_PDEATHSIG): kill -9 of a sweep or a run takes its scripts along.

#include <string>
#include <vector>

namespace ecovil::core {

struct ProcessOptions {
  std::string log_path;  // stdout and stderr go here (created/truncated); empty: inherited
  std::string work_dir;  // the child's working directory; empty: inherited
};

struct ProcessResult {
  bool started = false;  // false: spawn failed (error says why)
  int exit_code = -1;    // exit status when it exited
  int signal = 0;        // the signal that killed it, or 0
  std::string error;     // spawn error ("netconvert: No such file or directory")
  [[nodiscard]] bool ok() const { return started && signal == 0 && exit_code == 0; }
};

// Runs argv[0] (searched in PATH when it has no '/') with argv and waits for it.
[[nodiscard]] ProcessResult RunProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {});

// Runs argv and returns its stdout (stderr discarded); empty on any failure.
[[nodiscard]] std::string CaptureProcessOutput(const std::vector<std::string>& argv);

}  // namespace ecovil::core
