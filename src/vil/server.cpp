#include "vil/server.h"

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "bridge/ego_validator.h"
#include "bridge/security.h"
#include "bridge/vil_bridge.h"
#include "core/file_io.h"
#include "core/install_paths.h"
#include "core/strict_yaml.h"
#include "experiment/run.h"
#include "vil/latency_stats.h"
#include "vil/recording.h"

namespace ecovil::vil {

namespace {

using nlohmann::ordered_json;

std::int64_t MonoNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000LL + ts.tv_nsec;
}

// Sleeps to the absolute monotonic deadline; returns early (false) when *stop is set by a signal.
bool SleepUntil(std::int64_t deadline_ns, const std::atomic<bool>& stop) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / 1'000'000'000LL);
  ts.tv_nsec = static_cast<long>(deadline_ns % 1'000'000'000LL);
  while (true) {
    if (stop.load()) return false;
    const int rc = clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    if (rc == 0) return true;
    if (rc != EINTR) return true;  // EINVAL cannot happen for a valid timespec; do not spin
  }
}

Percentiles Snapshot(const LatencyStats& s) {
  return {s.Percentile(0.50), s.Percentile(0.99), s.max_ns(), s.count()};
}

// The scenario's text for the recording's header, with the loader's checks (a FIFO, /dev/zero or an
// oversized file is an error naming it, before anything starts).
std::string ReadText(const std::string& path) {
  return core::ReadInputFile(path, core::kMaxYamlFileBytes, "scenario");
}

ordered_json PercentilesJson(const Percentiles& p) {
  return {{"p50_us", p.p50_ns * 1e-3}, {"p99_us", p.p99_ns * 1e-3}, {"max_us", p.max_ns * 1e-3}, {"count", p.count}};
}

// A participant's announced identity (claimed by it, bridge/participant_info.h); null if none.
ordered_json ParticipantJson(const std::optional<bridge::ParticipantInfo>& p) {
  if (!p) return nullptr;
  return {{"participant", bridge::GuidPrefixText(p->prefix)},
          {"name", p->name},
          {"host", p->host},
          {"process", p->process},
          {"pid", p->pid},
          {"locators", p->addresses},
          {"claimed", true}};
}

const char* HealthName(bridge::EgoHealth h) {
  switch (h) {
    case bridge::EgoHealth::kNoData: return "no_data";
    case bridge::EgoHealth::kOk: return "ok";
    case bridge::EgoHealth::kStale: return "stale";
    case bridge::EgoHealth::kRejected: return "rejected";
  }
  return "unknown";
}

// Sleeps to spin_ns before the deadline, then spins to it: the tick starts on time with warm
// caches (the sleep's wake-up latency is paid before the deadline, not after it).
bool WaitUntil(std::int64_t deadline_ns, std::int64_t spin_ns, const std::atomic<bool>& stop) {
  if (!SleepUntil(deadline_ns - spin_ns, stop)) return false;
  while (MonoNs() < deadline_ns) {
    if (stop.load(std::memory_order_relaxed)) return false;
  }
  return true;
}

void PrintEvent(const std::string& message) {
  std::fprintf(stderr, "ecovil serve: %s\n", message.c_str());
  std::fflush(stderr);
}

// The alarms of a session (bridge events starting "ALARM"), kept for session.json, and the last
// "awaits the operator's confirmation" event (its claimed pose); on a DDS listener / receive
// thread, once per claimant writer.
class AlarmLog {
 public:
  static constexpr std::size_t kMax = 32;
  void Add(const std::string& message) {
    const bool alarm = message.rfind("ALARM", 0) == 0;
    const bool awaits = message.find("awaits the operator's confirmation") != std::string::npos;
    if (!alarm && !awaits) return;
    std::lock_guard<std::mutex> lock(mu_);
    if (awaits) last_awaiting_ = message;
    if (alarm && alarms_.size() < kMax) {
      alarms_.push_back(message);
      count_.store(alarms_.size(), std::memory_order_release);
    }
  }
  std::vector<std::string> Take() {
    std::lock_guard<std::mutex> lock(mu_);
    return alarms_;
  }
  // Lock-free: whether alarms arrived since the caller saw `seen` of them.
  [[nodiscard]] std::size_t count() const { return count_.load(std::memory_order_acquire); }
  std::string At(std::size_t i) {
    std::lock_guard<std::mutex> lock(mu_);
    return i < alarms_.size() ? alarms_[i] : std::string();
  }
  std::string LastAwaiting() {
    std::lock_guard<std::mutex> lock(mu_);
    return last_awaiting_;
  }

 private:
  std::mutex mu_;
  std::vector<std::string> alarms_;
  std::string last_awaiting_;
  std::atomic<std::size_t> count_{0};
};

// The participants (GUID prefixes "xxxxxxxx:xxxxxxxx:xxxxxxxx") an event line names, in order,
// each once (a writer's GUID names its participant's prefix first).
std::vector<bridge::GuidPrefix> PrefixesIn(const std::string& text) {
  std::vector<bridge::GuidPrefix> out;
  const auto hex = [&](std::size_t at, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k) {
      if (at + k >= text.size() || std::isxdigit(static_cast<unsigned char>(text[at + k])) == 0)
        return false;
    }
    return true;
  };
  for (std::size_t i = 0; i + 26 <= text.size(); ++i) {
    if (i > 0 && std::isxdigit(static_cast<unsigned char>(text[i - 1])) != 0) continue;
    if (!hex(i, 8) || text[i + 8] != ':' || !hex(i + 9, 8) || text[i + 17] != ':' ||
        !hex(i + 18, 8))
      continue;
    bridge::GuidPrefix p{};
    if (bridge::ParseGuidPrefix(std::string_view(text).substr(i, 26), &p) &&
        std::find(out.begin(), out.end(), p) == out.end())
      out.push_back(p);
    i += 25;
  }
  return out;
}

// "(x, y)" of a guard event's "claimed pose x X m, y Y m, ..." (the track frame); "" if none.
std::string ClaimedPosition(const std::string& event) {
  const std::string_view e(event);
  const std::size_t a = e.find("claimed pose x ");
  if (a == std::string_view::npos) return "";
  const std::size_t xa = a + 15;
  const std::size_t xb = e.find(" m, y ", xa);
  if (xb == std::string_view::npos) return "";
  const std::size_t ya = xb + 6;
  const std::size_t yb = e.find(" m", ya);
  if (yb == std::string_view::npos) return "";
  return "(" + std::string(e.substr(xa, xb - xa)) + ", " + std::string(e.substr(ya, yb - ya)) + ")";
}

// A lock-free single-producer single-consumer ring: the stdin thread hands the operator's
// commands to the tick loop, which never waits for it.
class CommandRing {
 public:
  static constexpr std::size_t kCapacity = 16;
  bool Push(const OperatorCommand& c) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == kCapacity) return false;
    slots_[head % kCapacity] = c;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }
  bool Pop(OperatorCommand* c) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    *c = slots_[tail % kCapacity];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

 private:
  std::array<OperatorCommand, kCapacity> slots_{};
  std::atomic<std::size_t> head_{0}, tail_{0};
};

// The operator's stdin, read by a thread of its own: poll (100 ms, so that the destructor's stop
// is seen; no busy loop), read, split into lines, parse; a bad line is a one-line error here and
// changes nothing; EOF ends the thread (no more commands).
class StdinCommands {
 public:
  static constexpr std::size_t kMaxLine = 200;
  explicit StdinCommands(int fd) : fd_(fd), thread_([this] { Run(); }) {}
  ~StdinCommands() {
    stop_.store(true);
    thread_.join();
  }
  StdinCommands(const StdinCommands&) = delete;
  StdinCommands& operator=(const StdinCommands&) = delete;
  bool Pop(OperatorCommand* c) { return ring_.Pop(c); }

 private:
  void Run() {
    // Not at the tick thread's real-time priority (a thread inherits it): the operator's input
    // must never preempt the tick or the publisher.
    sched_param normal{};
    (void)pthread_setschedparam(pthread_self(), SCHED_OTHER, &normal);
    std::string line;
    bool overlong = false;
    std::array<char, 256> buf{};
    while (!stop_.load()) {
      pollfd p{fd_, POLLIN, 0};
      const int r = ::poll(&p, 1, 100);
      if (r == 0 || (r < 0 && errno == EINTR)) continue;
      if (r < 0 || (p.revents & POLLNVAL) != 0) {
        PrintEvent("operator commands: stdin cannot be read; no more commands");
        return;
      }
      const ssize_t n = ::read(fd_, buf.data(), buf.size());
      if (n < 0 && (errno == EINTR || errno == EAGAIN)) continue;
      if (n <= 0) {
        if (!line.empty()) Handle(line, overlong);
        PrintEvent(n == 0 ? "operator commands: stdin closed (EOF): no more commands (no confirm "
                            "or release any more: with --confirm-ego nothing more can be bound)"
                          : "operator commands: stdin read failed; no more commands");
        return;
      }
      for (ssize_t i = 0; i < n; ++i) {
        const char c = buf[static_cast<std::size_t>(i)];
        if (c == '\n') {
          Handle(line, overlong);
          line.clear();
          overlong = false;
        } else if (line.size() < kMaxLine) {
          line.push_back(c);
        } else {
          overlong = true;
        }
      }
    }
  }
  void Handle(const std::string& line, bool overlong) {
    OperatorCommand c;
    const std::string error =
        overlong ? "a command line longer than " + std::to_string(kMaxLine) + " characters"
                 : ParseOperatorCommand(line, &c);
    if (!error.empty()) {
      PrintEvent("error: " + error + "; nothing changed");
    } else if (c.kind != OperatorCommandKind::kNone && !ring_.Push(c)) {
      PrintEvent("error: '" + line + "' dropped: " + std::to_string(CommandRing::kCapacity) +
                 " commands wait already; nothing changed");
    }
  }

  int fd_;
  CommandRing ring_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

constexpr const char* kPlainBanner =
    "ecovil serve: *** PLAIN DDS, NO SECURITY ***  nothing is authenticated or encrypted: any "
    "process that reaches this DDS domain can read every topic and publish an ego state or a "
    "reference. The server binds the ego to one DDS writer (the first one at the start pose, "
    "then only its participant) and drops everything else, but only --security DIR/server keeps "
    "strangers out. Use plain mode for "
    "development on loopback only.\n";

// The tick's outputs as handed to the publisher (fixed capacity: a copy, no allocation).
struct TickOutputs {
  bridge::Surroundings surroundings;
  bridge::FixedVector<bridge::SignalTiming, 16> spat;
  bridge::FixedVector<bridge::FixedId, 16> spat_left;
  bool has_reference = false;
  bridge::EgoReference reference;
  bridge::SessionStatus status;
  bool has_sample = false;
  std::int64_t take_ns = 0;    // wall time the tick took its samples
  std::int64_t source_ns = 0;  // the newest sample's DDS source stamp
  std::int64_t submit_mono_ns = 0;
};

// Step 6's DDS writes (with DDS Security: the encryption), on a thread of their own so that the
// tick thread only copies its outputs (a few kB) and goes on recording: the writes of tick k run
// on the other core while tick k's recording and tick k+1's wait run here. The tick waits only
// when the previous tick's writes are still going (counted: behind()). Inline mode (threaded =
// false) publishes in the tick thread, as before.
class Publisher {
 public:
  Publisher(bridge::VilBridge* bridge, bool threaded, int rt_priority, std::int64_t epoch0_ns)
      : bridge_(bridge), threaded_(threaded), rt_priority_(rt_priority), epoch0_ns_(epoch0_ns) {
    if (threaded_) thread_ = std::thread([this] { Run(); });
  }
  ~Publisher() { Stop(); }
  Publisher(const Publisher&) = delete;
  Publisher& operator=(const Publisher&) = delete;

  TickOutputs& next() { return buf_[back_]; }
  void Submit() {
    buf_[back_].submit_mono_ns = MonoNs();
    if (!threaded_) {
      Publish(buf_[back_]);
      return;
    }
    std::unique_lock<std::mutex> lock(mu_);
    if (busy_ || has_work_) {
      ++behind_;
      cv_.wait(lock, [this] { return !busy_ && !has_work_; });
    }
    front_ = back_;
    back_ = 1 - back_;
    has_work_ = true;
  }
  // Wakes the publisher thread. Called once the tick's own work is done: waking a thread can
  // hand the core to it (without SCHED_FIFO the scheduler often does), which must not land in
  // the middle of the tick.
  void Kick() {
    if (threaded_) cv_.notify_all();
  }
  void Stop() {
    if (!thread_.joinable()) return;
    {
      std::lock_guard<std::mutex> lock(mu_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  [[nodiscard]] std::uint64_t behind() const { return behind_; }
  // Read after Stop().
  LatencyStats phase_publish, take_pub;
  LatencyStats source_pub{10'000};  // includes the wait for the tick: 10 us bins, 0 .. 200 ms
  bool rt_applied = false;

 private:
  void Run() {
    if (rt_priority_ > 0) {
      sched_param sp{};
      sp.sched_priority = rt_priority_ > 1 ? rt_priority_ - 1 : 1;
      rt_applied = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) == 0;
    }
    std::unique_lock<std::mutex> lock(mu_);
    while (true) {
      cv_.wait(lock, [this] { return has_work_ || stop_; });
      if (!has_work_) break;
      has_work_ = false;
      busy_ = true;
      const int i = front_;
      lock.unlock();
      Publish(buf_[i]);
      lock.lock();
      busy_ = false;
      cv_.notify_all();
    }
  }
  void Publish(TickOutputs& o) {
    (void)bridge_->PublishSurroundings(o.surroundings);
    const std::int64_t published_ns = bridge::NowNs();
    for (const auto& st : o.spat.span()) (void)bridge_->PublishSpat(st);
    for (const auto& id : o.spat_left.span()) (void)bridge_->DisposeSpat(id.view());
    if (o.has_reference) (void)bridge_->PublishReference(o.reference);
    if (o.has_sample) {
      take_pub.Add(published_ns - o.take_ns);
      source_pub.Add(published_ns - o.source_ns);
    }
    o.status.stamp_ns = published_ns;
    o.status.realtime_lag_ns = (published_ns - epoch0_ns_) - o.status.sim_time_ms * 1'000'000LL;
    (void)bridge_->PublishStatus(o.status);
    phase_publish.Add(MonoNs() - o.submit_mono_ns);
  }

  bridge::VilBridge* bridge_;
  bool threaded_;
  int rt_priority_;
  std::int64_t epoch0_ns_;
  std::array<TickOutputs, 2> buf_{};
  int back_ = 0;
  int front_ = 1;
  std::mutex mu_;
  std::condition_variable cv_;
  bool has_work_ = false;
  bool busy_ = false;
  bool stop_ = false;
  std::uint64_t behind_ = 0;
  std::thread thread_;
};

}  // namespace

StartPose ScenarioStartPose(const core::Scenario& sc) {
  StartPose p;
  // Imported networks: on the route's first edge, in the route frame (x = s, issue 19).
  p.route_position_m = sc.QueueHeadM() - 5.0 - sc.virtual_vehicles * sc.queue_spacing_m;
  p.network = {p.route_position_m, kLaneCentreY_m, 90.0};
  p.track = NetworkToTrack(p.network, TrackTransform::FromScenario(sc.vil));
  return p;
}

std::string RecordingHeaderJson(const ServerOptions& o, const std::string& scenario_yaml) {
  ordered_json j = {
      {"format", 1},
      {"scenario_file", o.scenario_file},
      {"scenario_yaml", scenario_yaml},
      {"rate_hz", o.rate_hz},
      {"ego_controller", ToString(o.ego_controller)},
      {"domain_id", o.domain_id},
      {"duration_s", o.duration_s},
      {"extrapolate_ahead_ns", o.extrapolate_ahead_ns},
      {"out_dir", o.out_dir},
      {"command_line", o.command_line},
      {"git_revision", core::BuildRevisionText()},
  };
  return j.dump();  // one line
}

std::string FreeSpaceProblem(const std::string& dir, std::uint64_t free_bytes, bool* refuse) {
  *refuse = free_bytes < kMinFreeBytes;
  if (free_bytes >= kLowFreeBytes) return {};
  const auto mib = [](std::uint64_t b) { return std::to_string(b >> 20) + " MiB"; };
  return dir + ": only " + mib(free_bytes) + " free " +
         (*refuse ? "(a session needs at least " + mib(kMinFreeBytes) +
                        "): free some space or use another --out"
                  : "(less than " + mib(kLowFreeBytes) +
                        "): the recording stops cleanly if the disk fills up");
}

std::string ParseOperatorCommand(std::string_view line, OperatorCommand* out) {
  *out = OperatorCommand{};
  const auto blank = [](char c) { return c == ' ' || c == '\t' || c == '\r'; };
  std::vector<std::string_view> words;
  for (std::size_t i = 0; i < line.size();) {
    while (i < line.size() && blank(line[i])) ++i;
    std::size_t j = i;
    while (j < line.size() && !blank(line[j])) ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  if (words.empty()) return "";
  const std::string_view w = words[0];
  const auto bounded = [](std::string_view t) {
    std::string s;
    for (const char c : t.substr(0, 64)) {
      s.push_back(std::isprint(static_cast<unsigned char>(c)) != 0 ? c : '?');
    }
    return t.size() > 64 ? s + "..." : s;
  };
  if (w == "confirm" && words.size() <= 2) {
    out->kind = OperatorCommandKind::kConfirm;
    if (words.size() == 2) {
      if (!bridge::ParseGuidPrefix(words[1], &out->prefix)) {
        *out = OperatorCommand{};
        return "confirm: '" + bounded(words[1]) +
               "' is not a participant's GUID prefix (24 hex digits, e.g. "
               "0110a2b3:c4d5e6f7:01000000)";
      }
      out->has_prefix = true;
    }
    return "";
  }
  if ((w == "release" || w == "status") && words.size() == 1) {
    out->kind = w == "release" ? OperatorCommandKind::kRelease : OperatorCommandKind::kStatus;
    return "";
  }
  return "unknown command '" + bounded(line) +
         "' (commands: confirm, confirm PREFIX, release, status)";
}

ServerSummary RunServer(const ServerOptions& o, const std::atomic<bool>& stop) {
  // A bad identity directory is an error before SUMO starts (names the missing file).
  if (!o.security_dir.empty()) (void)bridge::SecureParticipantQos(o.security_dir);
  if (!o.ego_subject.empty()) {
    if (o.security_dir.empty()) {
      throw std::invalid_argument(
          "--ego-subject needs --security: a certificate subject exists only under DDS Security");
    }
  }
  const std::string subject = o.ego_subject.empty() ? "" : "CN=" + o.ego_subject;
  const std::string scenario_yaml = ReadText(o.scenario_file);
  ResolvedSession rs = ResolveSession(o.scenario_file, o.rate_hz, o.ego_controller, o.out_dir,
                                      o.extrapolate_ahead_ns);
  rs.options.plot = o.plot;
  rs.options.gui = o.gui;
  rs.options.write_outputs = !o.defer_run_outputs;
  rs.options.command_line = o.command_line;
  Session session(rs.scenario, rs.options);
  const std::string run_dir = o.out_dir.empty() ? rs.scenario.output.dir : o.out_dir;

  const std::int64_t period_ns = 1'000'000'000LL / o.rate_hz;
  bridge::BridgeOptions bo;
  bo.domain_id = static_cast<dds_domainid_t>(o.domain_id);
  if (o.ros2_names) bo.naming = bridge::TopicNaming::kRos2;
  bo.ego_id = sim::kEgoId;
  bo.qos.ego_period_ns = period_ns;
  bo.security_dir = o.security_dir;
  AlarmLog alarms;
  bo.on_event = [&alarms](const std::string& m) {
    PrintEvent(m);
    alarms.Add(m);
  };
  // Arming and the no-hand-over rule (issue 21): nothing is bound until a writer's sample lies at
  // the start pose; then only that participant may drive the ego.
  const StartPose start = ScenarioStartPose(rs.scenario);
  bo.ego_arming = bridge::BridgeOptions::ArmingPose{start.track.x_m, start.track.y_m,
                                                    kArmingToleranceM, kArmingMaxSpeedMps};
  bo.ego_writer_pin = o.ego_writer_pin;
  bo.ego_require_confirmation = o.confirm_ego;
  bo.ego_same_participant_only = true;
  // The subject by access control (security.h): the ego state only from partition car_NAME,
  // which only CN=NAME's permissions may write. Throws std::invalid_argument for a bad name.
  if (!o.ego_subject.empty()) bo.ego_partition = bridge::CarPartition(o.ego_subject);
  if (!o.security_dir.empty()) {
    bridge::SecurityLog::Install();  // before the participant: its handshake refusals are counted
    std::fprintf(stderr,
                 "ecovil serve: DDS Security ON: identity %s; only the CA's participants join, only the car may "
                 "write the ego state, topics encrypted and authenticated\n",
                 o.security_dir.c_str());
    if (!subject.empty()) {
      std::fprintf(stderr,
                   "ecovil serve: ego subject %s: the ego state is read in partition car_%s only, "
                   "which only that certificate's permissions may write (DDS Security refuses "
                   "every other car)\n",
                   subject.c_str(), o.ego_subject.c_str());
    }
  } else {
    std::fputs(kPlainBanner, stderr);
  }
  bridge::VilBridge bridge(bo);
  std::fprintf(stderr,
               "ecovil serve: server participant %s (a car believes only it: ecovil_standin "
               "--server-writer %s)\n",
               bridge.ParticipantPrefixText().c_str(), bridge.ParticipantPrefixText().c_str());
  std::fprintf(stderr,
               "ecovil serve: ego unbound: waiting for a writer at the start pose (track x %.2f m, "
               "y %.2f m, within %.1f m, at most %.1f m/s)%s%s\n",
               start.track.x_m, start.track.y_m, kArmingToleranceM, kArmingMaxSpeedMps,
               o.ego_writer_pin.empty() ? "" : " of the pinned participant ",
               o.ego_writer_pin.c_str());
  if (o.confirm_ego) {
    PrintEvent(
        "--confirm-ego: a writer at the start pose is bound only after the operator types "
        "'confirm' on stdin (commands: confirm, confirm PREFIX, release, status)");
  } else if (o.read_commands) {
    PrintEvent("operator commands on stdin: confirm, confirm PREFIX, release, status");
  }
  // Who the bound writer and the claimants say they are (DCPSParticipant), looked up when the
  // binding changes or a claimant appears, never in the tick's compute.
  const bridge::ParticipantDirectory directory(bridge.participant());
  const auto identity = [&directory](const bridge::GuidPrefix& p) {
    const std::optional<bridge::ParticipantInfo> info = directory.Find(p);
    return info ? bridge::DescribeParticipant(*info)
                : "participant " + bridge::GuidPrefixText(p) + " (not discovered)";
  };
  const std::string subject_note =
      subject.empty()
          ? ""
          : ", subject " + subject + " (its permissions: partition car_" + o.ego_subject + ")";

  ServerSummary sum;
  sum.run_dir = run_dir;
  sum.recording_path = run_dir + "/session.vilrec";
  const std::optional<std::uint64_t> free0 = core::FreeBytes(run_dir);
  if (free0) {
    bool refuse = false;
    const std::string problem = FreeSpaceProblem(run_dir, *free0, &refuse);
    if (refuse) throw core::IoError(run_dir, problem, ENOSPC);
    if (!problem.empty()) std::fprintf(stderr, "ecovil serve: warning: %s\n", problem.c_str());
  }
  std::uint64_t free_bytes = free0.value_or(~std::uint64_t{0});
  bool reported_stop = false;
  RecordingWriter rec(sum.recording_path, RecordingHeaderJson(o, scenario_yaml), std::max(1, o.rate_hz / 2));

  std::array<bridge::EgoSample, 16> samples{};
  LatencyStats compute, lateness;
  LatencyStats phase_take, phase_tick, phase_submit, phase_record;  // compute broken down
  bridge::SessionStatus status;
  status.session_id.Assign("vil-" + std::to_string(::getpid()));
  const std::uint64_t max_ticks =
      o.duration_s > 0.0 ? static_cast<std::uint64_t>(std::llround(o.duration_s * o.rate_hz)) : ~0ULL;

  if (o.rt_priority > 0) {
    sched_param sp{};
    sp.sched_priority = o.rt_priority;
    const int rc = pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp);
    sum.rt_priority_applied = rc == 0;
    if (rc != 0) std::fprintf(stderr, "ecovil serve: warning: SCHED_FIFO priority %d not applied (error %d)\n", o.rt_priority, rc);
  }
  const std::int64_t mono0 = MonoNs();
  const std::int64_t epoch0 = bridge::NowNs();
  Publisher publisher(&bridge, o.publish_thread, o.rt_priority, epoch0);
  std::int64_t deadline = mono0 + period_ns;  // first tick one period from now
  std::uint64_t overruns = 0;
  std::uint64_t tick = 0;
  std::uint64_t bound_writer = 0;
  std::string bound_writer_text;
  // The status line's "bound" (set when the binding changes).
  std::string bound_status = o.confirm_ego ? "none (waits for 'confirm')" : "none (unarmed)";
  std::string bound_identity;                 // the bound line's identity
  std::optional<bridge::GuidPrefix> pending;  // the candidate printed last
  int pending_ticks = 0;  // ticks a candidate waited for the guard's event with its pose
  std::size_t alarms_seen = 0;
  std::uint64_t releases_seen = 0;
  const auto event = [&](const char* kind, const std::string& text) {
    if (sum.ego_events.size() < kMaxServerEvents) {
      sum.ego_events.push_back(
          {core::ToSeconds(session.corridor().now_ms()), bridge::NowNs(), kind, text});
    }
  };
  std::optional<StdinCommands> commands;
  if (o.confirm_ego || o.read_commands) commands.emplace(STDIN_FILENO);
  bridge::EgoRejection last_rejection = bridge::EgoRejection::kNone;
  std::uint64_t rejections_in_row = 0;
  bridge::FaultCounters prev_faults;
  char line[1024];
  while (tick < max_ticks && !session.Done()) {
    if (!WaitUntil(deadline, o.spin_ns, stop)) {
      sum.stopped_by_signal = true;
      break;
    }
    const std::int64_t wake = MonoNs();
    lateness.Add(wake - deadline);
    const std::int64_t tick_time_ns = epoch0 + (deadline - mono0);
    const std::int64_t now_ns = bridge::NowNs();
    // 1. Take and record the inputs of this tick.
    const std::size_t n = bridge.TakeEgoSamples(samples, now_ns);
    const std::span<const bridge::EgoSample> taken(samples.data(), n);
    rec.WriteInputs(tick, now_ns, tick_time_ns, taken);
    // 1.-5. The deterministic tick.
    const std::int64_t t_take = MonoNs();
    session.Tick({tick, now_ns, tick_time_ns, taken});
    if (session.ego_tick().accepted > 0) {
      bridge.NoteAcceptedEgoWriter(session.ego_tick().newest.publication_handle);
    }
    const std::int64_t t_tick = MonoNs();
    phase_take.Add(t_take - wake);
    phase_tick.Add(t_tick - t_take);
    // 6. Publish: the outputs go to the publisher (its thread writes them).
    TickOutputs& out_msg = publisher.next();
    out_msg.surroundings = session.surroundings();
    out_msg.spat.clear();
    for (const auto& st : session.spat()) (void)out_msg.spat.push_back(st);
    out_msg.spat_left.clear();
    for (const auto& id : session.spat_left()) (void)out_msg.spat_left.push_back(id);
    out_msg.has_reference = session.has_reference();
    if (out_msg.has_reference) out_msg.reference = session.reference();
    out_msg.has_sample = n > 0;
    out_msg.take_ns = now_ns;
    out_msg.source_ns = n > 0 ? taken[n - 1].source_stamp_ns : 0;
    session.FillStatus(&status);
    bridge.FillFaults(&status.faults);
    status.overruns = overruns;
    if (tick % static_cast<std::uint64_t>(o.rate_hz) == 0) {  // percentiles once a second
      status.tick_stats = {compute.count(),     compute.Percentile(0.5),  compute.Percentile(0.99),
                           compute.max_ns(),    lateness.Percentile(0.5), lateness.Percentile(0.99),
                           lateness.max_ns()};
    }
    out_msg.status = status;
    publisher.Submit();
    const std::int64_t t_pub = MonoNs();
    phase_submit.Add(t_pub - t_tick);
    // Record the outputs.
    const TickOutputRecord out = session.OutputRecord(tick);
    rec.WriteOutputs(out);
    ++tick;
    const std::int64_t end = MonoNs();
    phase_record.Add(end - t_pub);
    if (!rec.ok() && !reported_stop) {  // once, at the tick it happened, loudly
      reported_stop = true;
      std::fprintf(stderr,
                   "ecovil serve: ERROR: RECORDING STOPPED: %s: write: %s; the recording keeps "
                   "ticks 0..%lld "
                   "(whole ticks, replayable); the session goes on unrecorded\n",
                   rec.path().c_str(), std::strerror(rec.error()),
                   static_cast<long long>(rec.ticks_kept()) - 1);
    }
    compute.Add(end - wake);
    publisher.Kick();
    // Operator output, after the tick's measured compute: the writer binding, the first rejection
    // of a run of them with its reason, and the 1 Hz status line.
    const bridge::EgoTick& et = session.ego_tick();
    if (et.last_rejection != bridge::EgoRejection::kNone) {
      if (rejections_in_row++ == 0 || et.last_rejection != last_rejection) {
        const bridge::EgoState& bad = et.last_rejected;  // the rejected sample's own pose
        const std::string_view why = bridge::ToString(et.last_rejection);
        std::fprintf(
            stderr,
            "ecovil serve: ego sample rejected: %.*s (x %s m, y %s m, heading %s deg, %s m/s)%s\n",
            static_cast<int>(why.size()), why.data(), bridge::BoundedNumber(bad.x_m).data(),
            bridge::BoundedNumber(bad.y_m).data(), bridge::BoundedNumber(bad.heading_deg).data(),
            bridge::BoundedNumber(bad.speed_mps).data(),
            et.last_rejection == bridge::EgoRejection::kOffRoad
                ? ": the pose is not on the corridor's road; is the car's track frame right? "
                  "`ecovil pose <scenario> --at-m S` prints the start pose"
                : "");
      }
      last_rejection = et.last_rejection;
    } else if (et.accepted > 0) {
      rejections_in_row = 0;
    }
    // The binding changed, or was released and taken again in between (the same writer re-armed
    // at the start pose: the handle alone does not change).
    const bridge::WriterGuardCounters wc = bridge.EgoWriterCounters();
    const bool released = wc.releases != releases_seen;
    releases_seen = wc.releases;
    if (const std::uint64_t b = wc.bound_writer; b != bound_writer || released) {
      // Only the bound participant's writers are ever bound again (a re-created writer); another
      // participant's claim is an ALARM line of its own (the guard's event).
      if (bound_writer != 0 && (b == 0 || released)) {
        bound_status = o.confirm_ego ? "none (waits for 'confirm')" : "none (unarmed)";
        const std::string line_text =
            "ego unbound (was " + bound_writer_text +
            "): the ego gets a stopping reference; the next binding needs a sample at the start "
            "pose" +
            (o.confirm_ego ? std::string(" and the operator's 'confirm'") : std::string());
        PrintEvent(line_text);
        event("unbound", line_text);
        bound_writer = 0;
        bound_writer_text.clear();
      }
      const std::string text = bridge.BoundEgoWriterText();
      bridge::GuidPrefix p{};
      if (b != 0 && bridge::ParseGuidPrefix(std::string_view(text).substr(0, 26), &p)) {
        const bool rebound = bound_writer != 0;
        bound_writer_text = text;
        const std::optional<bridge::ParticipantInfo> info = directory.Find(p);
        sum.ego_writer_participant = info;
        bound_identity = identity(p) + subject_note;
        bound_status = bound_writer_text;
        if (info) {
          // What the participant announced (under DDS Security Cyclone 0.10 announces no host,
          // process or pid: then its locators).
          std::string claims;
          const auto add = [&claims](const std::string& t) {
            claims += (claims.empty() ? "" : ", ") + t;
          };
          if (!info->host.empty()) add("host " + info->host);
          if (!info->process.empty() || !info->pid.empty()) add(info->process + "/" + info->pid);
          if (!info->name.empty()) add("name '" + info->name + "'");
          if (info->host.empty() && !info->addresses.empty()) add("locators " + info->addresses);
          bound_status += " (" + (claims.empty() ? "announced nothing" : claims) + ", claimed)";
        }
        if (!subject.empty()) bound_status += " subject " + subject;
        const std::string line_text =
            "ego bound to DDS writer " + bound_writer_text + ": " + bound_identity +
            (rebound         ? " (rebound: a new writer of the same participant after the "
                               "previous one's silence)"
             : o.confirm_ego ? " (confirmed by the operator, armed at the start pose)"
                             : " (armed: its sample at the start pose)");
        PrintEvent(line_text);
        event("bound", line_text);
      }
      // A writer bound this instant whose GUID is not stored yet: told at the next tick.
      if (b == 0 || !text.empty()) bound_writer = b;
    }
    // A candidate waiting for the operator's confirmation: once per appearance.
    if (bridge::GuidPrefix p{}; bridge.PendingEgoParticipant(&p)) {
      if (!pending || *pending != p) {
        const std::string awaiting = alarms.LastAwaiting();
        const std::string where = awaiting.find(bridge::GuidPrefixText(p)) != std::string::npos
                                      ? ClaimedPosition(awaiting)
                                      : "";
        // The guard's event with the claimed pose comes on a DDS thread: wait a few ticks for it.
        if (!where.empty() || ++pending_ticks > 5) {
          pending_ticks = 0;
          pending = p;
          const std::string line_text =
              "ego claimed by " + identity(p) + (where.empty() ? "" : " at " + where) +
              (o.confirm_ego ? ": type 'confirm' to bind it" : ": waits (claim window)");
          PrintEvent(line_text);
          event("claim", line_text);
        }
      }
    } else {
      pending.reset();
    }
    // Each new alarm: who the claimants say they are.
    while (alarms_seen < alarms.count()) {
      const std::string a = alarms.At(alarms_seen++);
      bridge::GuidPrefix bound_p{};
      const bool has_bound =
          bridge::ParseGuidPrefix(std::string_view(bound_writer_text).substr(0, 26), &bound_p);
      std::string who;
      for (const bridge::GuidPrefix& p : PrefixesIn(a)) {
        if (has_bound && p == bound_p) continue;
        who += (who.empty() ? "" : "; ") + identity(p);
      }
      if (who.empty()) continue;
      PrintEvent("ALARM: the claimant: " + who);
      event("alarm", a + " | claimant: " + who);
    }
    // The operator's commands (StdinCommands), now that the tick's compute is done.
    if (OperatorCommand cmd; commands) {
      while (commands->Pop(&cmd)) {
        switch (cmd.kind) {
          case OperatorCommandKind::kConfirm: {
            bridge::GuidPrefix p{};
            if (bridge.EgoWriterCounters().bound_writer != 0) {
              PrintEvent("error: confirm: the ego is bound already (" + bound_writer_text +
                         "); 'release' first; nothing changed");
              break;
            }
            if (cmd.has_prefix) {
              p = cmd.prefix;
            } else if (!bridge.PendingEgoParticipant(&p)) {
              PrintEvent(
                  "error: confirm: no participant claims the ego yet (none at the start pose); "
                  "'confirm PREFIX' names one; nothing changed");
              break;
            }
            if (!bridge.ConfirmEgo(p)) {
              PrintEvent("error: confirm " + bridge::GuidPrefixText(p) +
                         ": no ego-state writer of that participant is matched; nothing changed");
              break;
            }
            const std::string t = "operator confirmed " + identity(p) +
                                  ": its next sample at the start pose binds the ego";
            PrintEvent(t);
            event("confirm", t);
            break;
          }
          case OperatorCommandKind::kRelease: {
            const std::string t =
                "operator released the ego (" +
                (bound_writer_text.empty() ? std::string("nothing was bound")
                                           : "was " + bound_writer_text) +
                "): a stopping reference; the next binding needs a sample at the start pose" +
                (o.confirm_ego ? std::string(" and 'confirm'") : std::string());
            bridge.ReleaseEgo();
            pending.reset();
            PrintEvent(t);
            event("release", t);
            break;
          }
          case OperatorCommandKind::kStatus: {
            bridge::GuidPrefix p{};
            PrintEvent("status: ego " +
                       (bound_writer_text.empty()
                            ? std::string("unbound") +
                                  (bridge.PendingEgoParticipant(&p)
                                       ? ", claimed by " + identity(p) +
                                             (o.confirm_ego ? ": type 'confirm' to bind it" : "")
                                       : ", no claimant at the start pose")
                            : "bound to DDS writer " + bound_writer_text + ": " + bound_identity) +
                       "; health " + HealthName(status.ego_health));
            break;
          }
          case OperatorCommandKind::kNone:
            break;
        }
      }
    }
    if (tick % static_cast<std::uint64_t>(o.rate_hz) == 0 && free0) {  // once a second: free space
      const std::uint64_t was = free_bytes;
      free_bytes = core::FreeBytes(run_dir).value_or(free_bytes);
      if (free_bytes < kLowFreeBytes && was >= kLowFreeBytes) {
        std::fprintf(stderr, "ecovil serve: warning: %s: disk space low, %llu MiB free\n",
                     run_dir.c_str(), static_cast<unsigned long long>(free_bytes >> 20));
      }
    }
    if (o.status_line && !o.quiet && tick % static_cast<std::uint64_t>(o.rate_hz) == 0) {
      const bridge::FaultCounters& f = status.faults;
      const std::string_view last_why =
          last_rejection == bridge::EgoRejection::kNone ? std::string_view("-") : bridge::ToString(last_rejection);
      std::snprintf(
          line, sizeof line,
          "[%s] t %7.1f s  tick %6llu  late p99 %6.2f ms  compute p99 %5.2f ms  overruns %llu  ego "
          "%-8s "
          "+%llu/s  lane %d  last reject %.*s  foreign %llu  unknown %llu  refused %llu  bound %s  "
          "claimants %llu%s%s\n",
          bridge.secure() ? "secure" : "PLAIN", core::ToSeconds(session.corridor().now_ms()),
          static_cast<unsigned long long>(tick), status.tick_stats.wake_late_p99_ns * 1e-6,
          status.tick_stats.compute_p99_ns * 1e-6, static_cast<unsigned long long>(overruns),
          HealthName(status.ego_health),
          static_cast<unsigned long long>(f.samples_accepted - prev_faults.samples_accepted),
          session.surroundings().ego_lane_index, static_cast<int>(last_why.size()), last_why.data(),
          static_cast<unsigned long long>(f.rejected_foreign_writer),
          static_cast<unsigned long long>(f.rejected_unknown_vehicle),
          static_cast<unsigned long long>(f.refused_writers), bound_status.c_str(),
          static_cast<unsigned long long>(bridge.EgoWriterCounters().claimants),
          free_bytes < kLowFreeBytes
              ? ("  DISK LOW " + std::to_string(free_bytes >> 20) + " MiB free").c_str()
              : "",
          rec.ok() ? "" : "  RECORDING STOPPED (disk full?)");
      std::fputs(line, stdout);
      if (bridge.secure()) {
        std::fprintf(stdout, "         security refusals %llu%s%s\n", static_cast<unsigned long long>(f.security_refusals),
                     f.security_refusals > 0 ? ", last: " : "",
                     f.security_refusals > 0 ? bridge::SecurityLog::last().c_str() : "");
      }
      std::fflush(stdout);
      prev_faults = f;
    }
    // Next absolute deadline; missed ones are skipped and counted, never caught up on silently.
    deadline += period_ns;
    while (deadline <= end) {
      deadline += period_ns;
      ++overruns;
    }
  }
  const std::int64_t mono_end = MonoNs();
  sum.ticks = tick;
  sum.overruns = overruns;
  sum.simulated_s = core::ToSeconds(session.corridor().now_ms());
  sum.wall_s = static_cast<double>(mono_end - mono0) * 1e-9;
  sum.compute = Snapshot(compute);
  sum.lateness = Snapshot(lateness);
  publisher.Stop();
  sum.take_to_publish = Snapshot(publisher.take_pub);
  sum.source_to_publish = Snapshot(publisher.source_pub);
  sum.phase_submit = Snapshot(phase_submit);
  sum.publish_behind = publisher.behind();
  sum.publish_thread = o.publish_thread;
  sum.phase_take = Snapshot(phase_take);
  sum.phase_tick = Snapshot(phase_tick);
  sum.phase_publish = Snapshot(publisher.phase_publish);
  sum.phase_record = Snapshot(phase_record);
  session.FillStatus(&status);
  bridge.FillFaults(&status.faults);
  sum.faults = status.faults;
  sum.final_health = status.ego_health;
  sum.secure = bridge.secure();
  sum.ego_writers = bridge.EgoWriterCounters();
  sum.ego_writer = bridge.BoundEgoWriterText();
  sum.ego_subject = subject;
  sum.confirm_ego = o.confirm_ego;
  sum.ego_alarms = alarms.Take();
  if (session.step_errors() > 0) {
    std::fprintf(stderr, "ecovil serve: %llu SUMO step errors, the first: %s\n",
                 static_cast<unsigned long long>(session.step_errors()),
                 session.first_step_error().c_str());
  }
  sum.recording_stopped = !rec.ok();
  sum.recording_ticks_kept = rec.ticks_kept();
  if (sum.recording_stopped) {
    // The recording is the session's record: its failure is the error, named first; the run
    // outputs (likely failing on the same full disk) are tried and their error reported too.
    std::string outputs = "run outputs written";
    try {
      sum.result = session.Finish();
      core::WriteFileAtomic(run_dir + "/session.json", ServerSummaryJson(sum) + "\n");
    } catch (const std::exception& e) {
      outputs = std::string("run outputs failed too: ") + e.what();
    }
    try {
      rec.Close();
    } catch (const core::IoError& e) {
      throw core::IoError(std::string(e.what()) + "; " + outputs);
    }
    throw core::IoError(sum.recording_path + ": recording stopped; " + outputs);
  }
  sum.result = session.Finish();
  const std::string summary_json = ServerSummaryJson(sum);
  rec.WriteEnd(summary_json);
  rec.Close();  // throws with the path and the OS error if any record could not be written
  core::WriteFileAtomic(run_dir + "/session.json", summary_json + "\n");
  return sum;
}

std::string ServerSummaryJson(const ServerSummary& s) {
  const auto& f = s.faults;
  ordered_json faults = ordered_json::object();
  bridge::ForEachFaultCounter(f, [&](const char* name, std::uint64_t v) { faults[name] = v; });
  ordered_json events = ordered_json::array();
  for (const ServerEvent& e : s.ego_events) {
    events.push_back({{"sim_time_s", e.sim_time_s},
                      {"stamp_ns", e.stamp_ns},
                      {"kind", e.kind},
                      {"text", e.text}});
  }
  ordered_json j = {
      {"ticks", s.ticks},
      {"overruns", s.overruns},
      {"simulated_s", s.simulated_s},
      {"wall_s", s.wall_s},
      {"stopped_by_signal", s.stopped_by_signal},
      {"rt_priority_applied", s.rt_priority_applied},
      {"security", s.secure},
      {"final_ego_health", HealthName(s.final_health)},
      {"compute", PercentilesJson(s.compute)},
      {"wake_lateness", PercentilesJson(s.lateness)},
      {"sample_take_to_surroundings", PercentilesJson(s.take_to_publish)},
      {"sample_source_to_surroundings", PercentilesJson(s.source_to_publish)},
      {"compute_take_and_record_inputs", PercentilesJson(s.phase_take)},
      {"compute_session_tick", PercentilesJson(s.phase_tick)},
      {"compute_publish_submit", PercentilesJson(s.phase_submit)},
      {"publish", PercentilesJson(s.phase_publish)},
      {"publish_thread", s.publish_thread},
      {"publish_behind", s.publish_behind},
      {"compute_record_outputs", PercentilesJson(s.phase_record)},
      {"faults", faults},
      {"ego_writer", s.ego_writer},
      {"ego_subject", s.ego_subject},
      {"ego_writer_participant", ParticipantJson(s.ego_writer_participant)},
      {"confirm_ego", s.confirm_ego},
      {"ego_events", events},
      {"ego_claimants", s.ego_writers.claimants},
      {"ego_alarms", s.ego_alarms},
      {"collisions", s.result.collisions},
      {"red_violations", s.result.red_violations},
      {"ego_fuel_midsuv_g", s.result.vehicles.empty() ? 0.0 : s.result.ego().fuel_midsuv_g},
      {"ego_travel_time_s", s.result.vehicles.empty() ? 0.0 : s.result.ego().travel_time_s},
      {"ego_window_complete", !s.result.vehicles.empty() && s.result.ego().window_complete}};
  return j.dump();
}

std::string FormatServerSummary(const ServerSummary& s) {
  std::ostringstream o;
  char buf[512];
  auto line = [&](const char* name, const Percentiles& p) {
    std::snprintf(buf, sizeof buf, "  %-34s p50 %9.1f us  p99 %9.1f us  max %9.1f us  (n=%llu)\n", name,
                  p.p50_ns * 1e-3, p.p99_ns * 1e-3, p.max_ns * 1e-3, static_cast<unsigned long long>(p.count));
    o << buf;
  };
  std::snprintf(buf, sizeof buf, "ecovil serve: %llu ticks, %.1f s simulated in %.1f s wall, overruns %llu%s%s\n",
                static_cast<unsigned long long>(s.ticks), s.simulated_s, s.wall_s,
                static_cast<unsigned long long>(s.overruns), s.stopped_by_signal ? " (stopped by signal)" : "",
                s.rt_priority_applied ? ", SCHED_FIFO" : "");
  o << buf;
  line("tick compute", s.compute);
  line("  take + record inputs", s.phase_take);
  line("  session tick (SUMO, controllers)", s.phase_tick);
  line(s.publish_thread ? "  hand outputs to the publisher" : "  publish", s.phase_submit);
  line("  record outputs", s.phase_record);
  line("wake-up lateness", s.lateness);
  if (s.publish_thread) {
    line("publish (publisher thread)", s.phase_publish);
    std::snprintf(buf, sizeof buf, "  publisher behind the tick: %llu times\n", static_cast<unsigned long long>(s.publish_behind));
    o << buf;
  }
  line("sample taken -> surroundings", s.take_to_publish);
  line("sample published -> surroundings", s.source_to_publish);
  const auto& f = s.faults;
  // Every counter of the list (bridge/messages.h), by its session.json name, five a line.
  o << "  ego health at end: " << HealthName(s.final_health) << "; fault counters:";
  int n = 0;
  bridge::ForEachFaultCounter(f, [&](const char* name, std::uint64_t v) {
    o << (n++ % 5 == 0 ? "\n    " : ", ") << name << " " << v;
  });
  std::snprintf(buf, sizeof buf, "\n  refused writers by cause: type %llu, QoS %llu; DDS %s\n",
                static_cast<unsigned long long>(s.ego_writers.type_mismatch),
                static_cast<unsigned long long>(s.ego_writers.incompatible_qos),
                s.secure ? "Security on" : "PLAIN (no security)");
  o << buf;
  if (!s.result.vehicles.empty()) {
    const auto& e = s.result.ego();
    std::snprintf(buf, sizeof buf, "  ego: fuel %.2f g (MidSUV), %.2f g (SUMO), travel time %s s, stops %d\n",
                  e.fuel_midsuv_g, e.fuel_sumo_g, e.window_complete ? std::to_string(e.travel_time_s).c_str() : "incomplete",
                  e.stops);
    o << buf;
  }
  if (!s.ego_writer.empty()) {
    o << "  ego writer " << s.ego_writer;
    if (s.ego_writer_participant)
      o << ": " << bridge::DescribeParticipant(*s.ego_writer_participant);
    if (!s.ego_subject.empty()) o << ", subject " << s.ego_subject;
    o << "\n";
  }
  std::size_t confirms = 0, releases = 0;
  for (const ServerEvent& e : s.ego_events) {
    confirms += e.kind == "confirm" ? 1 : 0;
    releases += e.kind == "release" ? 1 : 0;
  }
  if (confirms + releases > 0) {
    o << "  operator: " << confirms << " confirm(s), " << releases
      << " release(s) (session.json ego_events)\n";
  }
  o << "  recording " << s.recording_path << ", outputs in " << s.run_dir << "\n";
  return o.str();
}

}  // namespace ecovil::vil
