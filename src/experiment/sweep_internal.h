#pragma once
// Internals shared by the sweep's three parts (not installed, not for other layers):
//   sweep_matrix.cpp  the matrix file: loading, expansion into runs, the run identity
//   sweep_pool.cpp    the worker pool: claims, spawning, waiting, progress, RunSweep
//   sweep_tables.cpp  what a sweep writes: runs.csv, vehicles.csv, sweep.json

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "experiment/sweep.h"

namespace ecovil::experiment::sweep_detail {

// "300", "12.5": a range (or count) as it appears in run ids and messages.
std::string RangeLabel(double r_m);

// The parsed file, or nothing when it is missing or not JSON.
std::optional<nlohmann::json> ReadJson(const std::string& path);

// Fills status / wall time of a run from its directory (summary.json, run_info.json). A summary
// that is present but unusable makes the run an error, with the reason in o.problem.
void ReadRunFiles(RunOutcome& o);

// The matrix as sweep.json records it (routes with their resolved scenarios).
nlohmann::ordered_json MatrixJson(const SweepMatrix& m, const std::string& sumo_version);

// Linear interpolation between order statistics; NaN for an empty sample.
double Percentile(std::vector<double> v, double p);

// runs.csv and vehicles.csv, each written whole (temporary file, fsync, rename); a run whose
// summary is missing or unusable gets empty result columns, the same number as a complete row.
void WriteTables(const SweepResult& res);

// sweep.json: the matrix, versions, command line, run counts, failures and the real-time factors
// `rtf` (simulated s / wall s per run), written atomically.
void WriteSweepJson(const SweepMatrix& matrix, const SweepOptions& options, const SweepResult& res,
                    int total, const std::vector<double>& rtf);

}  // namespace ecovil::experiment::sweep_detail
