#pragma once
// Sub-command registry of the `ecovil` program. A cmd_*.cpp file registers its command with a
// file-scope `const CommandRegistrar kRegistrar{"name", "summary", &Function};`.

#include <functional>
#include <string>
#include <vector>

namespace ecovil::app {

// argv[0] is "ecovil <name>"; returns the process exit code.
using CommandFn = int (*)(int argc, char** argv);

struct Command {
  std::string name;
  std::string summary;
  CommandFn fn;
};

std::vector<Command>& Commands();

struct CommandRegistrar {
  CommandRegistrar(std::string name, std::string summary, CommandFn fn) {
    Commands().push_back({std::move(name), std::move(summary), fn});
  }
};

}  // namespace ecovil::app
