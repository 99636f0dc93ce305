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
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

namespace ecovil::app {

// Exit code of bad input, for every command: a command-line error, a configuration error
// (core::ConfigError), a damaged input file (vil::RecordingError): each a std::invalid_argument.
// Other failures (I/O, SUMO, DDS) exit with 1.
inline constexpr int kBadInputExitCode = 2;
inline constexpr int kFailureExitCode = 1;

// Prints "ecovil <command>: error: <what>" and returns the exit code of that error.
inline int ErrorExit(const std::string& command, const std::exception& e) {
  std::fprintf(stderr, "ecovil %s: error: %s\n", command.c_str(), e.what());
  return dynamic_cast<const std::invalid_argument*>(&e) != nullptr ? kBadInputExitCode
                                                                   : kFailureExitCode;
}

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

// An output folder SUMO can take: not empty, at most 1024 characters, no control character and no
// comma (SUMO splits its file lists at commas). Checked before anything is created.
inline CLI::Validator OutputDir() {
  return CLI::Validator(
      [](std::string& value) -> std::string {
        if (value.empty()) return "the output folder must not be empty";
        if (value.size() > 1024) return "the output folder is longer than 1024 characters";
        for (const char c : value) {
          if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f || c == ',')
            return "'" + value +
                   "' holds a control character or a comma (SUMO splits file lists at commas)";
        }
        return std::string();
      },
      "", "OutputDir");
}

// Prints CLI11's message (or the help) and returns the exit code: 0 for --help, 2 otherwise
// (CLI11's own codes 100..120 are not ecovil's).
inline int ParseExit(const CLI::App& cli, const CLI::Error& e) {
  const int rc = cli.exit(e);
  return rc == 0 ? 0 : kBadInputExitCode;
}

}  // namespace ecovil::app
