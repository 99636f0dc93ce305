#pragma once
// The imported test corridors (tests/networks): the curved corridor is built here with
// netconvert from its plain XML (never committed); SUMO's game corridor is read from SUMO_HOME.

#include <cstdlib>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "test_dirs.h"

namespace ecovil::testing {

// A fresh scratch folder that exists.
inline std::string MadeTestDir(const std::string& tag) {
  const std::string d = FreshTestDir(tag);
  std::filesystem::create_directories(d);
  return d;
}

inline std::string NetworksDir() { return std::string(ECOVIL_SOURCE_DIR) + "/tests/networks"; }

// Builds curved.net.xml into `dir` (once per directory) and returns its path.
inline std::string BuildCurvedNet(const std::string& dir) {
  std::filesystem::create_directories(dir);
  const std::string net = dir + "/curved.net.xml";
  if (!std::filesystem::exists(net)) {
    const std::string cmd = "sh '" + NetworksDir() + "/curved/build.sh' '" + net + "' > '" + dir +
                            "/netconvert.out' 2>&1";
    if (std::system(cmd.c_str()) != 0)
      throw std::runtime_error("netconvert failed: see " + dir + "/netconvert.out");
  }
  return net;
}

inline std::string CurvedScenario() { return NetworksDir() + "/curved/curved.yaml"; }
inline std::string GameCorridorScenario() {
  return NetworksDir() + "/game_corridor/game_corridor.yaml";
}
inline std::string GameCorridorNet() {
  const char* home = std::getenv("SUMO_HOME");
  return std::string(home != nullptr && *home ? home : "/usr/share/sumo") +
         "/tools/game/corridor/corridor.net.xml";
}

}  // namespace ecovil::testing
