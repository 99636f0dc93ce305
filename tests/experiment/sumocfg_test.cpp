// run.sumocfg reopens a run in plain SUMO; gzip FCD; the per-run panels (tools/plot_run.py).

#include "sim/sumocfg.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/build_info.h"
#include "experiment/run.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

namespace fs = std::filesystem;

constexpr auto Read = &ecovil::testing::ReadText;

// SUMO's XML outputs open with a comment holding the date and the options: masked.
constexpr auto WithoutSumoHeader = &ecovil::testing::WithoutXmlHeader;

int Shell(const std::string& cmd) { return std::system(cmd.c_str()); }

core::Scenario AllHumanSynthetic() {
  auto sc = core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml");
  sc.automated_ids.clear();
  sc.ego_kind = core::DriverKind::kHuman;
  core::ValidateScenario(sc);
  return sc;
}

TEST(SumoConfigXml, MakesPathsRelativeAndRenamesOutputs) {
  const std::string xml = sim::SumoConfigXml(
      {"sumo", "-n", "/r/run/net/c.net.xml", "-r", "/r/run/net/c.rou.xml", "--step-length", "0.1", "--tripinfo-output",
       "/r/run/tripinfo.xml", "--log", "/r/run/sumo.log"},
      "/r/run");
  EXPECT_THAT(xml, ::testing::HasSubstr("<net-file value=\"net/c.net.xml\"/>"));
  EXPECT_THAT(xml, ::testing::HasSubstr("<route-files value=\"net/c.rou.xml\"/>"));
  EXPECT_THAT(xml, ::testing::HasSubstr("<step-length value=\"0.1\"/>"));
  EXPECT_THAT(xml, ::testing::HasSubstr("<tripinfo-output value=\"replay_tripinfo.xml\"/>"));
  EXPECT_THAT(xml, ::testing::HasSubstr("<log value=\"replay_sumo.log\"/>"));
  EXPECT_THAT(xml, ::testing::Not(::testing::HasSubstr("/r/run")));
  EXPECT_THROW((void)sim::SumoConfigXml({"sumo", "--end"}, "/r"), std::invalid_argument);
  EXPECT_THROW((void)sim::SumoConfigXml({"sumo", "end", "1"}, "/r"), std::invalid_argument);
}

// The run directory is moved before reopening: nothing may point at where it was written.
TEST(RunSumoConfig, PlainSumoReproducesAnAllHumanRunsTripinfo) {
  const auto sc = AllHumanSynthetic();
  RunOptions opt;
  opt.run_dir = ecovil::testing::FreshTestDir("sumocfg_written");
  opt.plot = false;
  const auto r = RunScenario(sc, opt);
  ASSERT_TRUE(r.IntegrityOk());
  const std::string moved = ecovil::testing::FreshTestDir("sumocfg_moved");
  fs::rename(opt.run_dir, moved);
  ASSERT_TRUE(fs::exists(moved + "/run.sumocfg"));
  EXPECT_THAT(Read(moved + "/run.sumocfg"), ::testing::Not(::testing::HasSubstr(opt.run_dir)));
  // From another working directory, as a user would: sumo resolves the paths against the file.
  ASSERT_EQ(Shell("cd / && SUMO_HOME=/usr/share/sumo sumo -c '" + moved + "/run.sumocfg' > '" + moved +
                  "/replay.out' 2>&1"),
            0)
      << Read(moved + "/replay.out");
  const std::string original = WithoutSumoHeader(Read(moved + "/tripinfo.xml"));
  const std::string replay = WithoutSumoHeader(Read(moved + "/replay_tripinfo.xml"));
  ASSERT_THAT(original, ::testing::HasSubstr("<tripinfo id=\"ego\""));
  EXPECT_TRUE(original == replay) << "plain sumo's tripinfo differs from the run's";
  // Reopening never overwrites the run's own outputs.
  EXPECT_TRUE(fs::exists(moved + "/replay_sumo.log"));
  EXPECT_TRUE(fs::exists(moved + "/replay_fcd.xml"));
}

TEST(RunSumoConfig, GzipFcdIsTheSameFcdCompressed) {
  auto sc = AllHumanSynthetic();
  sc.max_duration_s = 60.0;  // a prefix of the run is enough to compare
  RunOptions plain, gz;
  plain.run_dir = ecovil::testing::FreshTestDir("fcd_plain");
  gz.run_dir = ecovil::testing::FreshTestDir("fcd_gz");
  plain.plot = gz.plot = false;
  (void)RunScenario(sc, plain);
  sc.output.fcd_gzip = true;
  (void)RunScenario(sc, gz);
  ASSERT_TRUE(fs::exists(gz.run_dir + "/fcd.xml.gz"));
  EXPECT_FALSE(fs::exists(gz.run_dir + "/fcd.xml"));
  const std::string bytes = Read(gz.run_dir + "/fcd.xml.gz");
  ASSERT_GE(bytes.size(), 2u);
  EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x1f);  // gzip magic
  EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0x8b);
  ASSERT_EQ(Shell("gzip -dc '" + gz.run_dir + "/fcd.xml.gz' > '" + gz.run_dir + "/fcd.unzipped.xml'"), 0);
  const std::string a = WithoutSumoHeader(Read(plain.run_dir + "/fcd.xml"));
  EXPECT_GT(a.size(), 1000u);
  EXPECT_TRUE(a == WithoutSumoHeader(Read(gz.run_dir + "/fcd.unzipped.xml")));
  EXPECT_LT(bytes.size() * 3, a.size());
  EXPECT_THAT(Read(gz.run_dir + "/run.sumocfg"), ::testing::HasSubstr("<fcd-output value=\"replay_fcd.xml.gz\"/>"));
}

bool PngLooksValid(const std::string& bytes, unsigned* w, unsigned* h) {
  static const char kMagic[] = "\x89PNG\r\n\x1a\n";
  if (bytes.size() < 33 || bytes.compare(0, 8, kMagic, 8) != 0 || bytes.compare(12, 4, "IHDR") != 0) return false;
  auto be32 = [&](std::size_t o) {
    return (unsigned(static_cast<unsigned char>(bytes[o])) << 24) | (unsigned(static_cast<unsigned char>(bytes[o + 1])) << 16) |
           (unsigned(static_cast<unsigned char>(bytes[o + 2])) << 8) | unsigned(static_cast<unsigned char>(bytes[o + 3]));
  };
  *w = be32(16);
  *h = be32(20);
  return bytes.compare(bytes.size() - 8, 4, "IEND") == 0;
}

// The panels are drawn by the run itself; their integrated window fuel is the run's metric.
TEST(RunPanels, EveryRunDrawsPanelsWhoseWindowFuelMatchesTheSummary) {
  if (!fs::exists(core::build::kPython)) GTEST_SKIP() << "no " << core::build::kPython;
  auto sc = core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/synthetic.yaml");
  sc.automated_ids = {3};
  sc.ego_kind = core::DriverKind::kConnectedAutomated;
  core::ValidateScenario(sc);
  RunOptions opt;
  opt.run_dir = ecovil::testing::FreshTestDir("panels");
  opt.plot = true;
  const auto r = RunScenario(sc, opt);
  unsigned w = 0, h = 0;
  ASSERT_TRUE(PngLooksValid(Read(opt.run_dir + "/run_panels.png"), &w, &h)) << Read(opt.run_dir + "/plot_run.log");
  EXPECT_GT(w, 800u);
  EXPECT_GT(h, 600u);
  const std::string svg = Read(opt.run_dir + "/run_panels.svg");
  EXPECT_THAT(svg, ::testing::HasSubstr("<svg"));
  EXPECT_THAT(svg, ::testing::EndsWith("</svg>\n"));
  const auto j = nlohmann::json::parse(Read(opt.run_dir + "/run_panels.json"));
  EXPECT_EQ(j["ego"]["kind"], "cav");
  EXPECT_NEAR(j["ego"]["window_fuel_midsuv_g"].get<double>(), r.ego().fuel_midsuv_g, 0.05);
  // A chosen vehicle, by option, from the command line as a user would.
  ASSERT_EQ(Shell(std::string("'") + core::build::kPython + "' '" + ECOVIL_SOURCE_DIR + "/tools/plot_run.py' '" + opt.run_dir +
                  "' --vehicle 3 --out chosen"),
            0);
  const auto c = nlohmann::json::parse(Read(opt.run_dir + "/chosen.json"));
  EXPECT_EQ(c["3"]["kind"], core::ToString(r.vehicles[2].kind));
  EXPECT_NE(c["3"]["kind"], "hv");
  EXPECT_NEAR(c["3"]["window_fuel_midsuv_g"].get<double>(), r.vehicles[2].fuel_midsuv_g, 0.05);
  EXPECT_TRUE(fs::exists(opt.run_dir + "/chosen.svg"));
  EXPECT_NE(Shell(std::string("'") + core::build::kPython + "' '" + ECOVIL_SOURCE_DIR + "/tools/plot_run.py' '" + opt.run_dir +
                  "' --vehicle nosuch --out bad 2>/dev/null"),
            0);
}

}  // namespace
}  // namespace ecovil::experiment
