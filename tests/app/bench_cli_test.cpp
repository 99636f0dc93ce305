// `ecovil bench` from the command line (issue 24, item 9): each invocation in a directory of its
// own (two benches of one scenario used to share /tmp/ecovil-bench-<name>), removed at the end;
// --v2i-range nan refused by the overrides function every run command shares; `ecovil run` lists
// the outputs it wrote.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/process.h"
#include "ecovil_exe.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

using ecovil::testing::Outcome;
using ecovil::testing::Read;

// ecovil with TMPDIR set for the child (ecovil_exe.h's Ecovil runs the executable directly).
Outcome Ecovil(const std::vector<std::string>& args, const std::string& log,
               const std::string& tmpdir) {
  std::vector<std::string> argv{"/usr/bin/env", "TMPDIR=" + tmpdir, ECOVIL_EXE};
  argv.insert(argv.end(), args.begin(), args.end());
  ecovil::core::ProcessOptions po;
  po.log_path = log;
  Outcome o;
  o.exit_code = ecovil::core::RunProcess(argv, po).exit_code;
  o.output = Read(log);
  return o;
}

// The synthetic scenario under a name of this test process, cut to 30 s (a bench of seconds).
std::string ShortScenario(const std::string& dir, std::string* name) {
  *name = "bench_dir_" + std::to_string(static_cast<long>(::getpid()));
  std::string text = Read(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml");
  const auto n = text.find("name: synthetic");
  text.replace(n, std::string("name: synthetic").size(), "name: " + *name);
  const auto d = text.find("max_duration_s: 600");
  text.replace(d, std::string("max_duration_s: 600").size(), "max_duration_s: 30");
  const std::string path = dir + "/scenario.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(BenchCli, RunsInADirectoryOfItsOwnAndRemovesIt) {
  const std::string dir = ecovil::testing::FreshTestDir("bench_cli");
  const std::string tmp = dir + "/tmp";
  fs::create_directories(tmp);
  std::string name;
  const std::string sc = ShortScenario(dir, &name);
  // The old fixed directory, taken by a file: a bench that still used it could not start SUMO.
  const std::string fixed = "/tmp/ecovil-bench-" + name;
  std::ofstream(fixed) << "another bench's\n";
  const auto r = Ecovil({"bench", sc, "--repeats", "1"}, dir + "/log.txt", tmp);
  fs::remove(fixed);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_THAT(r.output, HasSubstr("real-time factor"));
  EXPECT_TRUE(fs::is_empty(tmp)) << "the bench's own directory is removed at the end";
}

TEST(BenchCli, RefusesANanV2iRangeBeforeRunning) {
  const std::string dir = ecovil::testing::FreshTestDir("bench_cli_nan");
  fs::create_directories(dir + "/tmp");
  std::string name;
  const std::string sc = ShortScenario(dir, &name);
  const auto r = Ecovil({"bench", sc, "--v2i-range", "nan"}, dir + "/log.txt", dir + "/tmp");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  // Refused at parse (Finite()) or by the overrides function (core/run_overrides.h), naming it.
  EXPECT_THAT(r.output, HasSubstr("--v2i-range: nan is not a"));
  EXPECT_THAT(r.output, ::testing::Not(HasSubstr("real-time factor")));
}

}  // namespace

namespace {

// `ecovil run` lists the files it wrote, not a fixed list: with --no-plot and no FCD neither the
// plots nor fcd.xml are named.
TEST(RunCli, ListsTheOutputsItWroteOnly) {
  const std::string dir = ecovil::testing::FreshTestDir("run_cli_outputs");
  fs::create_directories(dir + "/tmp");
  std::string name;
  const std::string sc = ShortScenario(dir, &name);
  const auto r =
      Ecovil({"run", sc, "--out", dir + "/run", "--no-plot", "--set", "output.fcd=false"},
             dir + "/log.txt", dir + "/tmp");
  // The short scenario ends before the window does (integrity exit 3): a complete run either way.
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.output;
  const auto at = r.output.find("outputs in ");
  ASSERT_NE(at, std::string::npos) << r.output;
  const std::string line = r.output.substr(at, r.output.find('\n', at) - at);
  EXPECT_THAT(line, HasSubstr("summary.json"));
  EXPECT_THAT(line, HasSubstr("trajectories.csv"));
  EXPECT_THAT(line, ::testing::Not(HasSubstr("timespace.png")));
  EXPECT_THAT(line, ::testing::Not(HasSubstr("run_panels")));
  EXPECT_THAT(line, ::testing::Not(HasSubstr("fcd.xml")));
}

}  // namespace
