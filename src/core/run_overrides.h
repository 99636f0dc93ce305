#pragma once
// The overrides a run takes on top of its scenario file, checked and applied in one place: the
// options of `ecovil run` and `ecovil bench`, the keyword arguments of the Python run_scenario and
// (through `ecovil run`) a sweep worker's command line.

#include <optional>
#include <string>
#include <vector>

#include "core/scenario.h"

namespace ecovil::core {

struct RunOverrides {
  std::optional<long long> seed;                  // 0 .. kMaxSeed
  std::optional<std::string> ego_controller;      // hv | av | cav | cav-q | cav-fuel | glosa
  std::optional<double> v2i_range_m;              // finite, 0 .. kMaxV2iRange_m
  std::optional<std::vector<int>> automated_ids;  // virtual vehicles run as AV / CAV ([]: none)
  bool no_automated = false;     // every virtual vehicle human; not with automated_ids
  std::vector<std::string> set;  // "key=value" scenario keys, applied while loading
};

// How an error names an override: as the command-line option (`--v2i-range`) or as the Python
// keyword (`v2i_range_m`).
enum class OverrideNaming { kCommandLine, kPython };

// Checks `o` without a scenario (ranges, finite numbers: NaN is refused; no_automated excludes
// automated_ids). Throws ConfigError "<source>: <option>: <problem>" (e.g. "ecovil run:
// --v2i-range: nan is not a number in 0 .. 10000"); the commands check before anything runs.
void CheckRunOverrides(const RunOverrides& o, const std::string& source,
                       OverrideNaming naming = OverrideNaming::kCommandLine);

// CheckRunOverrides, then applies all but `set` to *scenario. Does not validate the result
// (LoadScenarioWithOverrides does).
void ApplyRunOverrides(const RunOverrides& o, Scenario* scenario, const std::string& source,
                       OverrideNaming naming = OverrideNaming::kCommandLine);

// LoadScenario(file, o.set), ApplyRunOverrides, ValidateScenario: the scenario a run starts from.
[[nodiscard]] Scenario LoadScenarioWithOverrides(
    const std::string& file, const RunOverrides& o, const std::string& source,
    OverrideNaming naming = OverrideNaming::kCommandLine);

}  // namespace ecovil::core
