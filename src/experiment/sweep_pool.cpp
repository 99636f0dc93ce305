// The worker pool of a sweep: at most `jobs` `ecovil run` processes, claimed run by run
// (experiment/shard.h), waited for, their outcome read back, with a progress line.
#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/build_info.h"
#include "core/file_io.h"
#include "core/install_paths.h"
#include "core/process.h"
#include "experiment/shard.h"
#include "experiment/sweep.h"
#include "experiment/sweep_internal.h"

namespace ecovil::experiment {

namespace fs = std::filesystem;
using sweep_detail::Percentile;
using sweep_detail::ReadRunFiles;

namespace {

std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

class Progress {
 public:
  Progress(std::FILE* out, int total, int skipped)
      : out_(out),
        tty_(out && isatty(fileno(out))),
        total_(total),
        skipped_(skipped),
        t0_(std::chrono::steady_clock::now()) {}

  void Finished(const RunOutcome& o, int done, int failed, int running) {
    ++finished_here_;
    if (!out_) return;
    if (tty_) {
      if (o.status == RunStatus::kError || o.status == RunStatus::kCrashed) {
        std::fprintf(out_, "\r\033[K%s: %s (exit %d), log %s\n", o.spec.Id().c_str(),
                     ToString(o.status), o.exit_code, o.log_path.c_str());
      }
      Line(done, failed, running);
      return;
    }
    std::fprintf(out_, "[%d/%d] %s: %s%s | failed %d, elapsed %s, remaining ~%s\n", done, total_,
                 o.spec.Id().c_str(), ToString(o.status),
                 (o.status == RunStatus::kError || o.status == RunStatus::kCrashed)
                     ? (" (log " + o.log_path + ")").c_str()
                     : "",
                 failed, Duration(Elapsed()).c_str(), Duration(Remaining(done)).c_str());
    std::fflush(out_);
  }
  void Tick(int done, int failed, int running) {
    if (out_ && tty_) Line(done, failed, running);
  }
  void End() {
    if (out_ && tty_) std::fputc('\n', out_);
  }
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  double Remaining(int done) const {
    if (finished_here_ == 0) return std::numeric_limits<double>::quiet_NaN();
    return Elapsed() / finished_here_ * (total_ - done);
  }
  void Line(int done, int failed, int running) {
    std::fprintf(
        out_,
        "\r\033[Ksweep: %d/%d done (%d skipped), %d running, %d failed, elapsed %s, remaining ~%s",
        done, total_, skipped_, running, failed, Duration(Elapsed()).c_str(),
        Duration(Remaining(done)).c_str());
    std::fflush(out_);
  }
  std::FILE* out_;
  bool tty_;
  int total_;
  int skipped_;
  int finished_here_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

// Starts `exe args...` with stdout/stderr to `log`; returns the pid (or -1).
pid_t Spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all;
  all.push_back(exe);
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec. A worker dies with the sweep (kill -9 of the
    // sweep must not leave workers running); the getppid() check closes the race with an early
    // death of the parent.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::execv(exe.c_str(), argv.data());
    const char msg[] = "sweep: exec failed\n";
    (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

// One table-writing sweep per directory at a time: an exclusive flock on <dir>/sweep.lock, held
// (close-on-exec, so workers never inherit it) until the sweep returns; the kernel drops it if the
// sweep dies. Sharded sweeps write no tables (only their shard records; their runs are guarded by
// claim files, experiment/shard.h), so they share the lock with each other: overlapping shards may
// run side by side, and the merging (unsharded) sweep starts only once none is running.
class SweepLock {
 public:
  SweepLock(const std::string& dir, bool shared) {
    const std::string path = dir + "/sweep.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw core::IoError(path, "open", errno);
    if (::flock(fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      if (err == EWOULDBLOCK) {
        throw std::runtime_error("another sweep is running in " + dir + " (" + path + " is locked)");
      }
      throw core::IoError(path, "flock", err);
    }
  }
  ~SweepLock() { ::close(fd_); }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
};

constexpr const char* kFingerprintFile = "/sweep_fingerprint.json";

std::string StoredFingerprint(const std::string& run_dir) {
  std::ifstream in(run_dir + kFingerprintFile, std::ios::binary);
  if (!in) return {};
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// What differs between a stored fingerprint and the expected one: "scenario file peachtree.yaml",
// "revision", "arguments", "no fingerprint"...
std::string FingerprintChange(const std::string& stored, const std::string& expected) {
  if (stored.empty())
    return "no fingerprint (run by an older ecovil, or the sweep died before recording it)";
  const auto a = nlohmann::json::parse(stored, nullptr, /*allow_exceptions=*/false);
  const auto b = nlohmann::json::parse(expected);
  if (a.is_discarded() || !a.is_object()) return "unreadable fingerprint";
  std::vector<std::string> what;
  for (const char* k : {"revision", "versions", "arguments"}) {
    if (!a.contains(k) || a[k] != b[k]) what.emplace_back(k);
  }
  if (a.contains("inputs") && a["inputs"].is_object()) {
    for (const auto& [file, hash] : b["inputs"].items()) {
      if (!a["inputs"].contains(file) || a["inputs"][file] != hash)
        what.push_back("file " + fs::path(file).filename().string());
    }
  } else {
    what.emplace_back("inputs");
  }
  std::string s;
  for (const auto& w : what) s += (s.empty() ? "" : ", ") + w;
  return s.empty() ? "fingerprint text" : s;
}

}  // namespace

const char* ToString(RunStatus s) {
  switch (s) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kIntegrityFailed:
      return "integrity_failed";
    case RunStatus::kError:
      return "error";
    case RunStatus::kCrashed:
      return "crashed";
  }
  return "?";
}

int SweepResult::ExitCode() const {
  if (worker_failures > 0 || !report_ok) return 1;
  return integrity_failures > 0 ? 3 : 0;
}

SweepResult RunSweep(const SweepMatrix& matrix, const SweepOptions& options) {
  if (options.jobs < 1) throw std::invalid_argument("sweep: jobs must be >= 1");
  const auto t0 = std::chrono::steady_clock::now();
  SweepResult res;
  res.out_dir = fs::absolute(options.out_dir.empty() ? matrix.output_dir : options.out_dir)
                    .lexically_normal()
                    .string();
  fs::create_directories(res.out_dir + "/runs");
  const SweepLock lock(res.out_dir, /*shared=*/options.shard_count > 0);

  const bool sharded = options.shard_count > 0;
  const Shard shard{options.shard_index, options.shard_count};
  if (sharded && (shard.index < 1 || shard.index > shard.count))
    throw std::invalid_argument("sweep: shard index outside 1..count");
  ClaimStore claims(res.out_dir, {options.claim_stale_after_s, options.claim_heartbeat_s});
  auto specs = ExpandMatrix(matrix);
  if (sharded) specs = ShardRuns(specs, shard);
  std::vector<std::size_t> pending;
  std::vector<std::size_t> waiting;  // unsharded: claimed by another live sweep, retried
  // What each run's fingerprint must be for its results to be reused (RunFingerprint).
  std::map<std::string, std::string> inputs;
  for (const auto& r : matrix.routes) inputs[r.name] = RouteInputsJson(r);
  const std::string revision = BinaryRevision(options.executable);
  std::vector<std::string> fingerprints;
  const auto up_to_date = [&](const RunOutcome& o, std::size_t i) {
    return !options.force && IsRunComplete(o.run_dir) &&
           StoredFingerprint(o.run_dir) == fingerprints[i];
  };
  std::vector<std::string> changed;
  for (std::size_t i = 0; i < specs.size(); ++i) {
    RunOutcome o;
    o.spec = specs[i];
    o.run_dir = res.out_dir + "/runs/" + specs[i].Id();
    o.log_path = o.run_dir + "/worker.log";
    fingerprints.push_back(RunFingerprint(specs[i], inputs.at(specs[i].route), revision));
    if (!options.force && IsRunComplete(o.run_dir) && !up_to_date(o, i)) {
      o.changed = true;
      o.changed_why = FingerprintChange(StoredFingerprint(o.run_dir), fingerprints[i]);
      changed.push_back(o.spec.Id() + ": " + o.changed_why);
    }
    if (up_to_date(o, i)) {
      o.skipped = true;
      o.worker_wall_s = std::numeric_limits<double>::quiet_NaN();
      ReadRunFiles(o);
      o.exit_code = o.status == RunStatus::kOk ? 0 : 3;
      ++res.skipped;
    } else {
      pending.push_back(i);
    }
    res.runs.push_back(std::move(o));
  }
  std::reverse(pending.begin(), pending.end());  // pop_back in matrix order
  if (!changed.empty() && options.refuse_changed) {
    std::string list;
    for (std::size_t k = 0; k < changed.size() && k < 10; ++k) list += "\n  " + changed[k];
    if (changed.size() > 10) list += "\n  ... and " + std::to_string(changed.size() - 10) + " more";
    throw ChangedRunsError(
        "sweep: " + std::to_string(changed.size()) + " complete run(s) in " + res.out_dir +
        " were produced by a different scenario, binary or arguments than this sweep would use "
        "(--refuse-changed):" +
        list + "\nrerun without --refuse-changed to redo exactly these runs, or use another --out");
  }

  const int total = static_cast<int>(specs.size());
  int done = res.skipped;
  int failed = 0;
  for (const auto& o : res.runs) failed += o.status == RunStatus::kIntegrityFailed ? 1 : 0;
  Progress progress(options.progress, total, res.skipped);
  if (options.progress) {
    std::fprintf(options.progress,
                 "sweep %s: %d runs (%d already complete%s), %d jobs, output %s\n",
                 matrix.name.c_str(), total, res.skipped,
                 changed.empty() ? ""
                                 : (", " + std::to_string(changed.size()) +
                                    " complete but changed since they ran: rerun")
                                       .c_str(),
                 options.jobs, res.out_dir.c_str());
    for (std::size_t k = 0; k < changed.size() && k < 10; ++k)
      std::fprintf(options.progress, "  changed: %s\n", changed[k].c_str());
    if (options.force && total > res.skipped)
      std::fprintf(options.progress, "  --force: every run is redone\n");
  }

  std::map<pid_t, std::size_t> running;
  std::map<pid_t, std::chrono::steady_clock::time_point> started;
  auto tick = std::chrono::steady_clock::now();
  while (!pending.empty() || !running.empty() || !waiting.empty()) {
    while (!pending.empty() && static_cast<int>(running.size()) < options.jobs) {
      const std::size_t i = pending.back();
      pending.pop_back();
      RunOutcome& o = res.runs[i];
      // Claim it (experiment/shard.h); another live sweep may hold it, or have finished it.
      if (const auto c = ClaimRun(claims, o, sharded, options.progress); c != ClaimOutcome::kRun) {
        if (c == ClaimOutcome::kWait) {
          waiting.push_back(i);
        } else {
          ++res.held_elsewhere;
          ++done;
        }
        continue;
      }
      if (up_to_date(o, i)) {  // finished meanwhile by the sweep that held the claim
        claims.Release(o.spec.Id());
        o.skipped = true;
        o.worker_wall_s = std::numeric_limits<double>::quiet_NaN();
        ReadRunFiles(o);
        o.exit_code = o.status == RunStatus::kOk ? 0 : 3;
        ++res.skipped;
        ++done;
        progress.Finished(o, done, failed, static_cast<int>(running.size()));
        continue;
      }
      fs::create_directories(o.run_dir);
      // The old fingerprint goes first: until the worker has finished, the directory is stale.
      fs::remove(o.run_dir + kFingerprintFile);
      const pid_t pid = Spawn(options.executable, o.spec.WorkerArgs(o.run_dir), o.log_path);
      if (pid < 0) {
        claims.Release(o.spec.Id());
        o.status = RunStatus::kError;
        o.exit_code = -1;
        ++res.worker_failures;
        ++failed;
        ++done;
        progress.Finished(o, done, failed, static_cast<int>(running.size()));
        continue;
      }
      running[pid] = i;
      started[pid] = std::chrono::steady_clock::now();
    }
    int wstatus = 0;
    const pid_t pid = ::waitpid(-1, &wstatus, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      const std::size_t running_index = running[pid];
      RunOutcome& o = res.runs[running_index];
      running.erase(pid);
      o.worker_wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started[pid]).count();
      started.erase(pid);
      ++res.executed;
      ReadRunFiles(o);
      const bool have_summary = IsRunComplete(o.run_dir);
      if (!have_summary && o.problem.empty() && fs::exists(o.run_dir + "/summary.json")) {
        o.problem = "summary.json unreadable";
      }
      if (WIFSIGNALED(wstatus)) {
        o.status = RunStatus::kCrashed;
        o.exit_code = WTERMSIG(wstatus);
      } else {
        o.exit_code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
        if (!have_summary || (o.exit_code != 0 && o.exit_code != 3)) o.status = RunStatus::kError;
      }
      if (o.status == RunStatus::kError || o.status == RunStatus::kCrashed) {
        ++res.worker_failures;
      } else {  // a complete run: record what produced it (the key to reusing it)
        core::WriteFileAtomic(o.run_dir + kFingerprintFile, fingerprints[running_index]);
      }
      // Only now: a sweep waiting for the claim must find the fingerprint beside the summary.
      claims.Release(o.spec.Id());
      if (o.changed) ++res.rerun_changed;
      if (o.status != RunStatus::kOk) ++failed;
      ++done;
      progress.Finished(o, done, failed, static_cast<int>(running.size()));
      continue;
    }
    if (pid < 0 && errno == ECHILD && pending.empty() && waiting.empty())
      break;  // nothing left to wait for (should not happen)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    claims.Heartbeat();
    if (std::chrono::steady_clock::now() - tick > std::chrono::seconds(1)) {
      tick = std::chrono::steady_clock::now();
      pending.insert(pending.begin(), waiting.begin(), waiting.end());  // retry their claims
      waiting.clear();
      progress.Tick(done, failed, static_cast<int>(running.size()));
    }
  }
  progress.End();
  for (const auto& o : res.runs)
    res.integrity_failures += o.status == RunStatus::kIntegrityFailed ? 1 : 0;
  if (sharded) {  // the tables and the report are the final, unsharded sweep's job
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WriteShardRecord(res, shard, claims.self(), options);
    return res;
  }

  sweep_detail::WriteTables(res);

  // Real-time factor per run (simulated s / wall s of the stepping loop).
  std::vector<double> rtf;
  for (const auto& o : res.runs) {
    if (std::isfinite(o.wall_s) && o.wall_s > 0.0) rtf.push_back(o.simulated_s / o.wall_s);
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  sweep_detail::WriteSweepJson(matrix, options, res, total, rtf);

  if (options.report) {
    const std::string script = core::ToolScript("report.py");
    core::ProcessOptions po;
    po.log_path = res.out_dir + "/report.log";
    res.report_ok = core::RunProcess({core::build::kPython, script, res.out_dir}, po).ok();
    if (options.progress && !res.report_ok) {
      std::fprintf(options.progress, "sweep: report failed, see %s/report.log\n",
                   res.out_dir.c_str());
    }
  }
  if (options.progress) {
    std::fprintf(options.progress,
                 "sweep: %d runs (%d executed, %d skipped, %d rerun as changed): %d integrity "
                 "failures, %d worker failures; wall %.1f s; "
                 "real-time factor median %.1f (min %.1f, max %.1f) over %zu runs\n",
                 total, res.executed, res.skipped, res.rerun_changed, res.integrity_failures,
                 res.worker_failures, res.wall_s, rtf.empty() ? 0.0 : Percentile(rtf, 0.5),
                 rtf.empty() ? 0.0 : *std::min_element(rtf.begin(), rtf.end()),
                 rtf.empty() ? 0.0 : *std::max_element(rtf.begin(), rtf.end()), rtf.size());
    for (const auto& o : res.runs) {
      if (o.status == RunStatus::kOk) continue;
      std::fprintf(options.progress, "  %s: %s (exit %d%s%s), log %s\n", o.spec.Id().c_str(),
                   ToString(o.status), o.exit_code, o.problem.empty() ? "" : "; ", o.problem.c_str(),
                   o.log_path.c_str());
    }
  }
  return res;
}

}  // namespace ecovil::experiment
