// `ecovil compare RUN_A RUN_B` (issue 23): the fuel saving of RUN_B against the baseline RUN_A
// under both fuel models, with the travel-time change and the stops, per vehicle and for the ego.

#include <CLI/CLI.hpp>
#include <string>

#include "app/cli_checks.h"
#include "app/command.h"
#include "app/compare.h"

namespace ecovil::app {
namespace {

int CmdCompare(int argc, char** argv) {
  CLI::App cli{
      "Compare a run with a baseline run of the same route and window: fuel under MidSUV and the "
      "SUMO "
      "cross-check (fuel_saving_pct, fuel_economy_gain_pct), travel time and stops, per vehicle."};
  std::string baseline;
  std::string run;
  bool as_json = false;
  cli.add_option("RUN_A", baseline, "the baseline run directory (e.g. the hv ego's)")->required();
  cli.add_option("RUN_B", run, "the run directory compared with it")->required();
  cli.add_flag("--json", as_json, "print one JSON document instead of the table");
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  return PrintComparison("compare", baseline, run, as_json);
}

const CommandRegistrar kRegistrar{
    "compare", "compare a run with a baseline run: fuel saving, travel time, stops", &CmdCompare};

}  // namespace
}  // namespace ecovil::app
