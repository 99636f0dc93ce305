#pragma once
// Scenario regression goldens (one folder per case under tests/golden/): a fixed subset of the
// matrix, run in-process one after another, compared with tests/golden/<case>/summary.json within
// stated tolerances. `ecovil regress --bless` rewrites the goldens.

#include <string>
#include <vector>

#include "core/scenario.h"

namespace ecovil::experiment {

// Both routes x HV/AV/CAV ego, 13 HV downstream (no automated), V2I range 300 m, seed 1.
struct GoldenCase {
  std::string name;   // "peachtree_hv", folder name under the golden dir
  std::string route;  // scenario file stem under scenarios/
  core::DriverKind ego = core::DriverKind::kHuman;
};
[[nodiscard]] std::vector<GoldenCase> GoldenCases();

// The scenario of a case, loaded from <source_dir>/scenarios/<route>.yaml with the case overrides.
[[nodiscard]] core::Scenario GoldenScenario(const GoldenCase& c, const std::string& source_dir);

struct RegressionTolerances {
  double fuel_rel = 0.005;     // relative, both fuel models, ego and every vehicle
  double fuel_abs_g = 0.01;    // floor for tiny fuel values
  double travel_time_s = 0.5;  // absolute
  // stops, integrity counts and flags, vehicle ids / kinds and window completion: exact
};

struct FieldDiff {
  std::string field;   // "ego.fuel_midsuv_g", "vehicles[3].stops", "integrity.ok"
  std::string golden;  // as text
  std::string actual;
  std::string tolerance;  // "0.5% rel", "0.5 s", "exact"
  bool within = false;
};

struct CaseResult {
  GoldenCase golden_case;
  std::string run_dir;
  std::vector<FieldDiff> fields;  // every compared field
  std::string error;              // golden missing / unreadable, run failed
  [[nodiscard]] bool passed() const;
  [[nodiscard]] std::vector<FieldDiff> failures() const;
};

// Compares two summary.json texts field by field.
[[nodiscard]] std::vector<FieldDiff> CompareSummaries(const std::string& golden_json,
                                                      const std::string& actual_json,
                                                      const RegressionTolerances& tol = {});

struct RegressionOptions {
  std::string source_dir;  // where scenarios/ lives
  std::string golden_dir;  // tests/golden
  std::string out_dir;     // run directories <out_dir>/<case>
  bool bless = false;      // write the goldens instead of comparing
  RegressionTolerances tolerances;
  std::vector<std::string> only;  // case names; empty: all
};

[[nodiscard]] std::vector<CaseResult> RunRegression(const RegressionOptions& options);

// Table of every case: compared fields, the differences beyond tolerance, and the largest
// deviations.
[[nodiscard]] std::string FormatRegressionTable(const std::vector<CaseResult>& results,
                                                bool verbose = false);

}  // namespace ecovil::experiment
