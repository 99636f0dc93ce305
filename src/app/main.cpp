// ecovil: co-simulation and vehicle-in-the-loop server for eco-driving research.

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "app/cli_checks.h"
#include "app/command.h"
#include "core/build_info.h"
#include "core/install_paths.h"

namespace ecovil::app {

std::vector<Command>& Commands() {
  static std::vector<Command> commands;
  return commands;
}

namespace {

void PrintUsage(std::FILE* out) {
  auto cmds = Commands();
  std::sort(cmds.begin(), cmds.end(),
            [](const Command& a, const Command& b) { return a.name < b.name; });
  std::fprintf(out,
               "usage: ecovil <command> [options]   (ecovil <command> --help for its options; "
               "ecovil --version)\n\n");
  for (const auto& c : cmds) std::fprintf(out, "  %-10s %s\n", c.name.c_str(), c.summary.c_str());
  std::fprintf(out, "\necovil %s, SUMO %s, Cyclone DDS %s, Ipopt %s\n",
               core::VersionString().c_str(), core::build::kSumoVersion,
               core::build::kCycloneDdsVersion, core::build::kIpoptVersion);
}

// `ecovil --version`: first line "ecovil <version> (git <revision>[, dirty])", then the libraries
// it was built against and where it finds its scripts.
void PrintVersion() {
  const std::string data = core::DataDir();
  std::printf("ecovil %s\nbuild type %s; SUMO %s, Cyclone DDS %s, Ipopt %s\ndata dir %s\n",
              core::VersionString().c_str(), core::build::kBuildType, core::build::kSumoVersion,
              core::build::kCycloneDdsVersion, core::build::kIpoptVersion,
              data.empty() ? "(not found: no share/ecovil/tools above the binary)" : data.c_str());
}

}  // namespace
}  // namespace ecovil::app

int main(int argc, char** argv) {
  using namespace ecovil::app;
  (void)ecovil::core::DataDir();  // where the scripts are, before the binary can be replaced
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
    PrintUsage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  if (!std::strcmp(argv[1], "--version") || !std::strcmp(argv[1], "-V")) {
    PrintVersion();
    return 0;
  }
  const std::string name = argv[1];
  for (const auto& c : Commands()) {
    if (c.name != name) continue;
    std::string prog = "ecovil " + name;
    argv[1] = prog.data();
    try {
      return c.fn(argc - 1, argv + 1);
    } catch (const std::exception& e) {
      return ErrorExit(name, e);  // bad input (a std::invalid_argument) 2, other failures 1
    }
  }
  std::fprintf(stderr, "ecovil: unknown command '%s'\n\n", name.c_str());
  PrintUsage(stderr);
  return 2;
}
