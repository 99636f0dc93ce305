// Issue 24 items 10, 15, 16 end to end: `ecovil serve` on a filling disk (RLIMIT_FSIZE, SIGXFSZ
// ignored: writes fail with EFBIG as with ENOSPC) stops recording at a whole-tick prefix, says so
// in the status line and in its final error naming session.vilrec, and `ecovil replay` replays
// that prefix; replay refuses the session's own folder, a live session.json and a differing
// scenario.yaml; a lost output record, a lost tick group and a damaged header are errors naming
// the file and the line, exit code 2. One short session without a car (DDS domain 215).

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "ecovil_exe.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;
using ecovil::testing::Ecovil;
using ecovil::testing::Read;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kScenarios = std::string(ECOVIL_SOURCE_DIR) + "/scenarios";
constexpr unsigned kTimeout_s = 120;

class VilFaultsCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(ecovil::testing::FreshTestDir("vil_faults_cli"));
    fs::create_directories(*dir_);
    setenv("CYCLONEDDS_URI",
           ("file://" + std::string(ECOVIL_SOURCE_DIR) + "/tests/bridge/loopback.xml").c_str(), 1);
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Serve(const std::string& out, double duration_s, rlim_t limit,
                           ecovil::testing::Outcome* o) {
    *o = Ecovil({"serve", kScenarios + "/vil-short.yaml", "--domain", "215", "--duration-s",
                 std::to_string(duration_s), "--out", out, "--defer-run-outputs", "--no-plot"},
                out + ".log", limit, kTimeout_s);
    return out + "/session.vilrec";
  }
  static std::string* dir_;
};
std::string* VilFaultsCli::dir_ = nullptr;

TEST_F(VilFaultsCli, AFullDiskStopsTheRecordingAtAReplayablePrefixAndSaysSo) {
  const std::string& dir = *dir_;
  // About 2.5 kB of header and 130 B per tick; the network files stay under 6 kB.
  ecovil::testing::Outcome serve;
  const std::string rec = Serve(dir + "/full", 8.0, 6000, &serve);
  ASSERT_EQ(serve.signal, 0) << serve.output;
  EXPECT_EQ(serve.exit_code, 1) << serve.output;
  EXPECT_THAT(serve.output, HasSubstr("RECORDING STOPPED: " + rec + ": write: File too large"));
  EXPECT_THAT(serve.output, HasSubstr("RECORDING STOPPED (disk full?)"));  // the status line
  EXPECT_THAT(serve.output,
              HasSubstr("ecovil serve: error: " + rec + ": write (recording stopped after "));
  const std::string text = Read(rec);
  ASSERT_GT(text.size(), 2000u);
  EXPECT_LE(text.size(), 6000u);
  EXPECT_EQ(text.back(), '\n');  // whole lines, whole ticks
  EXPECT_THAT(text, Not(HasSubstr("\nZ ")));

  const auto replay = Ecovil({"replay", rec, "--out", dir + "/full_replay", "--no-plot"},
                             dir + "/r.log", 0, kTimeout_s);
  EXPECT_EQ(replay.exit_code, 0) << replay.output;
  EXPECT_THAT(replay.output, HasSubstr(" compared, 0 mismatching; recording cut short"));
  EXPECT_THAT(replay.output, Not(HasSubstr("bytes of incomplete tail")));
}

TEST_F(VilFaultsCli, ReplayNeverWritesIntoALiveSessionOrOverADifferentScenario) {
  const std::string& dir = *dir_;
  ecovil::testing::Outcome serve;
  const std::string rec = Serve(dir + "/live", 2.0, 0, &serve);
  ASSERT_EQ(serve.exit_code, 0) << serve.output;
  const std::string session_json = Read(dir + "/live/session.json");
  ASSERT_FALSE(session_json.empty());

  const auto own =
      Ecovil({"replay", rec, "--out", dir + "/live", "--no-plot"}, dir + "/o.log", 0, kTimeout_s);
  EXPECT_EQ(own.exit_code, 2) << own.output;
  EXPECT_THAT(own.output, HasSubstr("recording's own folder"));
  EXPECT_EQ(Read(dir + "/live/session.json"), session_json);

  // Another live session's folder (a session.json no replay writes).
  fs::create_directories(dir + "/other");
  fs::copy_file(dir + "/live/session.json", dir + "/other/session.json");
  const auto other =
      Ecovil({"replay", rec, "--out", dir + "/other", "--no-plot"}, dir + "/o2.log", 0, kTimeout_s);
  EXPECT_EQ(other.exit_code, 2) << other.output;
  EXPECT_THAT(other.output, HasSubstr("session.json"));
  EXPECT_EQ(Read(dir + "/other/session.json"), session_json);

  // A folder holding another scenario.yaml: never overwritten.
  fs::create_directories(dir + "/differs");
  std::ofstream(dir + "/differs/scenario.yaml") << "name: mine\n";
  const auto differs = Ecovil({"replay", rec, "--out", dir + "/differs", "--no-plot"},
                              dir + "/o3.log", 0, kTimeout_s);
  EXPECT_EQ(differs.exit_code, 2) << differs.output;
  EXPECT_THAT(differs.output, HasSubstr(dir + "/differs/scenario.yaml: exists and differs"));
  EXPECT_EQ(Read(dir + "/differs/scenario.yaml"), "name: mine\n");

  // Into a fresh folder, twice (the second time its own scenario.yaml is the same): fine.
  for (int i = 0; i < 2; ++i) {
    const auto ok = Ecovil({"replay", rec, "--out", dir + "/fresh", "--no-plot"}, dir + "/o4.log",
                           0, kTimeout_s);
    EXPECT_EQ(ok.exit_code, 0) << ok.output;
    EXPECT_THAT(ok.output, HasSubstr("0 mismatching; recording complete"));
  }
}

TEST_F(VilFaultsCli, ALostRecordOrADamagedHeaderIsAnErrorAtALine) {
  const std::string& dir = *dir_;
  ecovil::testing::Outcome serve;
  const std::string rec = Serve(dir + "/dmg", 2.0, 0, &serve);
  ASSERT_EQ(serve.exit_code, 0) << serve.output;
  const std::string full = Read(rec);
  const auto erase_line = [](std::string text, std::size_t at) {
    return text.erase(at, text.find('\n', at) + 1 - at);
  };
  const auto line_of = [](const std::string& text, std::size_t at) {
    return std::to_string(1 + std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  };
  const std::size_t o7 = full.find("\nO 7 ") + 1;
  const std::size_t t7 = full.find("\nT 7 ") + 1, t8 = full.find("\nT 8 ") + 1;
  const std::size_t h = full.find("\nH ") + 1;
  ASSERT_NE(o7, 0u);
  ASSERT_NE(t8, 0u);
  const std::string no_o7 = erase_line(full, o7);
  const std::string no_t7 = full.substr(0, t7) + full.substr(t8);
  const std::string bad_header =
      full.substr(0, h) + "H {\"scenario_yaml\": 3}\n" + full.substr(full.find('\n', h) + 1);
  const std::string broken_header =
      full.substr(0, h + 10) + "\n" + full.substr(full.find('\n', h) + 1);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {no_o7, "line " + line_of(no_o7, o7) + ": tick 7 has no output record (O)"},
      {no_t7, "line " + line_of(no_t7, t7) + ": tick 8 where tick 7 was expected"},
      {bad_header, "line 2: header: scenario_yaml: not a string"},
      {broken_header, "line 2: the header (H) is not valid JSON"},
  };
  int i = 0;
  for (const auto& [text, why] : cases) {
    const std::string path = dir + "/damaged" + std::to_string(i++) + ".vilrec";
    std::ofstream(path, std::ios::binary) << text;
    const auto o =
        Ecovil({"replay", path, "--out", dir + "/dmg_replay" + std::to_string(i), "--no-plot"},
               dir + "/d.log", 0, kTimeout_s);
    EXPECT_EQ(o.exit_code, 2) << why << "\n" << o.output;
    EXPECT_THAT(o.output, HasSubstr(path + ": " + why));
    EXPECT_THAT(o.output, Not(HasSubstr("complete"))) << why;
  }
}

}  // namespace
