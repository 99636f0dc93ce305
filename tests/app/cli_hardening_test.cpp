// Issue 10 from the command line, as a user or a reviewer would try it: shell metacharacters in
// --out, a full disk (RLIMIT_FSIZE), non-finite / out-of-range CLI values, zero-step sessions and
// damaged recordings. Runs the real `ecovil` executable.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "ecovil_exe.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;
using ecovil::testing::Ecovil;
using ecovil::testing::Read;
using ::testing::HasSubstr;

const std::string kScenarios = std::string(ECOVIL_SOURCE_DIR) + "/scenarios";

// Peachtree cut to `duration_s`, with the given outputs.
std::string ShortScenario(const std::string& dir, double duration_s, bool fcd, bool trajectories) {
  std::string text = Read(kScenarios + "/peachtree.yaml");
  text.replace(text.find("max_duration_s: 600\n"), 20, "max_duration_s: " + std::to_string(duration_s) + "\n");
  const auto out = text.find("\noutput:");
  text = text.substr(0, out) + "\noutput:\n  dir: " + dir + "/default\n  fcd: " + (fcd ? "true" : "false") +
         "\n  tripinfo: false\n  trajectories: " + (trajectories ? "true" : "false") + "\n  plot: false\n";
  const std::string path = dir + "/short.yaml";
  std::ofstream(path) << text;
  return path;
}

TEST(CliHardening, NetOutWithShellMetacharactersRunsNoShell) {
  const std::string scratch = ecovil::testing::FreshTestDir("cli_net_inject");
  fs::create_directories(scratch);
  const std::string out = scratch + "/x'; touch " + scratch + "/PWNED; '";
  const auto o = Ecovil({"net", kScenarios + "/peachtree.yaml", "--out", out}, scratch + "/log.txt");
  EXPECT_EQ(o.exit_code, 0) << o.output;
  EXPECT_TRUE(fs::exists(out + "/corridor.net.xml"));
  EXPECT_FALSE(fs::exists(scratch + "/PWNED"));
}

TEST(CliHardening, AFullDiskFailsTheRunNamingThePathAndLeavesNoSummary) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_full_disk");
  fs::create_directories(dir);
  // trajectories.csv (ours) outgrows the limit: about 1 MB for 60 s; the network files are < 10 kB.
  const std::string sc = ShortScenario(dir, 60.0, false, true);
  const auto o = Ecovil({"run", sc, "--out", dir + "/run", "--no-plot"}, dir + "/log.txt", 128 * 1024);
  EXPECT_EQ(o.signal, 0);
  EXPECT_NE(o.exit_code, 0) << o.output;
  EXPECT_THAT(o.output, HasSubstr(dir + "/run/trajectories.csv"));
  EXPECT_THAT(o.output, HasSubstr("File too large"));
  EXPECT_THAT(o.output, ::testing::Not(HasSubstr("-> OK")));
  EXPECT_FALSE(fs::exists(dir + "/run/summary.json"));
  EXPECT_FALSE(fs::exists(dir + "/run/trajectories.csv"));

  // SUMO's own fcd.xml cut short by the limit: the run fails too, naming the file.
  const std::string sc2 = ShortScenario(dir, 60.0, true, false);
  const auto o2 = Ecovil({"run", sc2, "--out", dir + "/run2", "--no-plot"}, dir + "/log2.txt", 128 * 1024);
  EXPECT_NE(o2.exit_code, 0) << o2.output;
  EXPECT_THAT(o2.output, HasSubstr("fcd.xml"));
  EXPECT_FALSE(fs::exists(dir + "/run2/summary.json"));

  // The same run without the limit succeeds (the limit, not the scenario, made it fail).
  const auto ok = Ecovil({"run", sc, "--out", dir + "/run3", "--no-plot"}, dir + "/log3.txt");
  EXPECT_EQ(ok.exit_code, 3) << ok.output;  // 60 s: the ego does not reach the window end
  EXPECT_TRUE(fs::exists(dir + "/run3/summary.json"));
}

TEST(CliHardening, OutOfRangeAndNonFiniteCommandLineValuesAreErrors) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_values");
  fs::create_directories(dir);
  const std::string sc = kScenarios + "/peachtree.yaml";
  const std::string out = dir + "/run";
  const auto seed = Ecovil({"run", sc, "--out", out, "--seed", "4294967296"}, dir + "/1.txt");
  EXPECT_NE(seed.exit_code, 0);
  EXPECT_THAT(seed.output, HasSubstr("--seed"));
  const auto seed31 = Ecovil({"run", sc, "--out", out, "--seed", "2147483648"}, dir + "/2.txt");
  EXPECT_NE(seed31.exit_code, 0);
  const auto nan = Ecovil({"run", sc, "--out", out, "--v2i-range", "nan"}, dir + "/3.txt");
  EXPECT_EQ(nan.exit_code, 2);
  EXPECT_THAT(nan.output, HasSubstr("--v2i-range"));
  const auto both = Ecovil({"run", sc, "--out", out, "--automated-ids", "1", "--no-automated"}, dir + "/4.txt");
  EXPECT_NE(both.exit_code, 0);
  EXPECT_THAT(both.output, HasSubstr("excludes"));
  const auto serve = Ecovil({"serve", sc, "--out", out, "--duration-s", "nan"}, dir + "/5.txt");
  EXPECT_EQ(serve.exit_code, 2);
  EXPECT_THAT(serve.output, HasSubstr("--duration-s"));
  EXPECT_FALSE(fs::exists(out + "/summary.json"));  // nothing ran
}

TEST(CliHardening, ZeroTickSessionsAndHeaderOnlyReplaysDoNotCrashAndDamageIsAnError) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_zero_steps");
  fs::create_directories(dir);
  setenv("CYCLONEDDS_URI", ("file://" + std::string(ECOVIL_SOURCE_DIR) + "/tests/bridge/loopback.xml").c_str(), 1);
  // 0.04 s at 10 Hz is no tick at all. Domain 214 is this test's own (it shared 211 with
  // VilSecurity, which counts the refused strangers in its domain).
  const auto serve =
      Ecovil({"serve", kScenarios + "/vil-short.yaml", "--domain", "214", "--duration-s", "0.04",
              "--out", dir + "/live", "--no-plot", "--quiet"},
             dir + "/serve.txt");
  ASSERT_EQ(serve.signal, 0) << serve.output;
  EXPECT_EQ(serve.exit_code, 0) << serve.output;
  EXPECT_TRUE(fs::exists(dir + "/live/summary.json"));
  const std::string rec = Read(dir + "/live/session.vilrec");
  ASSERT_THAT(rec, HasSubstr("\nZ "));

  // Header only (magic + H): replays zero ticks, writes its outputs.
  const std::size_t h_end = rec.find('\n', rec.find('\n') + 1) + 1;
  std::ofstream(dir + "/header.vilrec", std::ios::binary) << rec.substr(0, h_end);
  const auto replay = Ecovil({"replay", dir + "/header.vilrec", "--out", dir + "/replay", "--no-plot"},
                             dir + "/replay.txt");
  ASSERT_EQ(replay.signal, 0) << replay.output;
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_THAT(replay.output, HasSubstr("0 ticks replayed"));
  EXPECT_TRUE(fs::exists(dir + "/replay/summary.json"));

  // A garbage line before the end record: an error naming the line, not "cut short", exit 0.
  std::ofstream(dir + "/garbage.vilrec", std::ios::binary) << rec.substr(0, h_end) << "garbage\n"
                                                           << rec.substr(h_end);
  const auto bad = Ecovil({"replay", dir + "/garbage.vilrec", "--out", dir + "/replay2", "--no-plot"},
                          dir + "/replay2.txt");
  EXPECT_EQ(bad.exit_code, 2) << bad.output;  // damaged input is bad input
  EXPECT_THAT(bad.output, HasSubstr("line 3: unexpected record"));
  EXPECT_THAT(bad.output, ::testing::Not(HasSubstr("cut short")));
}

}  // namespace
