#pragma once
// The `ecovil` executable from a test: run with arguments, stdout and stderr captured, optionally
// under RLIMIT_FSIZE (SIGXFSZ ignored, so writes fail with EFBIG as they fail with ENOSPC on a
// full disk). ECOVIL_EXE is the build's executable; ECOVIL_TEST_EXE runs the same checks against
// another build.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/process.h"
#include "testing/text.h"

namespace ecovil::testing {

// The file a command wrote (testing/text.h's ReadText under the name these tests use).
inline std::string Read(const std::string& path) { return ReadText(path); }

struct Outcome {
  int exit_code = -1;
  int signal = 0;
  std::string output;  // stdout + stderr
};

// ecovil <args>, output captured; with file_limit_bytes > 0 under RLIMIT_FSIZE (SIGXFSZ ignored,
// so writes fail with EFBIG as they fail with ENOSPC on a full disk).
// timeout_s > 0: the child is killed by SIGALRM after that long (a hang is a failure, not a stuck
// test).
inline Outcome Ecovil(const std::vector<std::string>& args, const std::string& log,
                      rlim_t file_limit_bytes = 0, unsigned timeout_s = 0) {
  // ECOVIL_TEST_EXE runs the same checks against another build (e.g. the code before issue 10).
  const char* exe = std::getenv("ECOVIL_TEST_EXE");
  std::vector<std::string> argv{exe != nullptr ? exe : ECOVIL_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  Outcome o;
  if (file_limit_bytes == 0 && timeout_s == 0) {
    ecovil::core::ProcessOptions po;
    po.log_path = log;
    const auto r = ecovil::core::RunProcess(argv, po);
    o.exit_code = r.exit_code;
    o.signal = r.signal;
  } else {
    const pid_t pid = ::fork();
    if (pid == 0) {
      std::FILE* f = std::freopen(log.c_str(), "w", stdout);
      if (f == nullptr) ::_exit(90);
      ::dup2(STDOUT_FILENO, STDERR_FILENO);
      if (file_limit_bytes > 0) {
        std::signal(SIGXFSZ, SIG_IGN);
        rlimit lim{file_limit_bytes, file_limit_bytes};
        ::setrlimit(RLIMIT_FSIZE, &lim);
      }
      if (timeout_s > 0) ::alarm(timeout_s);
      std::vector<char*> cargv;
      for (auto& a : argv) cargv.push_back(a.data());
      cargv.push_back(nullptr);
      ::execv(cargv[0], cargv.data());
      ::_exit(91);
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    o.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
  }
  o.output = Read(log);
  return o;
}

}  // namespace ecovil::testing
