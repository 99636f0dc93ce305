// The generated network is reproducible and matches the committed net/<route>/ files.

#include "sim/network.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::sim {
namespace {

constexpr auto Read = &ecovil::testing::ReadText;

// netconvert opens its output with a comment holding the date and the input paths.
constexpr auto Body = &ecovil::testing::WithoutXmlHeader;

class NetworkOf : public ::testing::TestWithParam<std::string> {};

TEST_P(NetworkOf, RegeneratesTheCommittedFilesExactly) {
  const std::string src = std::string(ECOVIL_SOURCE_DIR);
  const auto sc = core::LoadScenario(src + "/scenarios/" + GetParam() + ".yaml");
  const auto dir = ecovil::testing::FreshTestDir("net_" + GetParam());
  const auto f = BuildNetwork(sc, dir);
  const std::string committed = src + "/net/" + GetParam();
  for (const char* name : {"corridor.nod.xml", "corridor.edg.xml", "corridor.tll.xml", "corridor.rou.xml"}) {
    const std::string want = Read(committed + "/" + name);
    ASSERT_FALSE(want.empty()) << name << " missing: regenerate with `ecovil net scenarios/" << GetParam()
                               << ".yaml --out net/" << GetParam() << "`";
    EXPECT_EQ(Read(dir + "/" + name), want) << name;
  }
  EXPECT_EQ(Body(Read(f.net_file)), Body(Read(committed + "/corridor.net.xml")));
}

TEST_P(NetworkOf, ProgramsCarryTheOffsetOfTheGreenOnset) {
  const std::string src = std::string(ECOVIL_SOURCE_DIR);
  const auto sc = core::LoadScenario(src + "/scenarios/" + GetParam() + ".yaml");
  const std::string tll = Read(src + "/net/" + GetParam() + "/corridor.tll.xml");
  for (const auto& s : sc.AllSignals()) {
    const double off = ProgramOffset(s);
    EXPECT_GE(off, 0.0);
    EXPECT_LT(off, s.cycle_s);
    EXPECT_NEAR(std::fmod(s.green_onset_s - off, s.cycle_s), 0.0, 1e-9);
    std::ostringstream want;
    want << "<tlLogic id=\"" << s.id << "\" type=\"static\" programID=\"0\" offset=\"";
    EXPECT_NE(tll.find(want.str()), std::string::npos) << s.id;
  }
}

INSTANTIATE_TEST_SUITE_P(Routes, NetworkOf, ::testing::Values("peachtree", "synthetic"));

// Issue 10: netconvert ran through system() with the directory in single quotes, so a quote in
// the run directory executed the rest as shell commands.
TEST(BuildNetwork, ADirectoryWithShellMetacharactersRunsNoShell) {
  const auto sc = core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml");
  const std::string scratch = ecovil::testing::FreshTestDir("net_inject");
  const std::string dir = scratch + "/x'; touch " + scratch + "/PWNED; '$(touch " + scratch + "/PWNED2)";
  const auto f = BuildNetwork(sc, dir);
  EXPECT_TRUE(std::filesystem::exists(f.net_file));
  EXPECT_NE(Read(f.net_file).find("<tlLogic id=\"s1\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(scratch + "/PWNED"));
  EXPECT_FALSE(std::filesystem::exists(scratch + "/PWNED2"));
}

// Whatever reaches the XML is escaped, even a class name that bypassed the loader's check.
// Issue 13: the automated vType's minGap was written as "2.0" in the routes and again as 2.0 in the
// corridor's gap bookkeeping; both now use kAutomatedMinGap_m.
TEST(WriteRoutes, TheAutomatedMinGapIsTheOneConstant) {
  const auto sc = core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml");
  const std::string dir = ecovil::testing::FreshTestDir("net_mingap");
  std::filesystem::create_directories(dir);
  NetworkFiles f;
  f.routes_file = dir + "/corridor.rou.xml";
  f.route_edges = {"e"};
  WriteRoutes(sc, f);
  const std::string rou = Read(f.routes_file);
  const auto type = rou.find("<vType id=\"av\"");
  ASSERT_NE(type, std::string::npos) << rou;
  const auto gap = rou.find("minGap=\"", type);
  ASSERT_NE(gap, std::string::npos);
  EXPECT_DOUBLE_EQ(std::stod(rou.substr(gap + 8)), kAutomatedMinGap_m);
}

TEST(WriteRoutes, EscapesEveryStringWrittenIntoXml) {
  auto sc = core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml");
  sc.sumo_emission_class = "HBEFA4/PC\" actionStepLength=\"1.0";
  const std::string dir = ecovil::testing::FreshTestDir("net_escape");
  std::filesystem::create_directories(dir);
  NetworkFiles f;
  f.routes_file = dir + "/corridor.rou.xml";
  f.route_edges = {"e_a<b_c&d"};
  WriteRoutes(sc, f);
  const std::string rou = Read(f.routes_file);
  EXPECT_EQ(rou.find("actionStepLength=\""), std::string::npos) << rou;
  EXPECT_NE(rou.find("emissionClass=\"HBEFA4/PC&quot; actionStepLength=&quot;1.0\""), std::string::npos);
  EXPECT_NE(rou.find("edges=\"e_a&lt;b_c&amp;d\""), std::string::npos);
}

TEST(ProgramOffset, WrapsNegativeOnsetsIntoTheCycle) {
  core::SignalSpec s;
  s.cycle_s = 95.0;
  s.green_onset_s = -20.0;
  EXPECT_DOUBLE_EQ(ProgramOffset(s), 75.0);
  s.green_onset_s = 193.0;
  EXPECT_DOUBLE_EQ(ProgramOffset(s), 3.0);
}

}  // namespace
}  // namespace ecovil::sim
