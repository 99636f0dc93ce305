// Experiment matrix: loading (strict errors), expansion (counts, the once-only rule, identities),
// and one end-to-end sweep through the real executable (resume skips completed runs).

#include "experiment/sweep.h"

#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <thread>

#include "core/config_error.h"
#include "core/install_paths.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kScenarios = std::string(ECOVIL_SOURCE_DIR) + "/scenarios";

#if !ECOVIL_SWEEP_E2E
// Writes a matrix file beside the committed scenarios' copies so relative route paths resolve.
std::string WriteMatrix(const std::string& name, const std::string& body) {
  const fs::path dir = ecovil::testing::TestScratchPath("sweep_test_matrices");
  fs::create_directories(dir);
  for (const char* s : {"synthetic.yaml", "peachtree.yaml"}) {
    fs::copy_file(kScenarios + "/" + s, dir / s, fs::copy_options::overwrite_existing);
  }
  const fs::path p = dir / (name + ".yaml");
  std::ofstream(p) << body;
  return p.string();
}

const char* kFull = R"(name: full
routes: {synthetic: synthetic.yaml, peachtree: peachtree.yaml}
traffic: {none: [], partial: [1, 11]}
ego_controllers: [hv, av, cav]
v2i_ranges_m: [0, 150, 300, 600, 1200]
seeds: [1, 2, 3, 4, 5]
output_dir: runs/x
)";

std::string Replace(std::string s, const std::string& from, const std::string& to) {
  const auto p = s.find(from);
  if (p == std::string::npos)
    ADD_FAILURE() << "no '" << from << "' in the matrix";
  else
    s.replace(p, from.size(), to);
  return s;
}

std::string LoadError(const std::string& body) {
  const std::string path = WriteMatrix("bad", body);
  try {
    (void)LoadSweepMatrix(path);
  } catch (const core::ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(SweepMatrix, LoadsTheCommittedMatricesWithTheirRoutesResolved) {
  const auto m = LoadSweepMatrix(kScenarios + "/matrix.yaml");
  ASSERT_EQ(m.routes.size(), 2u);
  EXPECT_EQ(m.routes[0].name, "synthetic");
  EXPECT_EQ(m.routes[0].scenario.name, "synthetic");
  EXPECT_TRUE(fs::path(m.routes[1].scenario_file).is_absolute());
  EXPECT_GE(m.seeds.size(), 5u);
  ASSERT_EQ(m.traffic.size(), 4u);
  EXPECT_EQ(m.traffic[1].automated_ids, (std::vector<int>{1, 11}));
  EXPECT_FALSE(m.traffic[1].controller.has_value());
  EXPECT_EQ(m.traffic[2].name, "partial-q");
  EXPECT_EQ(m.traffic[2].automated_ids, (std::vector<int>{1, 11}));
  EXPECT_EQ(m.traffic[2].controller, core::DriverKind::kConnectedAutomatedQueue);
  EXPECT_EQ(m.traffic[3].name, "partial-fuel");
  EXPECT_EQ(m.traffic[3].automated_ids, (std::vector<int>{1, 11}));
  EXPECT_EQ(m.traffic[3].controller, core::DriverKind::kConnectedAutomatedFuel);
  // 2 routes x 5 seeds x (none: hv, av once + cav, cav-q, cav-fuel, glosa x 5 ranges; partial,
  // partial-q and partial-fuel: 6 egos x 5 ranges)
  EXPECT_EQ(ExpandMatrix(m).size(), 2u * m.seeds.size() * (2 + 20 + 3 * 30));
  EXPECT_TRUE(m.compact_outputs);
  const auto smoke = LoadSweepMatrix(kScenarios + "/matrix-smoke.yaml");
  EXPECT_EQ(ExpandMatrix(smoke).size(), 6u);
  const auto pen = LoadSweepMatrix(kScenarios + "/matrix-penetration.yaml");
  EXPECT_EQ(ExpandMatrix(pen).size(), 320u);
  EXPECT_EQ(pen.traffic.back().name, "pen0.5");
  EXPECT_EQ(PenetrationIds(0.5, 13), (std::vector<int>{1, 3, 5, 7, 9, 11, 13}));
}

TEST(SweepMatrix, ExpandsRangeIndependentCombinationsOnce) {
  const auto m = LoadSweepMatrix(WriteMatrix("full", kFull));
  const auto runs = ExpandMatrix(m);
  // per route and seed: none x {hv, av} once + none x cav x 5 ranges + partial x 3 egos x 5 ranges
  // = 22
  const std::size_t per_route_seed = 2 + 5 + 15;
  EXPECT_EQ(runs.size(), m.routes.size() * m.seeds.size() * per_route_seed);
  std::set<std::string> ids;
  for (const auto& r : runs) {
    EXPECT_TRUE(ids.insert(r.Id()).second) << "duplicate identity " << r.Id();
    const bool connected =
        r.ego == core::DriverKind::kConnectedAutomated || !r.automated_ids.empty();
    EXPECT_EQ(r.v2i_range_m.has_value(), connected) << r.Id();
  }
  EXPECT_TRUE(ids.count("synthetic_none_hv_rna_s1"));
  EXPECT_TRUE(ids.count("peachtree_none_av_rna_s5"));
  EXPECT_TRUE(ids.count("peachtree_partial_hv_r0_s3"));
  EXPECT_TRUE(ids.count("synthetic_none_cav_r1200_s2"));
  EXPECT_FALSE(ids.count("synthetic_none_hv_r300_s1"));
}

TEST(SweepMatrix, ControllerVariantsAreAnAxisOnlyWhereAnAutomatedVehicleIs) {
  const std::string body = Replace(kFull, "output_dir: runs/x",
                                   "controller_variants:\n  th1: {av.time_headway_s: 1.0}\n"
                                   "  th0: {av.time_headway_s: 0, cav.tuning: no_traffic}\noutput_dir: runs/x");
  const auto m = LoadSweepMatrix(WriteMatrix("variants", body));
  ASSERT_EQ(m.controller_variants.size(), 2u);
  EXPECT_EQ(m.controller_variants[1].overrides,
            (std::vector<std::string>{"controllers.av.time_headway_s=0", "controllers.cav.tuning=no_traffic"}));
  const auto runs = ExpandMatrix(m);
  // per route and seed: HV ego behind all-human traffic once; every other combination twice.
  EXPECT_EQ(runs.size(), m.routes.size() * m.seeds.size() * (1 + 2 * (1 + 5 + 15)));
  std::set<std::string> ids;
  for (const auto& r : runs) EXPECT_TRUE(ids.insert(r.Id()).second) << r.Id();
  EXPECT_TRUE(ids.count("synthetic_none_hv_rna_s1_th1"));
  EXPECT_FALSE(ids.count("synthetic_none_hv_rna_s1_th0"));
  EXPECT_TRUE(ids.count("peachtree_partial_av_r0_s2_th0"));
  for (const auto& r : runs) {
    if (r.Id() != "peachtree_partial_av_r0_s2_th0") continue;
    const auto a = r.WorkerArgs("/tmp/x");
    const auto it = std::find(a.begin(), a.end(), "controllers.av.time_headway_s=0");
    ASSERT_NE(it, a.end());
    EXPECT_EQ(*(it - 1), "--set");
  }
  // A variant that does not apply is a load error naming it.
  EXPECT_THAT(LoadError(Replace(kFull, "output_dir: runs/x", "controller_variants:\n  bad: {av.nope: 1}\noutput_dir: runs/x")),
              HasSubstr("bad"));
  EXPECT_THAT(LoadError(Replace(kFull, "output_dir: runs/x",
                                "controller_variants:\n  neg: {av.time_headway_s: -1}\noutput_dir: runs/x")),
              HasSubstr("time_headway_s"));
}

TEST(SweepMatrix, WorkerArgumentsCarryTheRunIdentity) {
  const auto m = LoadSweepMatrix(WriteMatrix("full", kFull));
  const auto runs = ExpandMatrix(m);
  const auto it = std::find_if(runs.begin(), runs.end(), [](const RunSpec& r) {
    return r.Id() == "peachtree_partial_cav_r150_s4";
  });
  ASSERT_NE(it, runs.end());
  const auto a = it->WorkerArgs("/tmp/x");
  const std::vector<std::string> expect = {"run",
                                           it->scenario_file,
                                           "--out",
                                           "/tmp/x",
                                           "--seed",
                                           "4",
                                           "--ego-controller",
                                           "cav",
                                           "--v2i-range",
                                           "150",
                                           "--quiet",
                                           "--no-plot",
                                           "--set",
                                           "output.fcd_gzip=true",
                                           "--set",
                                           "output.trajectories=false",
                                           "--set",
                                           "output.plans=false",
                                           "--automated-ids",
                                           "1",
                                           "11"};
  EXPECT_EQ(a, expect);
  const auto hv = std::find_if(runs.begin(), runs.end(), [](const RunSpec& r) {
    return r.Id() == "synthetic_none_hv_rna_s1";
  });
  ASSERT_NE(hv, runs.end());
  EXPECT_THAT(hv->WorkerArgs("/tmp/y"), ::testing::Contains("--no-automated"));
}

TEST(SweepMatrix, RangeMattersOnlyWithAConnectedVehicle) {
  const TrafficLevel none{"none", {}, std::nullopt, std::nullopt},
      partial{"partial", {1, 11}, std::nullopt, std::nullopt};
  EXPECT_FALSE(RangeMatters(core::DriverKind::kHuman, none));
  EXPECT_FALSE(RangeMatters(core::DriverKind::kAutomated, none));
  EXPECT_TRUE(RangeMatters(core::DriverKind::kConnectedAutomated, none));
  EXPECT_TRUE(RangeMatters(core::DriverKind::kHuman, partial));
  EXPECT_TRUE(RangeMatters(core::DriverKind::kAutomated, partial));
}

TEST(SweepMatrix, TrafficMapFormSaysWhatTheAutomatedVehiclesRun) {
  const auto m = LoadSweepMatrix(WriteMatrix(
      "mapform", Replace(kFull, "partial: [1, 11]}",
                         "partial: [1, 11], partial-q: {vehicles: [1, 11], controller: cav-q}}")));
  ASSERT_EQ(m.traffic.size(), 3u);
  EXPECT_EQ(m.traffic[2].controller, core::DriverKind::kConnectedAutomatedQueue);
  bool seen = false;
  for (const auto& r : ExpandMatrix(m)) {
    if (r.traffic != "partial-q") continue;
    seen = true;
    const auto a = r.WorkerArgs("d");
    EXPECT_NE(std::find(a.begin(), a.end(), "traffic.automated_controller=cav-q"), a.end())
        << r.Id();
  }
  EXPECT_TRUE(seen);
  EXPECT_THAT(LoadError(Replace(kFull, "partial: [1, 11]}",
                                "partial: {vehicles: [1, 11], controller: bus}}")),
              HasSubstr("traffic.partial.controller: unknown controller 'bus'"));
  EXPECT_THAT(
      LoadError(Replace(kFull, "partial: [1, 11]}", "partial: {vehicles: [1, 11], colour: red}}")),
      HasSubstr("colour: unknown key"));
}

TEST(SweepMatrix, BadMatricesAreFileKeyProblemErrors) {
  EXPECT_THAT(LoadError(std::string(kFull) + "colour: red\n"),
              HasSubstr("bad.yaml: colour: unknown key"));
  EXPECT_THAT(LoadError(Replace(kFull, "seeds: [1, 2, 3, 4, 5]\n", "")),
              HasSubstr("seeds: missing required key"));
  EXPECT_THAT(LoadError(Replace(kFull, "[hv, av, cav]", "[hv, bus]")),
              HasSubstr("ego_controllers: unknown controller 'bus'"));
  EXPECT_THAT(LoadError(Replace(kFull, "[0, 150,", "[-5, 150,")),
              HasSubstr("v2i_ranges_m: range -5 m outside"));
  EXPECT_THAT(LoadError(Replace(kFull, "[0, 150,", "[0, 0,")),
              HasSubstr("v2i_ranges_m: range 0 listed twice"));
  EXPECT_THAT(LoadError(Replace(kFull, "[1, 2, 3,", "[1, 1, 3,")),
              HasSubstr("seeds: seed 1 listed twice"));
  EXPECT_THAT(LoadError(Replace(kFull, "seeds: [1,", "seeds: [x,")),
              HasSubstr("seeds[0]: cannot read 'x'"));
  EXPECT_THAT(LoadError(Replace(kFull, "[1, 11]", "[1, 14]")),
              HasSubstr("traffic.partial: automated id 14 outside 1..13"));
  EXPECT_THAT(LoadError(Replace(kFull, "peachtree: peachtree.yaml", "peachtree: nowhere.yaml")),
              HasSubstr("routes.peachtree: scenario does not load"));
  EXPECT_THAT(
      LoadError(Replace(kFull, "synthetic: synthetic.yaml,", "syn_thetic: synthetic.yaml,")),
      HasSubstr("routes.syn_thetic: route names use"));
  EXPECT_THAT(LoadError(Replace(kFull, "traffic: {none: [], partial: [1, 11]}", "traffic: {}")),
              HasSubstr("traffic: needs at least one"));
  // Issue 10: a repeated route (or any key) ran twice into one directory; seeds beyond SUMO's int.
  EXPECT_THAT(LoadError(Replace(kFull, "peachtree: peachtree.yaml", "peachtree: peachtree.yaml, peachtree: synthetic.yaml")),
              HasSubstr("bad.yaml: routes.peachtree: duplicate key"));
  EXPECT_THAT(LoadError(Replace(kFull, "seeds: [1, 2, 3, 4, 5]\n", "seeds: [1, 2, 3, 4, 5]\nseeds: [6]\n")),
              HasSubstr("seeds: duplicate key"));
  EXPECT_THAT(LoadError(Replace(kFull, "seeds: [1,", "seeds: [2147483648,")), HasSubstr("seed 2147483648 outside"));
  EXPECT_THAT(LoadError(Replace(kFull, "output_dir: runs/x", "output_dir: ~")), HasSubstr("output_dir: has no value"));
  // Found by fuzz_matrix: a route file name beyond NAME_MAX escaped as std::filesystem_error.
  EXPECT_THAT(LoadError(Replace(kFull, "peachtree: peachtree.yaml", "peachtree: " + std::string(300, 'Z') + ".yaml")),
              HasSubstr("routes.peachtree: scenario path"));
  std::string many = "seeds: [";
  for (int i = 0; i < 2000; ++i) many += std::to_string(i) + (i + 1 < 2000 ? ", " : "]\n");
  EXPECT_THAT(LoadError(Replace(kFull, "seeds: [1, 2, 3, 4, 5]\n", many)), HasSubstr("more than 100000"));
}

// A stand-in worker: a shell script that answers like `ecovil run --quiet` does. Seed 1 writes an
// ok summary, seed 2 an integrity failure (exit 3), seed 3 errors without a summary, seed 4
// crashes, seed 5 writes a badly typed summary (exit 0), seed 6 hangs.
std::string FakeWorker() {
  const fs::path p = fs::path(ecovil::testing::TestScratchPath("sweep_test_fake_worker").string() + ".sh");
  std::ofstream(p) << R"(#!/bin/sh
out=""; seed=""
while [ $# -gt 0 ]; do
  case "$1" in --out) out="$2"; shift ;; --seed) seed="$2"; shift ;; esac
  shift
done
echo "fake worker seed $seed"
case "$seed" in
  1) echo '{"simulated_s": 100, "ego": {"fuel_midsuv_g": 1, "fuel_sumo_g": 1, "travel_time_s": 1, "stops": 0}, "integrity": {"collisions": 0, "red_violations": 0, "ego_reached_end": true, "ok": true}, "vehicles": []}' > "$out/summary.json"
     echo '{"wall_s": 2.0}' > "$out/run_info.json"; exit 0 ;;
  2) echo '{"simulated_s": 100, "ego": {"fuel_midsuv_g": 1, "fuel_sumo_g": 1, "travel_time_s": 1, "stops": 0}, "integrity": {"collisions": 1, "red_violations": 0, "ego_reached_end": true, "ok": false}, "vehicles": []}' > "$out/summary.json"; exit 3 ;;
  3) echo "error: something" >&2; exit 1 ;;
  5) echo '{"simulated_s": 100, "ego": {"fuel_midsuv_g": 1, "fuel_sumo_g": 1, "travel_time_s": 1, "stops": "x"}, "integrity": {"collisions": 0, "red_violations": 0, "ego_reached_end": true, "ok": true}, "vehicles": []}' > "$out/summary.json"; exit 0 ;;
  6) echo $$ > "$out/worker.pid"; exec sleep 60 ;;
  *) kill -SEGV $$ ;;
esac
)";
  fs::permissions(p, fs::perms::owner_all);
  return p.string();
}

TEST(RunSweep, FlagsIntegrityFailuresAndReportsFailedWorkersWithTheirLogs) {
  const std::string path = WriteMatrix("fake", R"(name: fake
routes: {peachtree: peachtree.yaml}
traffic: {none: []}
ego_controllers: [hv]
v2i_ranges_m: [0]
seeds: [1, 2, 3, 4]
output_dir: runs/fake
)");
  const auto m = LoadSweepMatrix(path);
  SweepOptions opt;
  opt.jobs = 2;
  opt.out_dir = ecovil::testing::TestScratchPath("sweep_test_fake").string();
  fs::remove_all(opt.out_dir);
  opt.executable = FakeWorker();
  opt.report = false;
  opt.progress = nullptr;
  const auto r = RunSweep(m, opt);
  ASSERT_EQ(r.runs.size(), 4u);
  EXPECT_EQ(r.runs[0].status, RunStatus::kOk);
  EXPECT_EQ(r.runs[1].status, RunStatus::kIntegrityFailed);
  EXPECT_EQ(r.runs[2].status, RunStatus::kError);
  EXPECT_EQ(r.runs[2].exit_code, 1);
  EXPECT_EQ(r.runs[3].status, RunStatus::kCrashed);
  EXPECT_EQ(r.runs[3].exit_code, SIGSEGV);
  EXPECT_EQ(r.integrity_failures, 1);
  EXPECT_EQ(r.worker_failures, 2);
  EXPECT_EQ(r.ExitCode(), 1);
  EXPECT_NEAR(r.runs[0].wall_s, 2.0, 1e-9);
  std::ifstream log(r.runs[2].log_path);
  std::stringstream ls;
  ls << log.rdbuf();
  EXPECT_THAT(ls.str(), HasSubstr("error: something"));  // worker stderr goes to worker.log
  std::ifstream csv(opt.out_dir + "/runs.csv");
  std::stringstream cs;
  cs << csv.rdbuf();
  EXPECT_THAT(cs.str(),
              HasSubstr("peachtree_none_hv_rna_s2,peachtree,none,,hv,n/a,2,integrity_failed,3,"));
  EXPECT_THAT(cs.str(), HasSubstr("peachtree_none_hv_rna_s3,peachtree,none,,hv,n/a,3,error,1,"));
  EXPECT_THAT(cs.str(), HasSubstr(r.runs[3].log_path));
  EXPECT_THAT(cs.str(), HasSubstr(",50.00,"));  // real-time factor 100 s / 2 s

  // Restart: the two runs with a summary are skipped, the failed ones are redone.
  const auto again = RunSweep(m, opt);
  EXPECT_EQ(again.skipped, 2);
  EXPECT_EQ(again.executed, 2);
  EXPECT_EQ(again.runs[1].status, RunStatus::kIntegrityFailed);
  EXPECT_EQ(again.ExitCode(), 1);
}

// ---- issue 10 ------------------------------------------------------------------------------

std::string SweepMatrixWithSeeds(const std::string& seeds) {
  return WriteMatrix("fake_seeds", "name: fake\nroutes: {peachtree: peachtree.yaml}\ntraffic: {none: []}\n"
                                      "ego_controllers: [hv]\nv2i_ranges_m: [0]\nseeds: [" + seeds +
                                          "]\noutput_dir: runs/fake\n");
}

SweepOptions FakeOptions(const std::string& tag) {
  SweepOptions opt;
  opt.jobs = 2;
  opt.out_dir = ecovil::testing::TestScratchPath(tag).string();
  fs::remove_all(opt.out_dir);
  opt.executable = FakeWorker();
  opt.report = false;
  opt.progress = nullptr;
  return opt;
}

// Fields of one CSV line (double quotes around a field may hold commas).
int CsvFields(const std::string& line) {
  int n = 1;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (c == ',' && !quoted) ++n;
  }
  return n;
}

TEST(RunSweep, ABadlyTypedSummaryFlagsThatRunAndTheTablesStayComplete) {
  const auto m = LoadSweepMatrix(SweepMatrixWithSeeds("1, 3, 5"));
  const SweepOptions opt = FakeOptions("sweep_test_badsummary");
  const auto r = RunSweep(m, opt);
  ASSERT_EQ(r.runs.size(), 3u);
  EXPECT_EQ(r.runs[0].status, RunStatus::kOk);
  EXPECT_EQ(r.runs[2].status, RunStatus::kError);
  EXPECT_EQ(r.runs[2].exit_code, 0);
  EXPECT_THAT(r.runs[2].problem, HasSubstr("stops is not an integer"));
  EXPECT_EQ(r.worker_failures, 2);
  EXPECT_FALSE(IsRunComplete(r.runs[2].run_dir));  // redone on restart
  std::ifstream csv(opt.out_dir + "/runs.csv");
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(csv, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 4u);  // header + every run
  for (const auto& l : lines) EXPECT_EQ(CsvFields(l), CsvFields(lines[0])) << l;  // error rows too
  EXPECT_THAT(lines[3], HasSubstr("peachtree_none_hv_rna_s5,peachtree,none,,hv,n/a,5,error,0,,,,,,,,,"));
  EXPECT_FALSE(fs::exists(opt.out_dir + "/runs.csv.tmp"));
  std::ifstream sj(opt.out_dir + "/sweep.json");
  std::stringstream ss;
  ss << sj.rdbuf();
  EXPECT_THAT(ss.str(), HasSubstr("summary.json unusable"));
}

TEST(RunSweep, ASecondSweepIntoTheSameDirectoryIsRefused) {
  const auto m = LoadSweepMatrix(SweepMatrixWithSeeds("1"));
  const SweepOptions opt = FakeOptions("sweep_test_lock");
  fs::create_directories(opt.out_dir);
  const int fd = ::open((opt.out_dir + "/sweep.lock").c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);  // "the other sweep"
  try {
    (void)RunSweep(m, opt);
    ADD_FAILURE() << "a second sweep ran";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("another sweep is running in " + opt.out_dir));
  }
  EXPECT_FALSE(fs::exists(opt.out_dir + "/runs/peachtree_none_hv_rna_s1/worker.log"));
  ::close(fd);
  EXPECT_EQ(RunSweep(m, opt).runs[0].status, RunStatus::kOk);  // the lock is gone with its holder
}

bool ProcessAlive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return false;
  const auto close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && text[close + 2] != 'Z';
}

TEST(RunSweep, WorkersDieWhenTheSweepIsKilled) {
  const auto m = LoadSweepMatrix(SweepMatrixWithSeeds("6"));
  const SweepOptions opt = FakeOptions("sweep_test_pdeath");
  const std::string pid_file = opt.out_dir + "/runs/peachtree_none_hv_rna_s6/worker.pid";
  const pid_t sweep = ::fork();
  if (sweep == 0) {
    (void)RunSweep(m, opt);
    ::_exit(0);
  }
  pid_t worker = 0;
  for (int i = 0; i < 200 && worker == 0; ++i) {
    std::ifstream in(pid_file);
    if (!(in >> worker)) worker = 0;
    if (worker == 0) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  ASSERT_GT(worker, 0) << "the worker never started";
  EXPECT_TRUE(ProcessAlive(worker));
  ::kill(sweep, SIGKILL);
  ::waitpid(sweep, nullptr, 0);
  bool alive = true;
  for (int i = 0; i < 100 && alive; ++i) {
    alive = ProcessAlive(worker);
    if (alive) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (alive) ::kill(worker, SIGKILL);
  EXPECT_FALSE(alive) << "worker " << worker << " outlived the killed sweep";
}

TEST(RunSweep, TheReportStartsWithoutAShellWhateverTheDirectoryIsCalled) {
  const auto m = LoadSweepMatrix(SweepMatrixWithSeeds("1"));
  const std::string scratch = ecovil::testing::FreshTestDir("sweep_test_inject");
  SweepOptions opt = FakeOptions("sweep_test_inject_unused");
  opt.out_dir = scratch + "/x'; touch " + scratch + "/PWNED; '";
  opt.report = true;
  const auto r = RunSweep(m, opt);
  EXPECT_EQ(r.runs[0].status, RunStatus::kOk);
  EXPECT_TRUE(fs::exists(opt.out_dir + "/report.log"));  // the report ran, with its log in place
  EXPECT_FALSE(fs::exists(scratch + "/PWNED"));
}

// ---- issue 24 items 1-3, issue 19 (the share axis) ---------------------------------------------

std::string Slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SweepMatrix, RangesAreCarriedExactlyIntoIdsAndWorkerArguments) {
  EXPECT_EQ(ExactLabel(300.0), "300");
  EXPECT_EQ(ExactLabel(12.5), "12.5");
  EXPECT_EQ(ExactLabel(1234.5678), "1234.5678");
  EXPECT_EQ(ExactLabel(0.00001), "0.00001");
  EXPECT_EQ(std::strtod(ExactLabel(0.1 + 0.2).c_str(), nullptr), 0.1 + 0.2);
  const auto m = LoadSweepMatrix(
      WriteMatrix("exact", Replace(kFull, "v2i_ranges_m: [0, 150, 300, 600, 1200]",
                                   "v2i_ranges_m: [1234.5678, 300.0001, 300.0002]")));
  std::set<std::string> ids;
  std::set<std::string> ranges_passed;
  for (const auto& r : ExpandMatrix(m)) {
    EXPECT_TRUE(ids.insert(r.Id()).second) << "two runs share " << r.Id();
    const auto a = r.WorkerArgs("/tmp/x");
    const auto it = std::find(a.begin(), a.end(), "--v2i-range");
    ASSERT_NE(it, a.end());
    if (r.v2i_range_m) ranges_passed.insert(*(it + 1));
  }
  EXPECT_EQ(ranges_passed, (std::set<std::string>{"1234.5678", "300.0001", "300.0002"}));
  EXPECT_TRUE(ids.count("peachtree_none_cav_r300.0001_s1"));
  EXPECT_TRUE(ids.count("peachtree_none_cav_r300.0002_s1"));
  EXPECT_TRUE(ids.count("peachtree_none_cav_r1234.5678_s1"));
  EXPECT_THAT(LoadError(Replace(kFull, "v2i_ranges_m: [0, 150, 300, 600, 1200]",
                                "v2i_ranges_m: [300.0001, 300.0001]")),
              HasSubstr("v2i_ranges_m: range 300.0001 listed twice"));
}

TEST(SweepMatrix, TheRunCountLimitCountsTheVariantAxis) {
  // 2 routes x 2 traffic x 3 egos x 5 ranges x 170 seeds = 10200 runs, x 10 variants > 100000.
  std::string seeds = "seeds: [";
  for (int i = 0; i < 170; ++i) seeds += std::to_string(i) + (i + 1 < 170 ? ", " : "]\n");
  std::string variants = "controller_variants:\n";
  for (int i = 0; i < 10; ++i) variants += "  v" + std::to_string(i) + ": {av.time_headway_s: 1}\n";
  const std::string body = Replace(Replace(kFull, "seeds: [1, 2, 3, 4, 5]\n", seeds),
                                   "output_dir: runs/x", variants + "output_dir: runs/x");
  EXPECT_THAT(LoadError(body), HasSubstr("seeds: the matrix has up to 102000 runs"));
  EXPECT_THAT(LoadError(body), HasSubstr("variants"));
}

TEST(SweepMatrix, TheRunKeyIsOneTupleForIdsAndColumns) {
  const std::string body = Replace(kFull, "output_dir: runs/x",
                                   "controller_variants:\n  th1: {av.time_headway_s: 1.0}\n"
                                   "  th05: {av.time_headway_s: 0.5}\noutput_dir: runs/x");
  std::set<std::vector<std::string>> keys;
  for (const auto& r : ExpandMatrix(LoadSweepMatrix(WriteMatrix("key", body)))) {
    EXPECT_TRUE(keys.insert(r.Key()).second) << r.Id();
    const auto k = r.Key();
    EXPECT_EQ(k[4], r.variant);
    EXPECT_THAT(r.Id(), HasSubstr("_" + k[4]));  // the variant is part of the id and of the key
  }
  EXPECT_EQ(std::string(kRunKeyColumns[4]), "controller_variant");
}

TEST(SweepMatrix, CompactOutputsKeepFullOutputsForPlotSeedsOnly) {
  const std::string plot =
      Replace(kFull, "output_dir: runs/x", "plot_seeds: [1]\noutput_dir: runs/x");
  const auto runs = ExpandMatrix(LoadSweepMatrix(WriteMatrix("compact", plot)));
  for (const auto& r : runs) {
    const auto a = r.WorkerArgs("/tmp/x");
    auto has = [&](const char* o) { return std::find(a.begin(), a.end(), o) != a.end(); };
    // Plot seeds: trajectories.csv and plans.csv for the figures, no FCD; the others: FCD gzipped.
    EXPECT_EQ(has("output.fcd=false"), r.seed == 1) << r.Id();
    EXPECT_EQ(has("output.fcd_gzip=true"), r.seed != 1) << r.Id();
    EXPECT_EQ(has("output.trajectories=false") && has("output.plans=false"), r.seed != 1) << r.Id();
  }
  const auto full = ExpandMatrix(LoadSweepMatrix(WriteMatrix(
      "full-out", Replace(plot, "output_dir: runs/x", "outputs: full\noutput_dir: runs/x"))));
  for (const auto& r : full)
    EXPECT_THAT(r.WorkerArgs("/tmp/x"), ::testing::Not(::testing::Contains("--set"))) << r.Id();
  EXPECT_THAT(LoadError(Replace(kFull, "output_dir: runs/x", "outputs: small\noutput_dir: runs/x")),
              HasSubstr("outputs: unknown value 'small' (compact or full)"));
}

TEST(SweepMatrix, PenetrationIdsAreEvenlySpacedAndTheSameForEverySeed) {
  EXPECT_EQ(PenetrationIds(0.0, 13), std::vector<int>{});
  EXPECT_EQ(PenetrationIds(0.1, 13), std::vector<int>{7});
  EXPECT_EQ(PenetrationIds(0.3, 13), (std::vector<int>{2, 5, 9, 12}));
  EXPECT_EQ(PenetrationIds(1.0, 13).size(), 13u);
  EXPECT_EQ(PenetrationIds(1.0, 13).back(), 13);
}

TEST(SweepMatrix, AutomatedShareIsAPenetrationAxisInTheRunKey) {
  const std::string body =
      Replace(kFull, "output_dir: runs/x", "automated_share: [0, 0.1, 0.3]\noutput_dir: runs/x");
  const auto m = LoadSweepMatrix(WriteMatrix("pen", body));
  ASSERT_EQ(m.traffic.size(), 5u);
  EXPECT_EQ(m.traffic[3].name, "pen0.1");
  const auto runs = ExpandMatrix(m);
  std::set<std::vector<std::string>> keys;
  for (const auto& r : runs) EXPECT_TRUE(keys.insert(r.Key()).second) << r.Id();
  const auto it = std::find_if(runs.begin(), runs.end(), [](const RunSpec& r) {
    return r.Id() == "peachtree_pen0.3_hv_r300_s2";  // automated traffic: the range matters
  });
  ASSERT_NE(it, runs.end());
  EXPECT_EQ(it->Key()[1], "pen0.3");
  EXPECT_EQ(it->automated_ids, (std::vector<int>{2, 5, 9, 12}));
  EXPECT_EQ(it->PenetrationText(), "0.3");
  const auto a = it->WorkerArgs("/tmp/x");
  const auto ids = std::find(a.begin(), a.end(), "--automated-ids");
  ASSERT_NE(ids, a.end());
  EXPECT_EQ(std::vector<std::string>(ids + 1, ids + 5),
            (std::vector<std::string>{"2", "5", "9", "12"}));
  // Share 0 automates nobody: the range changes nothing for the HV ego there.
  EXPECT_TRUE(std::any_of(runs.begin(), runs.end(),
                          [](const RunSpec& r) { return r.Id() == "synthetic_pen0_hv_rna_s1"; }));
  EXPECT_THAT(
      LoadError(Replace(body, "[0, 0.1, 0.3]", "[0, 0.01]")),
      HasSubstr("automated_share: shares 0 and 0.01 automate the same 0 of route synthetic's "
                "13 virtual vehicles"));
  EXPECT_THAT(LoadError(Replace(body, "[0, 0.1, 0.3]", "[0, 1.2]")),
              HasSubstr("automated_share: share 1.2 outside 0..1"));
  EXPECT_THAT(LoadError(Replace(Replace(body, "partial: [1, 11]", "pen0: [1, 11]"), "[0, 0.1, 0.3]",
                                "[0]")),
              HasSubstr("automated_share: level name pen0 is also a traffic level's name"));
}

TEST(SweepMatrix, DemandShareAxisNeedsImportedCorridorsAndIsPartOfTheKey) {
  EXPECT_THAT(LoadError(Replace(kFull, "output_dir: runs/x",
                                "demand_automated_share: [0, 0.1]\noutput_dir: runs/x")),
              HasSubstr("demand_automated_share: route synthetic is a generated corridor"));
  const std::string game =
      std::string(ECOVIL_SOURCE_DIR) + "/tests/networks/game_corridor/game_corridor.yaml";
  const std::string body = "name: shares\nroutes: {game: " + game +
                           "}\ntraffic: {none: []}\nego_controllers: [hv]\nv2i_ranges_m: [0]\n"
                           "seeds: [1]\ndemand_automated_share: [0, 0.1]\noutput_dir: runs/x\n";
  EXPECT_THAT(LoadError(Replace(body, "[0, 0.1]", "[0, 1.5]")),
              HasSubstr("share 1.5 outside 0..1"));
  EXPECT_THAT(LoadError(Replace(body, "[0, 0.1]", "[0.1, 0.1]")),
              HasSubstr("share 0.1 listed twice"));
  const auto runs = ExpandMatrix(LoadSweepMatrix(WriteMatrix("shares", body)));
  ASSERT_EQ(runs.size(), 2u);
  EXPECT_EQ(runs[0].Id(), "game_none_hv_rna_s1_share0");
  // A hosted CAV share makes the range matter.
  EXPECT_EQ(runs[1].Id(), "game_none_hv_r0_s1_share0.1");
  EXPECT_EQ(runs[1].Key()[5], "0.1");
  EXPECT_THAT(runs[1].WorkerArgs("/tmp/x"),
              ::testing::Contains("network.demand_automated.share=0.1"));
  EXPECT_THAT(runs[1].WorkerArgs("/tmp/x"),
              ::testing::Contains("network.demand_automated.controller=cav"));
}

// ---- issue 20: the lanes axis ------------------------------------------------------------

TEST(SweepMatrix, LanesAxisSetsRoadLanesPerRunAndIsInTheIdAndKeyOnlyWhenPresent) {
  // Without the axis: ids, key and worker arguments as before (no lanes anywhere).
  const auto plain_m = LoadSweepMatrix(WriteMatrix("nolanes", kFull));
  EXPECT_TRUE(plain_m.lanes.empty());
  EXPECT_EQ(RunKeyColumns(plain_m),
            (std::vector<std::string>{"route", "traffic", "ego_controller", "v2i_range_m",
                                      "controller_variant", "demand_automated_share", "seed"}));
  const auto plain = ExpandMatrix(plain_m);
  ASSERT_EQ(plain.size(), 2u * (5 + 5 + 25 + 3 * 5 * 5));
  EXPECT_EQ(plain.front().Id(), "synthetic_none_hv_rna_s1");
  EXPECT_EQ(plain.front().Key().size(), 7u);
  for (const auto& r : plain) {
    EXPECT_FALSE(r.lanes.has_value()) << r.Id();
    EXPECT_THAT(r.Id(), ::testing::Not(HasSubstr("lanes"))) << r.Id();
    for (const auto& a : r.WorkerArgs("/tmp/x"))
      EXPECT_THAT(a, ::testing::Not(HasSubstr("road.lanes"))) << r.Id();
  }

  // With lanes: [1, 2]: twice the runs, each id and key with its lane count, --set road.lanes=N.
  const std::string body =
      Replace(kFull, "output_dir: runs/x", "lanes: [1, 2]\noutput_dir: runs/x");
  const auto m = LoadSweepMatrix(WriteMatrix("lanes", body));
  EXPECT_EQ(m.lanes, (std::vector<int>{1, 2}));
  const auto cols = RunKeyColumns(m);
  ASSERT_EQ(cols.size(), 8u);
  EXPECT_EQ(cols[6], "lanes");
  EXPECT_EQ(cols[7], "seed");
  const auto runs = ExpandMatrix(m);
  ASSERT_EQ(runs.size(), 2 * plain.size());
  std::set<std::vector<std::string>> keys;
  std::set<std::string> ids;
  int two = 0;
  for (const auto& r : runs) {
    ASSERT_TRUE(r.lanes.has_value()) << r.Id();
    const auto k = r.Key();
    ASSERT_EQ(k.size(), cols.size());
    EXPECT_EQ(k[6], std::to_string(*r.lanes));
    EXPECT_EQ(k[7], std::to_string(r.seed));
    EXPECT_TRUE(keys.insert(k).second) << r.Id();
    EXPECT_TRUE(ids.insert(r.Id()).second) << r.Id();
    EXPECT_THAT(r.Id(), ::testing::EndsWith("_lanes" + std::to_string(*r.lanes)));
    const auto a = r.WorkerArgs("/tmp/x");
    const auto set = std::find(a.begin(), a.end(), "road.lanes=" + std::to_string(*r.lanes));
    ASSERT_NE(set, a.end()) << r.Id();
    EXPECT_EQ(*(set - 1), "--set");
    two += *r.lanes == 2;
  }
  EXPECT_EQ(two, static_cast<int>(plain.size()));
  // Route-major, the lane count next: the first half of a route's runs on 1 lane.
  EXPECT_EQ(runs.front().Id(), "synthetic_none_hv_rna_s1_lanes1");
  EXPECT_EQ(runs[plain.size() / 2].Id(), "synthetic_none_hv_rna_s1_lanes2");
  // The override is one the scenario loader takes: the resolved road has two lanes.
  EXPECT_EQ(core::LoadScenario(m.routes[0].scenario_file, {"road.lanes=2"}).RoadLanes(), 2);
}

TEST(SweepMatrix, BadLanesAxesAreRefusedWithTheReason) {
  const auto with = [](const std::string& lanes) {
    return Replace(kFull, "output_dir: runs/x", "lanes: " + lanes + "\noutput_dir: runs/x");
  };
  EXPECT_THAT(LoadError(with("[1, 5]")), HasSubstr("lanes: 5 lanes outside 1..4"));
  EXPECT_THAT(LoadError(with("[0]")), HasSubstr("lanes: 0 lanes outside 1..4"));
  EXPECT_THAT(LoadError(with("[2, 2]")), HasSubstr("lanes: 2 lanes listed twice"));
  EXPECT_THAT(LoadError(with("[]")), HasSubstr("lanes: needs at least one lane count"));
  // An imported corridor's lanes come from its network.
  const std::string game =
      std::string(ECOVIL_SOURCE_DIR) + "/tests/networks/game_corridor/game_corridor.yaml";
  EXPECT_THAT(LoadError("name: l\nroutes: {game: " + game +
                        "}\ntraffic: {none: []}\nego_controllers: [hv]\nv2i_ranges_m: [0]\n"
                        "seeds: [1]\nlanes: [1, 2]\noutput_dir: runs/x\n"),
              HasSubstr("lanes: route game is an imported corridor (network: section): its lanes "
                        "come from the network"));
  // The run-count bound counts the axis: 30000 runs without it, 120000 with 4 lane counts.
  std::string seeds = "seeds: [";
  for (int i = 0; i < 500; ++i) seeds += std::to_string(i) + (i + 1 < 500 ? ", " : "]\n");
  EXPECT_NO_THROW((void)LoadSweepMatrix(
      WriteMatrix("many", Replace(with("[1]"), "seeds: [1, 2, 3, 4, 5]\n", seeds))));
  EXPECT_THAT(LoadError(Replace(with("[1, 2, 3, 4]"), "seeds: [1, 2, 3, 4, 5]\n", seeds)),
              HasSubstr("seeds: the matrix has up to 120000 runs"));
}

TEST(RunSweep, TheLanesAxisAddsALanesColumnToTheTablesAndOtherMatricesKeepTheirs) {
  const auto header = [](const std::string& file) {
    std::ifstream in(file);
    std::string line;
    std::getline(in, line);
    return line;
  };
  const std::string base =
      "name: fake\nroutes: {peachtree: peachtree.yaml}\ntraffic: {none: []}\n"
      "ego_controllers: [hv]\nv2i_ranges_m: [0]\nseeds: [1]\n";
  const auto plain =
      RunSweep(LoadSweepMatrix(WriteMatrix("fake_nolanes", base + "output_dir: runs/f\n")),
               FakeOptions("sweep_test_nolanes"));
  ASSERT_EQ(plain.runs.size(), 1u);
  EXPECT_THAT(header(plain.out_dir + "/runs.csv"), ::testing::EndsWith(",automated_share"));
  EXPECT_THAT(header(plain.out_dir + "/runs.csv"), ::testing::Not(HasSubstr("lanes")));

  const auto r = RunSweep(
      LoadSweepMatrix(WriteMatrix("fake_lanes", base + "lanes: [1, 2]\noutput_dir: runs/f\n")),
      FakeOptions("sweep_test_lanes"));
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[1].status, RunStatus::kOk);
  EXPECT_THAT(header(r.out_dir + "/runs.csv"), ::testing::EndsWith(",automated_share,lanes"));
  std::ifstream csv(r.out_dir + "/runs.csv");
  std::stringstream cs;
  cs << csv.rdbuf();
  EXPECT_THAT(cs.str(),
              HasSubstr("\npeachtree_none_hv_rna_s1_lanes2,peachtree,none,,hv,n/a,1,ok,0,"));
  EXPECT_THAT(cs.str(), ::testing::EndsWith(",2\n"));
  EXPECT_THAT(header(r.out_dir + "/vehicles.csv"), ::testing::EndsWith(",lanes"));
  std::ifstream sj(r.out_dir + "/sweep.json");
  std::stringstream ss;
  ss << sj.rdbuf();
  EXPECT_THAT(ss.str(), HasSubstr("\"lanes\",\n      \"seed\""));  // run_key
  EXPECT_THAT(ss.str(), HasSubstr("\"lanes\": [\n      1,\n      2\n    ]"));
}

TEST(RunSweep, ADirtyBuildsRevisionIncludesTheExecutablesHash) {
  const std::string dir = ecovil::testing::FreshTestDir("sweep_test_binary_revision");
  fs::create_directories(dir);
  std::ofstream(dir + "/a") << "one build";
  std::ofstream(dir + "/b") << "another build";
  const std::string a = BinaryRevision(dir + "/a"), b = BinaryRevision(dir + "/b");
  EXPECT_THAT(a, HasSubstr(core::BuildRevisionText()));
  if (core::BuildDirty()) {
    EXPECT_NE(a, b);  // the revision alone does not pin uncommitted code
    EXPECT_THAT(a, HasSubstr(" binary "));
  } else {
    EXPECT_EQ(a, core::BuildRevisionText());
    EXPECT_EQ(a, b);
  }
}

// Two routes, one run each (the fake worker's ok seed): only the route whose scenario changed
// reruns.
TEST(RunSweep, RerunsExactlyTheRunsWhoseScenarioChanged) {
  const std::string path = WriteMatrix("fingerprint", R"(name: fp
routes: {synthetic: synthetic.yaml, peachtree: peachtree.yaml}
traffic: {none: []}
ego_controllers: [hv]
v2i_ranges_m: [0]
seeds: [1]
output_dir: runs/fp
)");
  const auto m = LoadSweepMatrix(path);
  SweepOptions opt = FakeOptions("sweep_test_fingerprint");
  const auto first = RunSweep(m, opt);
  ASSERT_EQ(first.executed, 2);
  const std::string fp = first.runs[1].run_dir + "/sweep_fingerprint.json";
  EXPECT_THAT(Slurp(fp), HasSubstr("peachtree.yaml"));
  EXPECT_THAT(Slurp(fp), HasSubstr("\"revision\""));
  EXPECT_EQ(RunSweep(m, opt).skipped, 2);  // nothing changed

  // Edit peachtree's speed limit (17.8 -> 13.0), as a user would between two sweeps.
  const std::string scenario = (fs::path(path).parent_path() / "peachtree.yaml").string();
  const std::string text = Slurp(scenario);
  std::ofstream(scenario) << Replace(text, "speed_limit_mps: 17.8", "speed_limit_mps: 13.0");

  SweepOptions refuse = opt;
  refuse.refuse_changed = true;
  try {
    (void)RunSweep(m, refuse);
    ADD_FAILURE() << "a changed run was not refused";
  } catch (const ChangedRunsError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("peachtree_none_hv_rna_s1: file peachtree.yaml"));
    EXPECT_THAT(std::string(e.what()), ::testing::Not(HasSubstr("synthetic_none_hv_rna_s1")));
  }

  const auto again = RunSweep(m, opt);
  EXPECT_EQ(again.executed, 1);
  EXPECT_EQ(again.skipped, 1);
  EXPECT_EQ(again.rerun_changed, 1);
  EXPECT_TRUE(again.runs[0].skipped);      // synthetic: unchanged
  EXPECT_FALSE(again.runs[1].skipped);     // peachtree: rerun
  EXPECT_EQ(RunSweep(m, opt).skipped, 2);  // and recorded as up to date

  // A complete run without a fingerprint (an older sweep) is not trusted either; --force redoes
  // all.
  fs::remove(fp);
  EXPECT_EQ(RunSweep(m, opt).executed, 1);
  SweepOptions force = opt;
  force.force = true;
  EXPECT_EQ(RunSweep(m, force).executed, 2);
}

#endif  // !ECOVIL_SWEEP_E2E

// ---- end to end (built a second time as sweep_e2e_test, label sumo) -------------------------
#if ECOVIL_SWEEP_E2E

constexpr auto ReadText = &ecovil::testing::ReadText;

// runs.csv without the wall-time columns (and the paths after them): identity, status and results.
std::string WithoutTimings(const std::string& csv) {
  std::stringstream in(csv);
  std::string line, out;
  while (std::getline(in, line)) {
    std::size_t pos = 0;
    for (int field = 0; field < 18 && pos != std::string::npos; ++field)
      pos = line.find(',', pos + 1);
    out += line.substr(0, pos) + "\n";
  }
  return out;
}

int Lines(const std::string& text) {
  return static_cast<int>(std::count(text.begin(), text.end(), '\n'));
}

int RunSweepExe(const std::string& out, const std::string& log) {
  const std::string cmd = std::string("'") + ECOVIL_EXE + "' sweep '" + kScenarios +
                          "/matrix-smoke.yaml' --jobs 2 --out '" + out + "' > '" + log + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(SweepEndToEnd, RunsTheSmokeMatrixInParallelAndSkipsCompletedRunsOnRestart) {
  const fs::path out = ecovil::testing::TestScratchPath("sweep_test_e2e");
  fs::remove_all(out);
  const std::string log1 =
      (fs::path(ecovil::testing::TestScratchPath("sweep_test_e2e_1").string() + ".log")).string();
  const int rc1 = RunSweepExe(out.string(), log1);
  EXPECT_EQ(rc1, 0) << ReadText(log1);
  const std::string runs_csv = ReadText(out / "runs.csv");
  ASSERT_FALSE(runs_csv.empty()) << ReadText(log1);
  EXPECT_EQ(Lines(runs_csv), 1 + 6);  // header + 2 HV (range n/a) + 4 CAV
  EXPECT_THAT(runs_csv, HasSubstr("peachtree_none_hv_rna_s2"));
  EXPECT_THAT(runs_csv, HasSubstr("peachtree_none_cav_r300_s1"));
  EXPECT_EQ(Lines(ReadText(out / "vehicles.csv")), 1 + 6 * 14);
  EXPECT_TRUE(fs::exists(out / "sweep.json"));
  EXPECT_TRUE(fs::exists(out / "report" / "report.md")) << ReadText(out / "report.log");
  EXPECT_THAT(ReadText(out / "report" / "report.md"), HasSubstr("simulated"));
  EXPECT_TRUE(fs::exists(out / "runs" / "peachtree_none_cav_r300_s1" / "worker.log"));
  EXPECT_TRUE(
      fs::exists(out / "runs" / "peachtree_none_cav_r300_s1" / "timespace.png"));  // plot seed 1
  EXPECT_FALSE(fs::exists(out / "runs" / "peachtree_none_cav_r300_s2" / "timespace.png"));

  // A run killed midway (no summary.json) is redone; completed ones are skipped.
  const fs::path redo = out / "runs" / "peachtree_none_hv_rna_s1";
  const std::string before = ReadText(redo / "summary.json");
  fs::remove(redo / "summary.json");
  const auto stamp =
      fs::last_write_time(out / "runs" / "peachtree_none_cav_r0_s2" / "summary.json");
  const std::string log2 =
      (fs::path(ecovil::testing::TestScratchPath("sweep_test_e2e_2").string() + ".log")).string();
  EXPECT_EQ(RunSweepExe(out.string(), log2), 0) << ReadText(log2);
  const std::string second = ReadText(log2);
  EXPECT_THAT(second, HasSubstr("6 runs (5 already complete)"));
  EXPECT_THAT(second, HasSubstr("1 executed, 5 skipped"));
  EXPECT_EQ(fs::last_write_time(out / "runs" / "peachtree_none_cav_r0_s2" / "summary.json"), stamp);
  EXPECT_EQ(ReadText(redo / "summary.json"), before);  // redone, and reproducible
  EXPECT_EQ(WithoutTimings(ReadText(out / "runs.csv")), WithoutTimings(runs_csv));
}

// `ecovil sweep <matrix> <args>` with its output in `log`; the exit code.
int SweepExe(const std::string& matrix, const std::string& args, const std::string& log) {
  const std::string cmd =
      std::string("'") + ECOVIL_EXE + "' sweep '" + matrix + "' " + args + " > '" + log + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// Issue 24 item 1: matrix-smoke's route twice (the second a copy to edit), HV ego, one seed: after
// the copy's speed limit changes 17.8 -> 13.0, the rerun redoes exactly its run.
TEST(SweepEndToEnd, ARerunAfterAScenarioEditRedoesExactlyTheChangedRuns) {
  const std::string dir = ecovil::testing::FreshTestDir("sweep_test_e2e_changed");
  fs::create_directories(dir);
  fs::copy_file(kScenarios + "/peachtree.yaml", dir + "/peachtree.yaml");
  fs::copy_file(kScenarios + "/peachtree.yaml", dir + "/peachtree-b.yaml");
  const std::string matrix = dir + "/matrix.yaml";
  std::ofstream(matrix)
      << "name: matrix-smoke-two\nroutes: {peachtree: peachtree.yaml, peachtree-b: "
         "peachtree-b.yaml}\ntraffic: {none: []}\nego_controllers: [hv]\n"
         "v2i_ranges_m: [0]\nseeds: [1]\noutput_dir: out\n";
  const std::string out = dir + "/out";
  const std::string args = "--jobs 2 --no-report --out '" + out + "'";
  ASSERT_EQ(SweepExe(matrix, args, dir + "/1.log"), 0) << ReadText(dir + "/1.log");
  const fs::path a = fs::path(out) / "runs" / "peachtree_none_hv_rna_s1" / "summary.json";
  const fs::path b = fs::path(out) / "runs" / "peachtree-b_none_hv_rna_s1" / "summary.json";
  const auto a_stamp = fs::last_write_time(a);
  const std::string b_before = ReadText(b);

  const std::string text = ReadText(dir + "/peachtree-b.yaml");
  const auto at = text.find("speed_limit_mps: 17.8");
  ASSERT_NE(at, std::string::npos);
  std::ofstream(dir + "/peachtree-b.yaml")
      << text.substr(0, at) + "speed_limit_mps: 13.0" + text.substr(at + 21);

  EXPECT_EQ(SweepExe(matrix, args + " --refuse-changed", dir + "/2.log"), 2);
  EXPECT_THAT(ReadText(dir + "/2.log"),
              HasSubstr("peachtree-b_none_hv_rna_s1: file peachtree-b.yaml"));
  EXPECT_EQ(ReadText(b), b_before);  // refused: nothing ran

  ASSERT_EQ(SweepExe(matrix, args, dir + "/3.log"), 0) << ReadText(dir + "/3.log");
  const std::string third = ReadText(dir + "/3.log");
  EXPECT_THAT(third,
              HasSubstr("2 runs (1 already complete, 1 complete but changed since they ran"));
  EXPECT_THAT(third, HasSubstr("1 executed, 1 skipped, 1 rerun as changed"));
  EXPECT_EQ(fs::last_write_time(a), a_stamp);  // unchanged route: not rerun
  EXPECT_NE(ReadText(b), b_before);            // the edited route ran under 13.0 m/s
  EXPECT_THAT(ReadText(fs::path(out) / "runs" / "peachtree-b_none_hv_rna_s1" / "config.json"),
              HasSubstr("13"));
}

// Issue 19 (the demand bullet): a share axis on SUMO's game corridor, 2 shares x 2 seeds; runs.csv
// carries the network columns and the report compares share 0.1 with share 0 over both seeds.
TEST(SweepEndToEnd, DemandShareAxisOnAnImportedCorridorReportsNetworkWideAgainstShareZero) {
  const std::string dir = ecovil::testing::FreshTestDir("sweep_test_e2e_shares");
  fs::create_directories(dir);
  const std::string matrix = dir + "/matrix.yaml";
  std::ofstream(matrix)
      << "name: shares\nroutes: {game: " << ECOVIL_SOURCE_DIR
      << "/tests/networks/game_corridor/game_corridor.yaml}\ntraffic: {none: []}\n"
         "ego_controllers: [hv]\nv2i_ranges_m: [0]\nseeds: [1, 2]\n"
         "demand_automated_share: [0, 0.1]\noutput_dir: out\n";
  const std::string out = dir + "/out";
  ASSERT_EQ(SweepExe(matrix, "--jobs 2 --out '" + out + "'", dir + "/1.log"), 0)
      << ReadText(dir + "/1.log");
  const std::string runs = ReadText(fs::path(out) / "runs.csv");
  EXPECT_EQ(Lines(runs), 1 + 4);
  EXPECT_THAT(runs, HasSubstr("network_fuel_sumo_g_per_vehicle"));
  EXPECT_THAT(runs, HasSubstr("game_none_hv_r0_s2_share0.1"));
  EXPECT_THAT(runs, HasSubstr("game_none_hv_rna_s1_share0"));
  const std::string md = ReadText(fs::path(out) / "report" / "report.md");
  EXPECT_THAT(md, HasSubstr("## Network-wide (imported corridors)"))
      << ReadText(fs::path(out) / "report.log");
  const std::string table = ReadText(fs::path(out) / "report" / "network_imported.csv");
  EXPECT_THAT(table,
              HasSubstr("game,none,hv,0,,0.1,2,"));  // share 0.1 paired with share 0 over 2 seeds
}

TEST(SweepEndToEnd, APenetrationLevelRunsItsEvenlySpacedIdsInCompactOutputs) {
  const std::string dir = ecovil::testing::FreshTestDir("sweep_test_e2e_penetration");
  fs::create_directories(dir);
  const std::string matrix = dir + "/matrix.yaml";
  std::ofstream(matrix) << "name: pen\nroutes: {synthetic: " << kScenarios
                        << "/synthetic.yaml}\ntraffic: {none: []}\nautomated_share: [0.3]\n"
                           "ego_controllers: [hv]\nv2i_ranges_m: [300]\nseeds: [1, 2]\n"
                           "plot_seeds: [1]\noutput_dir: out\n";
  const std::string out = dir + "/out";
  ASSERT_EQ(SweepExe(matrix, "--jobs 2 --out '" + out + "'", dir + "/1.log"), 0)
      << ReadText(dir + "/1.log");
  const std::string runs = ReadText(fs::path(out) / "runs.csv");
  EXPECT_EQ(Lines(runs), 1 + 4);
  // The level's ids are what the worker ran (config.json), and runs.csv carries the share.
  const fs::path pen = fs::path(out) / "runs" / "synthetic_pen0.3_hv_r300_s2";
  EXPECT_THAT(ReadText(pen / "config.json"),
              HasSubstr("\"--automated-ids\",\n    \"2\",\n    \"5\","));
  EXPECT_THAT(runs, HasSubstr("synthetic_pen0.3_hv_r300_s2,synthetic,pen0.3,2 5 9 12,"));
  EXPECT_THAT(runs.substr(0, runs.find('\n')), ::testing::EndsWith(",automated_share"));
  EXPECT_THAT(runs, HasSubstr(",0.3\n"));
  // Compact outputs: the non-plot run has gzipped FCD only, the plot run trajectories and plans.
  EXPECT_TRUE(fs::exists(pen / "fcd.xml.gz"));
  EXPECT_FALSE(fs::exists(pen / "trajectories.csv"));
  EXPECT_FALSE(fs::exists(pen / "plans.csv"));
  const fs::path plot = fs::path(out) / "runs" / "synthetic_pen0.3_hv_r300_s1";
  EXPECT_TRUE(fs::exists(plot / "trajectories.csv"));
  EXPECT_FALSE(fs::exists(plot / "fcd.xml") || fs::exists(plot / "fcd.xml.gz"));
  // The report tabulates the HV ego by penetration.
  const std::string table = ReadText(fs::path(out) / "report" / "study_table.csv");
  EXPECT_THAT(table, HasSubstr("synthetic,hv,pen0.3,0.3000,300,,,2,"))
      << ReadText(fs::path(out) / "report.log");
}

// Pids of live processes whose command line holds both `a` and `b`.
std::vector<pid_t> ProcessesWith(const std::string& a, const std::string& b) {
  std::vector<pid_t> out;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream in(e.path() / "cmdline", std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string cmd = ss.str();
    if (cmd.find(a) != std::string::npos && cmd.find(b) != std::string::npos) {
      std::ifstream stat(e.path() / "stat");
      std::string text;
      std::getline(stat, text);
      const auto close = text.rfind(')');
      if (close != std::string::npos && close + 2 < text.size() && text[close + 2] != 'Z')
        out.push_back(static_cast<pid_t>(std::stol(name)));
    }
  }
  return out;
}

// Issue 24 item 17: kill -9 of a sweep while a worker draws its plots, and while report.py runs:
// neither script outlives it.
TEST(SweepEndToEnd, AfterKillMinus9OfTheSweepItsPlotScriptsAndReportDie) {
  const std::string dir = ecovil::testing::FreshTestDir("sweep_test_e2e_kill9");
  fs::create_directories(dir);
  const std::string matrix = dir + "/matrix.yaml";
  std::ofstream(matrix)
      << "name: kill9\nroutes: {peachtree: " << kScenarios
      << "/peachtree.yaml}\ntraffic: {none: []}\nego_controllers: [hv]\n"
         "v2i_ranges_m: [0]\nseeds: [1, 2, 3]\nplot_seeds: [1, 2, 3]\noutput_dir: out\n";
  for (const std::string script : {"plot_", "report.py"}) {
    const std::string out = dir + "/out-" + (script == "report.py" ? "report" : "plot");
    const std::string log = out + ".log";
    const pid_t sweep = ::fork();
    if (sweep == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      ::dup2(fd, STDOUT_FILENO);
      ::dup2(fd, STDERR_FILENO);
      ::execl(ECOVIL_EXE, ECOVIL_EXE, "sweep", matrix.c_str(), "--out", out.c_str(), "--jobs", "1",
              static_cast<char*>(nullptr));
      ::_exit(127);
    }
    std::vector<pid_t> found;
    for (int i = 0; i < 1200 && found.empty(); ++i) {  // up to 60 s
      found = ProcessesWith(script, out);
      if (found.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    ASSERT_FALSE(found.empty()) << script << " never ran: " << ReadText(log);
    ::kill(sweep, SIGKILL);
    ::waitpid(sweep, nullptr, 0);
    // A script that outlived the sweep finishes its work: wait for it (up to 30 s), then its output
    // tells whether it was killed with the sweep (no output) or kept running (output written).
    std::vector<pid_t> left = found;
    for (int i = 0; i < 1200 && !left.empty(); ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
      left = ProcessesWith(script, out);
    }
    for (pid_t p : left) ::kill(p, SIGKILL);
    std::vector<std::string> written;
    for (const auto& e : fs::recursive_directory_iterator(out)) {
      const std::string f = e.path().filename().string();
      // report phase: the runs' own plots are done before report.py starts
      if (script == "report.py" ? f == "report.md"
                                : (f == "timespace.png" || f == "run_panels.png"))
        written.push_back(e.path().string());
    }
    EXPECT_TRUE(written.empty()) << script << " kept running after kill -9 of the sweep and wrote "
                                 << written.front();
    // and nothing else of the sweep either (workers)
    for (int i = 0; i < 200 && !ProcessesWith("--out", out).empty(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(25));
    EXPECT_TRUE(ProcessesWith("--out", out).empty());
    for (pid_t p : ProcessesWith("--out", out)) ::kill(p, SIGKILL);
  }
}

#endif  // ECOVIL_SWEEP_E2E

}  // namespace
}  // namespace ecovil::experiment
