#pragma once
// Command-line checks shared by the sub-commands.
//
// CLI11's Range lets nan through (every comparison with nan is false) and accepts inf as a value
// in range when the bound is unbounded, so every floating option also carries Finite():
//   cli.add_option("--sample-s", sample_s, "...")->check(Finite())->check(CLI::Range(0.01, 10.0));
// A parse error of any kind (unknown option, validation, missing argument) exits with 2, as bad
// input does everywhere in ecovil; --help exits with 0:
//   try { cli.parse(argc, argv); } catch (const CLI::ParseError& e) { return ParseExit(cli, e); }

#include <CLI/CLI.hpp>
#include <cmath>
#include <string>

namespace ecovil::app {

// Exit code of bad input (a command-line or configuration error), for every command.
inline constexpr int kBadInputExitCode = 2;

// Accepts a value that reads as a finite double; refuses nan, inf and non-numbers with
// "<value> is not a finite number". Checks each element of a vector option.
inline CLI::Validator Finite() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        double x = 0.0;
        if (!CLI::detail::lexical_cast(value, x) || !std::isfinite(x))
          return value + " is not a finite number";
        return std::string();
      },
      "", "Finite");
}

// Prints CLI11's message (or the help) and returns the exit code: 0 for --help, 2 otherwise
// (CLI11's own codes 100..120 are not ecovil's).
inline int ParseExit(const CLI::App& cli, const CLI::Error& e) {
  const int rc = cli.exit(e);
  return rc == 0 ? 0 : kBadInputExitCode;
}

}  // namespace ecovil::app
