// Issue 21, the server side: who may drive the ego. Separate processes on loopback DDS (PLAIN
// mode): `ecovil serve`, the stand-in car and vil_attacker (the Cyclone C API and the types
// generated from idl/vil.idl, no project code). One session, two attacks:
//
//   first come      a writer of the ego's key up before the car, posing 170 m down the road: it
//                   is never bound (not at the scenario's start pose); the car, at its start pose,
//                   is bound when it comes; the ego never jumps
//   hand-over       a stranger that copies the car's publisher_id and pose and speaks before,
//   during
//                   and after a 2 s dropout of the car (so within one deadline of the car going
//                   quiet): it does not take the ego (another participant), the returning car is
//                   accepted
//
// Done when: no collision, the ego's route position never moves more than kMaxStepM between two
// ticks, the car's samples are accepted >= 95 %, and each claim is an alarm in the log and in
// session.json.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <spawn.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/vil_bridge.h"
#include "core/scenario.h"
#include "test_dirs.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

using namespace std::chrono_literals;

const std::string kScenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml";
// The ego's largest plausible move in one 100 ms tick: 60 m/s (the validator's speed bound) is
// 6 m; the car drives at most the speed limit (about 1.5 m a tick). A teleport is 10s of metres.
constexpr double kMaxStepM = 6.0;

std::string Num(double v) {
  std::ostringstream o;
  o.precision(12);
  o << v;
  return o.str();
}

std::size_t CountLines(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) ++n;
  return n;
}

// Largest change of the ego's route position between two rows of trajectories.csv.
double MaxEgoStepM(const std::string& path, int* rows) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: time_s,vehicle_id,kind,s_m,...
  double prev = NAN, worst = 0.0;
  *rows = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) f.push_back(cell);
    if (f.size() < 4 || f[1] != "ego" || f[3].empty()) continue;
    const double s = std::stod(f[3]);
    if (!std::isnan(prev)) worst = std::max(worst, std::abs(s - prev));
    prev = s;
    ++*rows;
  }
  return worst;
}

TEST(VilArming, OnlyTheCarAtItsStartPoseDrivesTheEgoAndAStrangerNeverTakesItOver) {
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 13);
  const std::string dir = ecovil::testing::FreshTestDir("vil_arming");
  std::filesystem::create_directories(dir);
  const core::Scenario sc = core::LoadScenario(kScenario);
  const TrackTransform tf = TrackTransform::FromScenario(sc.vil);
  const std::string d = std::to_string(domain);

  const auto server = testing::Spawn(
      {ECOVIL_EXE, "serve", kScenario, "--rate", "10", "--domain", d, "--ego-controller", "cav",
       "--duration-s", "26", "--out", dir + "/serve", "--no-plot"},
      dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::this_thread::sleep_for(1500ms);
  // First come: up before the car, 170 m down the road among the HVs.
  const Pose ahead = NetworkToTrack({300.0, kLaneCentreY_m, 90.0}, tf);
  const auto intruder = testing::Spawn(
      {VIL_ATTACKER_EXE, "same-key-flood", "--domain", d, "--rate-hz", "10", "--duration-s", "6",
       "--x-m", Num(ahead.x_m), "--y-m", Num(ahead.y_m), "--heading-deg", Num(ahead.heading_deg)},
      dir + "/intruder.out");
  ASSERT_GT(intruder.pid, 0);
  std::this_thread::sleep_for(2s);
  std::vector<std::string> car_args = {
      ECOVIL_STANDIN_EXE, "--domain-id",     d,   "--rate-hz", "10",  "--duration-s", "20", "--csv",
      dir + "/car.csv",   "--phase-lead-ms", "3", "--dropout", "12:2"};
  for (const auto& a : testing::StandinStartArgs(sc)) car_args.push_back(a);
  const auto car = testing::Spawn(car_args, dir + "/car.out");
  ASSERT_GT(car.pid, 0);
  // Hand-over: the stranger reads the car's publisher_id and pose 1 s before the dropout and
  // replays them until 3 s after it.
  std::this_thread::sleep_for(11s);
  const auto stranger =
      testing::Spawn({VIL_ATTACKER_EXE, "spoof-publisher", "--domain", d, "--rate-hz", "10",
                      "--duration-s", "6", "--lead-ms", "0", "--jump-m", "0"},
                     dir + "/stranger.out");
  ASSERT_GT(stranger.pid, 0);
  EXPECT_EQ(testing::WaitExit(intruder, 15000), 0);
  EXPECT_EQ(testing::WaitExit(stranger, 15000), 0);
  EXPECT_EQ(testing::WaitExit(car, 30000), 0) << testing::ReadAll(car.output_path);
  EXPECT_EQ(testing::WaitExit(server, 30000), 0) << testing::ReadAll(server.output_path);
  const std::string log = testing::ReadAll(server.output_path);
  std::printf("%s\n", log.c_str());
  const std::string stranger_out = testing::ReadAll(stranger.output_path);
  EXPECT_EQ(stranger_out.find("car_publisher_id=0\n"), std::string::npos) << stranger_out;

  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));
  EXPECT_EQ(summary["collisions"].get<int>(), 0);
  int rows = 0;
  const double step_m = MaxEgoStepM(dir + "/serve/trajectories.csv", &rows);
  EXPECT_GT(rows, 150);
  EXPECT_LT(step_m, kMaxStepM) << "the ego jumped";
  // The car's samples accepted (every published one counts: the car is bound at its first).
  const std::size_t published = CountLines(dir + "/car.csv") - 1;
  ASSERT_GT(published, 150u);
  const double accepted = summary["faults"]["samples_accepted"].get<double>();
  EXPECT_GE(accepted, 0.95 * static_cast<double>(published)) << "car samples " << published;
  EXPECT_EQ(summary["faults"]["writer_hand_overs"].get<int>(), 0);
  // Each claimant is an alarm: in the log (its identity and claimed pose) and in session.json.
  EXPECT_GE(testing::Count(log, "ALARM: a writer claims the ego state"), 2u) << log;
  ASSERT_TRUE(summary.contains("ego_alarms"));
  EXPECT_GE(summary["ego_alarms"].size(), 2u);
  EXPECT_GE(summary["ego_claimants"].get<int>(), 2);
  // The status line names the bound writer and counts the claimants.
  EXPECT_NE(log.find("bound "), std::string::npos);
  EXPECT_NE(log.find("claimants 2"), std::string::npos);
  // Each alarm is followed by who the claimant says it is (its DCPSParticipant entry), also in
  // session.json's ego_events.
  EXPECT_GE(testing::Count(log, "ALARM: the claimant: participant "), 2u) << log;
  EXPECT_GE(testing::Count(log, ", process vil_attacker pid "), 2u) << log;
  std::size_t alarm_events = 0;
  for (const auto& e : summary["ego_events"]) alarm_events += e["kind"] == "alarm" ? 1 : 0;
  EXPECT_GE(alarm_events, 2u);
  EXPECT_EQ(summary["ego_writer_participant"]["process"], "ecovil_standin");
  EXPECT_EQ(summary["ego_writer_participant"]["pid"], std::to_string(car.pid));
}

// `ecovil serve` with its stdin a pipe the test writes the operator's commands to (the write end
// is close-on-exec: no other child holds it, so closing it is the server's EOF).
struct ServeWithStdin {
  testing::Child child;
  int stdin_fd = -1;
};
ServeWithStdin SpawnWithStdin(const std::vector<std::string>& args, const std::string& out) {
  ServeWithStdin s;
  s.child.output_path = out;
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) return s;
  std::vector<std::string> argv_s = args;
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], STDIN_FILENO);
  posix_spawn_file_actions_addopen(&fa, STDOUT_FILENO, out.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                   0644);
  posix_spawn_file_actions_adddup2(&fa, STDOUT_FILENO, STDERR_FILENO);
  if (posix_spawn(&s.child.pid, argv[0], &fa, nullptr, argv.data(), environ) != 0) s.child.pid = -1;
  posix_spawn_file_actions_destroy(&fa);
  ::close(fds[0]);
  s.stdin_fd = fds[1];
  return s;
}

void Type(int fd, const std::string& line) {
  const std::string l = line + "\n";
  ASSERT_EQ(::write(fd, l.data(), l.size()), static_cast<ssize_t>(l.size()));
}

// Waits (bounded) until the log holds `what` at least n times.
bool LogShows(const std::string& path, const std::string& what, std::size_t n = 1,
              int timeout_ms = 8000) {
  return bridge::testing::WaitUntil(
      [&] { return testing::Count(testing::ReadAll(path), what) >= n; }, timeout_ms);
}

std::uint64_t MaxAccepted(const testing::Observed& o) {
  std::uint64_t m = 0;
  for (const auto& st : o.status) m = std::max(m, st.faults.samples_accepted);
  return m;
}

// Published samples of car.csv (t_ms,stamp_ns,...) stamped at or after since_ns.
std::size_t PublishedSince(const std::string& path, std::int64_t since_ns) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::size_t n = 0;
  while (std::getline(in, line)) {
    const std::size_t a = line.find(',');
    if (a == std::string::npos) continue;
    if (std::stoll(line.substr(a + 1)) >= since_ns) ++n;
  }
  return n;
}

// vil-short with the start signal green at 14 s (4 s), in dir; "" if the scenario changed.
std::string LateGreenScenario(const std::string& dir) {
  std::string yaml = testing::ReadAll(kScenario);
  const std::string green = "green_onset_s: 4}";
  if (yaml.find(green) == std::string::npos) return "";
  yaml.replace(yaml.find(green), green.size(), "green_onset_s: 14}");
  const std::string scenario = dir + "/vil-short-late-green.yaml";
  std::ofstream(scenario) << yaml;
  return scenario;
}

// Issue 21, the operator's decision (`ecovil serve --confirm-ego`, commands on stdin): the car at
// its start pose is a candidate, printed with who it says it is, and is not bound before
// `confirm`; an unknown command is refused and changes nothing; `confirm` binds it and it drives;
// `release` unbinds it (the ego goes stale, the reference is a stopping one) and its samples are
// refused; a second `confirm` (the car still at its start pose: the start signal turns green at
// 14 s here) binds it again, and >= 95 % of its samples are accepted from then on. The bound
// line and the status line name the car's host, process and participant name (as it claims
// them); session.json has every confirm / release with its time.
TEST(VilConfirmEgo, NothingIsBoundBeforeConfirmReleaseUnbindsAndConfirmRebinds) {
  bridge::testing::UseLoopbackConfig();
  // Every slot of tests/vil is taken; the bench's second one (bridge_bench is not a ctest test).
  const int domain = bridge::testing::TestDomain(bridge::testing::kBenchDomains + 1);
  const std::string dir = ecovil::testing::FreshTestDir("vil_confirm_ego");
  std::filesystem::create_directories(dir);
  // The car waits at its start pose while the operator confirms, releases and confirms again.
  const std::string scenario = LateGreenScenario(dir);
  ASSERT_FALSE(scenario.empty());
  const core::Scenario sc = core::LoadScenario(scenario);
  const std::string d = std::to_string(domain);
  testing::SessionMonitor monitor(domain);

  const std::string log_path = dir + "/serve.out";
  ServeWithStdin server = SpawnWithStdin(
      {ECOVIL_EXE, "serve", scenario, "--rate", "10", "--domain", d, "--ego-controller", "cav",
       "--duration-s", "24", "--out", dir + "/serve", "--no-plot", "--confirm-ego"},
      log_path);
  ASSERT_GT(server.child.pid, 0);
  std::this_thread::sleep_for(1500ms);
  std::vector<std::string> car_args = {
      ECOVIL_STANDIN_EXE, "--domain-id", d,       "--rate-hz",     "10",
      "--duration-s",     "21",          "--csv", dir + "/car.csv"};
  for (const auto& a : testing::StandinStartArgs(sc)) car_args.push_back(a);
  const auto car = testing::Spawn(car_args, dir + "/car.out");
  ASSERT_GT(car.pid, 0);
  char host[256] = {};
  ::gethostname(host, sizeof host - 1);
  const std::string car_identity = "name 'ecovil_car ego', host " + std::string(host) +
                                   ", process ecovil_standin pid " + std::to_string(car.pid);

  // The candidate is printed, with its claimed identity and pose; nothing is bound.
  ASSERT_TRUE(LogShows(log_path, "type 'confirm' to bind it")) << testing::ReadAll(log_path);
  std::this_thread::sleep_for(1s);
  std::string log = testing::ReadAll(log_path);
  EXPECT_NE(log.find("ego claimed by participant"), std::string::npos) << log;
  EXPECT_NE(log.find(car_identity), std::string::npos) << log;
  EXPECT_EQ(log.find("ego bound to"), std::string::npos) << log;
  EXPECT_EQ(MaxAccepted(monitor.Take()), 0u) << "bound before the operator's confirm";
  // An unknown command: one error line, nothing changes.
  Type(server.stdin_fd, "bind it now");
  ASSERT_TRUE(LogShows(log_path, "unknown command 'bind it now'")) << testing::ReadAll(log_path);
  std::this_thread::sleep_for(500ms);
  EXPECT_EQ(testing::ReadAll(log_path).find("ego bound to"), std::string::npos);
  EXPECT_EQ(MaxAccepted(monitor.Take()), 0u);

  // confirm: bound, named.
  Type(server.stdin_fd, "confirm");
  ASSERT_TRUE(LogShows(log_path, "ego bound to DDS writer")) << testing::ReadAll(log_path);
  std::this_thread::sleep_for(2s);
  log = testing::ReadAll(log_path);
  const std::size_t bound_at = log.find("ego bound to DDS writer");
  const std::string bound_line = log.substr(bound_at, log.find('\n', bound_at) - bound_at);
  EXPECT_NE(bound_line.find(car_identity), std::string::npos) << bound_line;
  EXPECT_NE(bound_line.find("(claimed by the participant)"), std::string::npos) << bound_line;
  EXPECT_NE(log.find("(host " + std::string(host) + ", ecovil_standin/" + std::to_string(car.pid) +
                     ", name 'ecovil_car ego', claimed)"),
            std::string::npos)
      << "the status line names the bound car\n"
      << log;
  const std::uint64_t accepted_bound = MaxAccepted(monitor.Take());
  EXPECT_GT(accepted_bound, 5u);

  // release: unbound, the ego goes stale and gets a stopping reference, samples refused.
  const std::size_t refs_before = monitor.Take().references.size();
  Type(server.stdin_fd, "release");
  ASSERT_TRUE(LogShows(log_path, "ego unbound (was ")) << testing::ReadAll(log_path);
  std::this_thread::sleep_for(1500ms);
  testing::Observed seen = monitor.Take();
  const std::uint64_t accepted_released = MaxAccepted(seen);
  EXPECT_LE(accepted_released, accepted_bound + 15) << "still accepted after the release";
  ASSERT_GT(seen.references.size(), refs_before);
  EXPECT_EQ(seen.references.back().mode, bridge::ReferenceMode::kStopping);
  EXPECT_LT(seen.references.back().accel_mps2, 0.0);
  EXPECT_EQ(seen.status.back().ego_health, bridge::EgoHealth::kStale);
  std::this_thread::sleep_for(1s);
  EXPECT_EQ(MaxAccepted(monitor.Take()), accepted_released) << "accepted while released";

  // A second confirm (the car is a candidate again at its start pose) binds it again.
  ASSERT_TRUE(LogShows(log_path, "type 'confirm' to bind it", 2)) << testing::ReadAll(log_path);
  Type(server.stdin_fd, "confirm");
  ASSERT_TRUE(LogShows(log_path, "ego bound to DDS writer", 2)) << testing::ReadAll(log_path);
  const std::int64_t rebound_ns = bridge::NowNs();
  Type(server.stdin_fd, "status");

  EXPECT_EQ(testing::WaitExit(car, 30000), 0) << testing::ReadAll(car.output_path);
  ::close(server.stdin_fd);  // EOF: no more commands
  EXPECT_EQ(testing::WaitExit(server.child, 30000), 0) << testing::ReadAll(log_path);
  monitor.Stop();
  log = testing::ReadAll(log_path);
  std::printf("%s\n", log.c_str());
  EXPECT_NE(log.find("status: ego bound to DDS writer"), std::string::npos);
  EXPECT_NE(log.find("stdin closed (EOF)"), std::string::npos);

  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));
  EXPECT_EQ(summary["collisions"].get<int>(), 0);
  int rows = 0;
  const double step_m = MaxEgoStepM(dir + "/serve/trajectories.csv", &rows);
  EXPECT_LT(step_m, kMaxStepM) << "the ego jumped";
  // Driven once bound again: >= 95 % of the samples published since accepted.
  const std::size_t published = PublishedSince(dir + "/car.csv", rebound_ns);
  ASSERT_GT(published, 80u);
  const double accepted =
      summary["faults"]["samples_accepted"].get<double>() - static_cast<double>(accepted_released);
  EXPECT_GE(accepted, 0.95 * static_cast<double>(published));
  // The operator's decisions, in order, with their times; the writer's claimed identity.
  std::vector<std::string> kinds;
  double last_t = -1.0;
  for (const auto& e : summary["ego_events"]) {
    const std::string k = e["kind"];
    if (k == "confirm" || k == "release" || k == "bound" || k == "unbound") kinds.push_back(k);
    EXPECT_GE(e["sim_time_s"].get<double>(), last_t);
    last_t = e["sim_time_s"].get<double>();
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"confirm", "bound", "release", "unbound", "confirm",
                                             "bound"}));
  EXPECT_EQ(summary["ego_writer_participant"]["host"], host);
  EXPECT_EQ(summary["ego_writer_participant"]["name"], "ecovil_car ego");
  EXPECT_EQ(summary["ego_writer_participant"]["pid"], std::to_string(car.pid));
  EXPECT_TRUE(summary["confirm_ego"].get<bool>());
}

// `release` without --confirm-ego (`--operator-commands`): the car at its start pose is bound by
// the arming rule alone, `confirm` while it is bound is refused (nothing changes), `release`
// unbinds it and the start-pose rule binds it again (it is still there).
TEST(VilConfirmEgo, ReleaseWithoutConfirmEgoRearmsByTheStartPoseRule) {
  bridge::testing::UseLoopbackConfig();
  // Every slot of tests/vil is taken; the bench's first one (bridge_bench is not a ctest test).
  const int domain = bridge::testing::TestDomain(bridge::testing::kBenchDomains + 0);
  const std::string dir = ecovil::testing::FreshTestDir("vil_release_rearm");
  std::filesystem::create_directories(dir);
  const std::string scenario = LateGreenScenario(dir);
  ASSERT_FALSE(scenario.empty());
  const core::Scenario sc = core::LoadScenario(scenario);
  const std::string d = std::to_string(domain);
  const std::string log_path = dir + "/serve.out";
  ServeWithStdin server = SpawnWithStdin(
      {ECOVIL_EXE, "serve", scenario, "--rate", "10", "--domain", d, "--ego-controller", "cav",
       "--duration-s", "11", "--out", dir + "/serve", "--no-plot", "--operator-commands"},
      log_path);
  ASSERT_GT(server.child.pid, 0);
  std::this_thread::sleep_for(1500ms);
  std::vector<std::string> car_args = {
      ECOVIL_STANDIN_EXE, "--domain-id", d, "--rate-hz", "10", "--duration-s", "8"};
  for (const auto& a : testing::StandinStartArgs(sc)) car_args.push_back(a);
  const auto car = testing::Spawn(car_args, dir + "/car.out");
  ASSERT_GT(car.pid, 0);
  ASSERT_TRUE(LogShows(log_path, "(armed: its sample at the start pose)"))
      << testing::ReadAll(log_path);
  Type(server.stdin_fd, "confirm");
  ASSERT_TRUE(LogShows(log_path, "error: confirm: the ego is bound already"))
      << testing::ReadAll(log_path);
  Type(server.stdin_fd, "release");
  ASSERT_TRUE(LogShows(log_path, "ego unbound (was ")) << testing::ReadAll(log_path);
  EXPECT_TRUE(LogShows(log_path, "(armed: its sample at the start pose)", 2))
      << "not re-armed by the start pose\n"
      << testing::ReadAll(log_path);
  EXPECT_EQ(testing::WaitExit(car, 20000), 0) << testing::ReadAll(car.output_path);
  ::close(server.stdin_fd);
  EXPECT_EQ(testing::WaitExit(server.child, 20000), 0) << testing::ReadAll(log_path);
  const std::string log = testing::ReadAll(log_path);
  EXPECT_EQ(log.find("type 'confirm'"), std::string::npos) << "asked for a confirmation\n" << log;
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));
  std::vector<std::string> kinds;
  for (const auto& e : summary["ego_events"]) {
    const std::string k = e["kind"];
    if (k == "confirm" || k == "release" || k == "bound" || k == "unbound") kinds.push_back(k);
  }
  EXPECT_EQ(kinds, (std::vector<std::string>{"bound", "release", "unbound", "bound"}));
  EXPECT_FALSE(summary["confirm_ego"].get<bool>());
}

}  // namespace
}  // namespace ecovil::vil
