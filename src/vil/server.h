#pragma once
// The real-time VIL server loop (`ecovil serve`, VIL.md "One tick"): absolute-deadline pacing with
// clock_nanosleep(TIMER_ABSTIME) on CLOCK_MONOTONIC, SUMO step = 1 / rate; per tick: take the ego
// samples (VilBridge), record them, run the Session tick, publish surroundings / SPaT / reference /
// status, record the outputs, sleep. Overruns are counted and reported (status, summary): a tick
// that ends after the next deadline skips the deadlines it missed instead of running several steps
// back to back, so the simulation then lags the wall clock (realtime_lag_ns says by how much).

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/participant_info.h"
#include "bridge/writer_guard.h"
#include "vil/session.h"

namespace ecovil::vil {

// Free space of the run folder's file system: below kMinFreeBytes a session does not start; below
// kLowFreeBytes it starts with a warning and the 1 Hz status line shows the free space (a session
// records about 5 kB/s, SUMO's FCD output more with many vehicles).
inline constexpr std::uint64_t kMinFreeBytes = std::uint64_t{64} << 20;
inline constexpr std::uint64_t kLowFreeBytes = std::uint64_t{1} << 30;

// Where the ego departs (front bumper behind the queue of virtual vehicles, on the lane centre,
// heading along the route), as route position and in the car's track frame (`ecovil pose`).
struct StartPose {
  double route_position_m = 0.0;
  Pose network;
  Pose track;
};
[[nodiscard]] StartPose ScenarioStartPose(const core::Scenario& sc);

// Arming (issue 21): the server starts unbound and binds the first ego writer only by a sample
// within kArmingToleranceM of the start pose (track frame) at a speed of at most
// kArmingMaxSpeedMps: the car waits at its start pose when it joins.
inline constexpr double kArmingToleranceM = 5.0;
inline constexpr double kArmingMaxSpeedMps = 3.0;

struct ServerOptions {
  std::string scenario_file;
  int rate_hz = 10;
  int domain_id = 0;
  bool ros2_names = false;  // ROS 2 topic / type names (bridge/ros2_names.h)
  EgoControllerMode ego_controller = EgoControllerMode::kNone;
  double duration_s = 0.0;  // 0: until every vehicle arrived / max duration / SIGINT
  std::string out_dir;      // empty: the scenario's output.dir
  bool plot = true;
  bool quiet = false;
  // > 0: the loop thread runs under SCHED_FIFO at this priority (the DDS threads, created
  // before, keep the normal policy); failure is reported, not fatal. 0: normal scheduling.
  int rt_priority = 0;
  std::int64_t extrapolate_ahead_ns = 0;  // SessionOptions::extrapolate_ahead_ns
  // DDS Security identity directory (tools/vil-security.sh init DIR -> DIR/server); empty:
  // plain DDS, announced loudly.
  std::string security_dir;
  // The 1 Hz status line on stdout (not with quiet).
  bool status_line = true;
  // Spin (not sleep) the last this much before each deadline, so the tick starts with warm
  // caches and without the wake-up latency of the sleep. 0: sleep all the way.
  std::int64_t spin_ns = 0;
  // The live loop writes only the recording and session.json; SUMO's FCD / tripinfo XML,
  // trajectories.csv and summary.json (about a third of the tick's compute) come from
  // `ecovil replay <out>/session.vilrec`, which reproduces them exactly.
  bool defer_run_outputs = false;
  // Step 6's DDS writes on a publisher thread (the tick thread copies its outputs and goes on);
  // false: written by the tick thread itself.
  bool publish_thread = true;
  // Live view in sumo-gui (`--gui`): delay_ms 0 (the tick loop is real time already); the caller
  // must end the process with std::_Exit after RunServer returns (sim::GuiOptions).
  sim::GuiOptions gui{};
  std::vector<std::string> command_line;
  // Only ego writers of this DDS participant (GUID prefix, 24 hex digits; the status line prints
  // the bound one) may drive the ego; empty: any participant that arms at the start pose.
  std::string ego_writer_pin;
  // Under security only: the car whose certificate subject is CN=ego_subject drives the ego (its
  // permissions grant the ego state in partition car_NAME only, and the server reads the ego
  // state there only: DDS Security refuses every other writer). NAME, without "CN="; empty: any
  // car the CA signed.
  std::string ego_subject;
  // Operator confirmation (issue 21): nothing is bound until the operator types `confirm` on
  // stdin (OperatorCommand); implies read_commands.
  bool confirm_ego = false;
  // The operator's commands from stdin (a reader thread; EOF: no more commands). Without it
  // stdin is not read.
  bool read_commands = false;
};

// The operator's commands, one a line on stdin (`ecovil serve --confirm-ego` or
// --operator-commands), applied by the tick loop after a tick's measured compute:
//   confirm          bind the pending candidate (the participant whose sample armed)
//   confirm PREFIX   that participant (GUID prefix, 24 hex digits) instead
//   release          unbind now: a stopping reference; the next binding needs the arming rule
//                    (and, with --confirm-ego, a confirmation) again
//   status           print the binding
enum class OperatorCommandKind : std::uint8_t { kNone, kConfirm, kRelease, kStatus };
struct OperatorCommand {
  OperatorCommandKind kind = OperatorCommandKind::kNone;  // kNone: a blank line
  bool has_prefix = false;
  bridge::GuidPrefix prefix{};
};
// Parses one line (surrounding blanks ignored); returns "" or the error (naming the line).
[[nodiscard]] std::string ParseOperatorCommand(std::string_view line, OperatorCommand* out);

// One entry of session.json's ego_events: a binding, an unbinding, a claim waiting for the
// operator, the operator's confirm / release, a claimant's identity.
struct ServerEvent {
  double sim_time_s = 0.0;
  std::int64_t stamp_ns = 0;  // wall clock, ns since the epoch
  std::string kind;           // "bound", "unbound", "claim", "confirm", "release", "alarm"
  std::string text;
};

struct Percentiles {
  std::int64_t p50_ns = 0;
  std::int64_t p99_ns = 0;
  std::int64_t max_ns = 0;
  std::uint64_t count = 0;
};

inline constexpr std::size_t kMaxServerEvents = 256;

struct ServerSummary {
  std::uint64_t ticks = 0;
  std::uint64_t overruns = 0;  // deadlines missed
  double simulated_s = 0.0;
  double wall_s = 0.0;
  Percentiles compute;         // wake-up to end of tick (take, record, tick, hand over / publish)
  Percentiles lateness;        // wake-up minus deadline
  Percentiles take_to_publish;  // ego sample taken -> surroundings published (ticks with samples)
  Percentiles source_to_publish;  // car's DDS publication (source stamp) -> surroundings published
  // compute broken down: take + record inputs, session tick, publish, record outputs
  Percentiles phase_take, phase_tick, phase_submit, phase_record;
  Percentiles phase_publish;  // the DDS writes: submit -> all written (the publisher thread)
  std::uint64_t publish_behind = 0;  // ticks that waited for the previous tick's writes
  bool publish_thread = true;
  bridge::FaultCounters faults;
  bridge::EgoHealth final_health = bridge::EgoHealth::kNoData;
  bool stopped_by_signal = false;
  bool rt_priority_applied = false;
  bool secure = false;
  bridge::WriterGuardCounters ego_writers;
  std::string ego_writer;   // the bound writer's GUID at the end, "" when none
  std::string ego_subject;  // "CN=NAME" of --ego-subject, "" when none
  // The bound (at the end) or last bound writer's participant as it announced itself (claimed).
  std::optional<bridge::ParticipantInfo> ego_writer_participant;
  bool confirm_ego = false;
  std::vector<ServerEvent> ego_events;  // the first kMaxServerEvents
  std::vector<std::string> ego_alarms;  // claims of the ego by other writers (the first 32)
  std::string recording_path;
  std::string run_dir;
  experiment::RunResult result;
  // The recording stopped at its first failed write (a full disk) after this many whole ticks.
  bool recording_stopped = false;
  std::uint64_t recording_ticks_kept = 0;
};

// The free-space verdict for a run folder before a session: "" when fine, else the warning or
// (refuse = true) the error text naming the folder and the free and needed bytes.
[[nodiscard]] std::string FreeSpaceProblem(const std::string& dir, std::uint64_t free_bytes,
                                           bool* refuse);

// Runs a session until done, duration_s or *stop. Throws on set-up errors (scenario, DDS, files).
ServerSummary RunServer(const ServerOptions& options, const std::atomic<bool>& stop);

// Human-readable end-of-session summary (printed by `ecovil serve`).
[[nodiscard]] std::string FormatServerSummary(const ServerSummary& s);
// The same as one-line JSON (the recording's Z line and session.json).
[[nodiscard]] std::string ServerSummaryJson(const ServerSummary& s);

// Header JSON of a recording: everything the replay needs to rebuild the session.
[[nodiscard]] std::string RecordingHeaderJson(const ServerOptions& options, const std::string& scenario_yaml);

}  // namespace ecovil::vil
