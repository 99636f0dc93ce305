#pragma once
// `ecovil compare RUN_A RUN_B` and `ecovil run --baseline DIR` (issue 23): the fuel saving of one
// run against a baseline run of the same corridor, per vehicle and for the ego, under both fuel
// models, next to the travel-time change and the stops.

#include <stdexcept>
#include <string>
#include <vector>

namespace ecovil::app {

// Two runs that cannot be compared (another route, measurement window or vehicle count) or a run
// directory that cannot be read: bad input (exit 2), "<file>: <key>: <problem>".
class CompareError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// A saving bought by a travel-time increase above this is flagged (the project's rule: a saving
// always stands next to its travel-time change, and one bought by driving much slower is flagged).
inline constexpr double kSlowerFlag_s = 5.0;

struct Comparison {
  std::vector<std::string> warnings;  // e.g. another seed
  std::string text;                   // the human-readable table
  std::string json;                   // the same as one JSON document
};

// Reads <dir>/summary.json and <dir>/config.json of both runs (baseline first); throws
// CompareError naming the file and the problem.
[[nodiscard]] Comparison CompareRuns(const std::string& baseline_dir, const std::string& run_dir);

// Throws CompareError when <dir> holds no readable summary.json / config.json, or is the run
// directory `out_dir` the coming run would overwrite (checked before a run compared with it).
void CheckComparableRunDir(const std::string& dir, const std::string& out_dir);

// Prints the comparison (warnings to stderr); returns 0, or 2 after printing the refusal.
int PrintComparison(const std::string& command, const std::string& baseline_dir,
                    const std::string& run_dir, bool json);

}  // namespace ecovil::app
