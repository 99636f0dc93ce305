// The finish check of the corridor-run harness (headless and VIL alike): SUMO's own outputs must
// be complete before summary.json marks the run complete.

#include "experiment/corridor_run.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "test_dirs.h"

namespace ecovil::experiment {
namespace {

namespace fs = std::filesystem;

void Write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

std::string ErrorOf(const std::string& dir, const sim::CorridorOptions& c) {
  try {
    CheckSumoOutputs(dir, c);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(CheckSumoOutputs, NamesAnFcdOrTripinfoFileCutShortOrMissing) {
  const std::string dir = ecovil::testing::FreshTestDir("corridor_run_check");
  fs::create_directories(dir);
  sim::CorridorOptions c;
  c.fcd_output = true;
  c.tripinfo_output = true;
  Write(dir + "/fcd.xml", "<fcd-export>\n<timestep time=\"0.00\"/>\n</fcd-export>\n");
  Write(dir + "/tripinfo.xml", "<tripinfos>\n</tripinfos>\n");
  EXPECT_EQ(ErrorOf(dir, c), "");
  Write(dir + "/fcd.xml", "<fcd-export>\n<timestep time=\"0.00\">\n<vehicle id=\"ego\" x=\"1");
  EXPECT_THAT(ErrorOf(dir, c), ::testing::HasSubstr(dir + "/fcd.xml: incomplete"));
  c.fcd_output = false;
  fs::remove(dir + "/tripinfo.xml");
  EXPECT_THAT(ErrorOf(dir, c), ::testing::HasSubstr(dir + "/tripinfo.xml: SUMO did not write"));
  c.tripinfo_output = false;
  c.fcd_output = true;
  c.fcd_gzip = true;  // a .gz that is no more than a header
  Write(dir + "/fcd.xml.gz", "\x1f\x8b");
  EXPECT_THAT(ErrorOf(dir, c), ::testing::HasSubstr(dir + "/fcd.xml.gz"));
}

}  // namespace
}  // namespace ecovil::experiment
