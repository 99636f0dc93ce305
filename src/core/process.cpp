#include "core/process.h"

#include <fcntl.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <cstring>

namespace ecovil::core {

namespace {

std::vector<char*> Argv(std::vector<std::string>& args) {
  std::vector<char*> v;
  for (auto& a : args) v.push_back(a.data());
  v.push_back(nullptr);
  return v;
}

ProcessResult Wait(pid_t pid) {
  ProcessResult r;
  r.started = true;
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      r.error = std::string("waitpid: ") + std::strerror(errno);
      return r;
    }
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

// What a child sets up between fork and exec (only async-signal-safe calls happen there).
struct ChildSetup {
  const char* log_path = nullptr;  // stdout and stderr to this file
  const char* work_dir = nullptr;
  int stdout_fd = -1;        // stdout to this descriptor
  bool null_stderr = false;  // stderr to /dev/null
};

// fork + exec of argv (PATH searched), the child's stdin /dev/null. The child dies with this
// process: PR_SET_PDEATHSIG (SIGKILL) - a plot script, report.py or netconvert never outlives an
// ecovil killed with SIGKILL (issue 24 item 17); the getppid() check closes the race with an
// earlier death. PDEATHSIG fires when the *thread* that forked ends; every caller here waits for
// the child in that thread, so it fires only when the process dies. Returns the pid, or -1 with
// *err = errno of the failed fork / open / chdir / exec (reported through a close-on-exec pipe).
pid_t ForkExec(char* const argv[], const ChildSetup& c, int* err) {
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) {
    *err = errno;
    return -1;
  }
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(report[0]);
    const auto fail = [&](int e) {
      (void)!::write(report[1], &e, sizeof e);
      ::_exit(127);
    };
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    const int in = ::open("/dev/null", O_RDONLY);
    if (in < 0 || ::dup2(in, STDIN_FILENO) < 0) fail(errno);
    if (c.log_path != nullptr) {
      const int fd = ::open(c.log_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd < 0 || ::dup2(fd, STDOUT_FILENO) < 0 || ::dup2(fd, STDERR_FILENO) < 0) fail(errno);
    }
    if (c.stdout_fd >= 0 && ::dup2(c.stdout_fd, STDOUT_FILENO) < 0) fail(errno);
    if (c.null_stderr) {
      const int fd = ::open("/dev/null", O_WRONLY);
      if (fd < 0 || ::dup2(fd, STDERR_FILENO) < 0) fail(errno);
    }
    if (c.work_dir != nullptr && ::chdir(c.work_dir) != 0) fail(errno);
    ::execvp(argv[0], argv);
    fail(errno);
  }
  ::close(report[1]);
  if (pid < 0) {
    *err = errno;
    ::close(report[0]);
    return -1;
  }
  int child_errno = 0;
  ssize_t n = 0;
  do {
    n = ::read(report[0], &child_errno, sizeof child_errno);
  } while (n < 0 && errno == EINTR);
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof child_errno)) {  // the child never reached the program
    while (::waitpid(pid, nullptr, 0) < 0 && errno == EINTR) {
    }
    *err = child_errno;
    return -1;
  }
  return pid;
}

}  // namespace

ProcessResult RunProcess(const std::vector<std::string>& argv_in, const ProcessOptions& o) {
  ProcessResult r;
  if (argv_in.empty()) {
    r.error = "empty command";
    return r;
  }
  std::vector<std::string> args = argv_in;
  auto argv = Argv(args);
  ChildSetup c;
  if (!o.log_path.empty()) c.log_path = o.log_path.c_str();
  if (!o.work_dir.empty()) c.work_dir = o.work_dir.c_str();
  int err = 0;
  const pid_t pid = ForkExec(argv.data(), c, &err);
  if (pid < 0) {
    r.error = args[0] + ": " + std::strerror(err);
    return r;
  }
  return Wait(pid);
}

std::string CaptureProcessOutput(const std::vector<std::string>& argv_in) {
  if (argv_in.empty()) return {};
  std::vector<std::string> args = argv_in;
  auto argv = Argv(args);
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return {};
  ChildSetup c;
  c.stdout_fd = fds[1];
  c.null_stderr = true;
  int err = 0;
  const pid_t pid = ForkExec(argv.data(), c, &err);
  const int rc = pid < 0 ? err : 0;
  ::close(fds[1]);
  std::string out;
  if (rc == 0) {
    char buf[4096];
    while (true) {
      const ssize_t n = ::read(fds[0], buf, sizeof buf);
      if (n > 0) {
        out.append(buf, static_cast<std::size_t>(n));
      } else if (n < 0 && errno == EINTR) {
        continue;
      } else {
        break;
      }
    }
  }
  ::close(fds[0]);
  if (rc != 0) return {};
  const ProcessResult r = Wait(pid);
  return r.ok() ? out : std::string();
}

}  // namespace ecovil::core
