// `ecovil net <scenario.yaml> --out DIR`: writes the scenario's SUMO network (plain XML, netconvert
// output and routes) without running it. net/<route>/ in the repository is made this way.

#include <CLI/CLI.hpp>
#include <cstdio>

#include "app/cli_checks.h"
#include "app/command.h"
#include "core/scenario.h"
#include "sim/network.h"

namespace ecovil::app {
namespace {

int CmdNet(int argc, char** argv) {
  CLI::App cli{
      "Generate the SUMO network of a scenario (nodes, edges, signal programs -> netconvert)."};
  std::string scenario_file, out_dir;
  cli.add_option("scenario", scenario_file, "scenario YAML")->required();
  cli.add_option("--out", out_dir, "output directory")->required()->check(OutputDir());
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  const auto sc = core::LoadScenario(scenario_file);
  const auto f = sim::BuildNetwork(sc, out_dir);
  std::printf("%s: %s (%zu edges, %zu signals)\n", sc.name.c_str(), f.net_file.c_str(),
              f.route_edges.size(), sc.AllSignals().size());
  return 0;
}

const CommandRegistrar kRegistrar{"net", "generate a scenario's SUMO network into a directory",
                                  &CmdNet};

}  // namespace
}  // namespace ecovil::app
