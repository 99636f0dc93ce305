// `ecovil replay --export csv` (issue 23): a short `ecovil serve` of scenarios/vil-short.yaml with
// the stand-in car over loopback DDS (domain 217) records a session; the export writes one
// ego_samples.csv row per recorded sample and one ticks.csv row per recorded tick, with the
// documented columns and the recorded values.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "test_dirs.h"
#include "testing/process.h"
#include "vil/recording.h"
#include "vil/vil_test_util.h"

namespace ecovil::vil {
namespace {

using ::testing::HasSubstr;

const std::string kShortScenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml";
constexpr const char* kDomain = "217";

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) out.push_back(line);
  return out;
}

std::vector<std::string> Fields(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string f; std::getline(in, f, ',');) out.push_back(f);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

TEST(ReplayExport, WritesARowPerRecordedSampleAndTickWithTheDocumentedColumns) {
  setenv("CYCLONEDDS_URI",
         ("file://" + std::string(ECOVIL_SOURCE_DIR) + "/tests/bridge/loopback.xml").c_str(), 1);
  const std::string dir = ecovil::testing::FreshTestDir("replay_export");
  std::filesystem::create_directories(dir);
  const auto server = ecovil::testing::Spawn(
      {ECOVIL_EXE, "serve", kShortScenario, "--rate", "10", "--domain", kDomain, "--ego-controller",
       "cav", "--duration-s", "4", "--out", dir + "/live", "--no-plot"},
      dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::vector<std::string> car{
      ECOVIL_STANDIN_EXE, "--domain-id", kDomain, "--rate-hz", "10", "--duration-s", "8"};
  const auto start = testing::StandinStartArgs(core::LoadScenario(kShortScenario));
  car.insert(car.end(), start.begin(), start.end());
  const auto standin = ecovil::testing::Spawn(car, dir + "/standin.out");
  ASSERT_GT(standin.pid, 0);
  EXPECT_EQ(ecovil::testing::WaitExit(server, 60000), 0) << testing::ReadAll(server.output_path);
  ::kill(standin.pid, SIGTERM);
  (void)ecovil::testing::WaitExit(standin, 5000);

  const std::string rec_path = dir + "/live/session.vilrec";
  const Recording rec = ReadRecording(rec_path);
  ASSERT_TRUE(rec.clean_end);
  std::size_t n_samples = 0;
  for (const RecordedTick& t : rec.ticks) n_samples += t.samples.size();
  ASSERT_GT(n_samples, 10u) << "the stand-in's samples did not reach the server";

  const auto exp = ecovil::testing::Spawn(
      {ECOVIL_EXE, "replay", rec_path, "--export", "csv", "--out", dir + "/csv"},
      dir + "/export.out");
  ASSERT_EQ(ecovil::testing::WaitExit(exp, 30000), 0) << testing::ReadAll(exp.output_path);
  EXPECT_THAT(testing::ReadAll(exp.output_path),
              HasSubstr("exported " + std::to_string(rec.ticks.size()) + " ticks and " +
                        std::to_string(n_samples) + " ego samples"));

  const auto samples = Lines(testing::ReadAll(dir + "/csv/ego_samples.csv"));
  ASSERT_EQ(samples.size(), n_samples + 1);
  EXPECT_EQ(samples[0], kEgoSamplesCsvHeader);
  const auto ticks = Lines(testing::ReadAll(dir + "/csv/ticks.csv"));
  ASSERT_EQ(ticks.size(), rec.ticks.size() + 1);
  EXPECT_EQ(ticks[0], kTicksCsvHeader);
  const std::size_t sample_cols = Fields(kEgoSamplesCsvHeader).size();
  const std::size_t tick_cols = Fields(kTicksCsvHeader).size();
  EXPECT_EQ(sample_cols, 16u);
  EXPECT_EQ(tick_cols, 17u);

  // Row by row: the recorded values, in the recording's order.
  std::size_t row = 1;
  for (std::size_t i = 0; i < rec.ticks.size(); ++i) {
    const RecordedTick& t = rec.ticks[i];
    const auto f = Fields(ticks[i + 1]);
    ASSERT_EQ(f.size(), tick_cols) << ticks[i + 1];
    EXPECT_EQ(std::stoull(f[0]), t.tick);
    EXPECT_EQ(std::stoll(f[2]), t.tick_time_ns);
    EXPECT_EQ(std::stoull(f[3]), t.samples.size());
    ASSERT_EQ(f[4], t.has_output ? "1" : "0");
    if (t.has_output) {
      EXPECT_EQ(std::stoll(f[5]), t.output.sim_time_ms);
      EXPECT_EQ(std::stod(f[9]), t.output.ego_s_m);
      EXPECT_EQ(std::stod(f[12]), t.output.ref_accel_mps2);
      EXPECT_EQ(std::stod(f[13]), t.output.ref_speed_mps);
      EXPECT_EQ(std::stoul(f[14]), t.output.surroundings);
      EXPECT_EQ(std::stoul(f[15]), t.output.spat);
      EXPECT_EQ(f[16], "") << "a one-lane session: no ego lane";
    }
    for (const bridge::EgoSample& s : t.samples) {
      const auto g = Fields(samples[row++]);
      ASSERT_EQ(g.size(), sample_cols);
      EXPECT_EQ(std::stoull(g[0]), t.tick);
      EXPECT_EQ(std::stoll(g[2]), s.arrival_ns);
      EXPECT_EQ(std::stoul(g[6]), s.state.sequence_number);
      EXPECT_EQ(std::stoll(g[7]), s.state.stamp_ns);
      EXPECT_EQ(g[8], s.state.vehicle_id.view());
      EXPECT_EQ(std::stod(g[9]), s.state.x_m);
      EXPECT_EQ(std::stod(g[10]), s.state.y_m);
      EXPECT_EQ(std::stod(g[12]), s.state.speed_mps);
    }
  }
  EXPECT_TRUE(std::filesystem::exists(dir + "/csv/session_header.json"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/csv/session_end.json"));

  // Another format is refused by the command line.
  const auto bad = ecovil::testing::Spawn(
      {ECOVIL_EXE, "replay", rec_path, "--export", "mcap", "--out", dir + "/m"}, dir + "/bad.out");
  EXPECT_EQ(ecovil::testing::WaitExit(bad, 10000), 2);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ecovil::vil
