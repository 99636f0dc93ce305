#include "vil/replay.h"

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>

#include "core/config_error.h"
#include "core/file_io.h"
#include "core/strict_yaml.h"
#include "vil/recording.h"
#include "vil/session.h"

namespace ecovil::vil {

namespace {

namespace fs = std::filesystem;

// The header fields the replay rebuilds the session from, checked with the file's name
// ("<recording>: line 2: header: rate_hz: missing").
struct ReplayHeader {
  std::string scenario_yaml;
  int rate_hz = 0;
  std::string ego_controller;
  std::int64_t extrapolate_ahead_ns = 0;
};

ReplayHeader ReadHeader(const std::string& header_json, const std::string& name) {
  const auto h = nlohmann::json::parse(header_json, nullptr, /*allow_exceptions=*/false);
  const auto bad = [&](const std::string& key, const std::string& problem) {
    throw RecordingError(name + ": line 2: header: " + key + ": " + problem);
  };
  if (!h.is_object()) throw RecordingError(name + ": line 2: the header (H) is not a JSON object");
  ReplayHeader r;
  const auto need = [&](const char* key) -> const nlohmann::json& {
    if (!h.contains(key)) bad(key, "missing");
    return h.at(key);
  };
  if (const auto& v = need("scenario_yaml"); v.is_string()) {
    r.scenario_yaml = v.get<std::string>();
  } else {
    bad("scenario_yaml", "not a string");
  }
  if (const auto& v = need("rate_hz");
      v.is_number_integer() && (v.get<std::int64_t>() == 10 || v.get<std::int64_t>() == 20)) {
    r.rate_hz = v.get<int>();
  } else {
    bad("rate_hz", "not 10 or 20");
  }
  if (const auto& v = need("ego_controller"); v.is_string()) {
    r.ego_controller = v.get<std::string>();
  } else {
    bad("ego_controller", "not a string");
  }
  if (h.contains("extrapolate_ahead_ns")) {
    const auto& v = h.at("extrapolate_ahead_ns");
    if (!v.is_number_integer()) bad("extrapolate_ahead_ns", "not an integer");
    r.extrapolate_ahead_ns = v.get<std::int64_t>();
  }
  if (r.scenario_yaml.size() > core::kMaxYamlFileBytes)
    bad("scenario_yaml", "longer than a scenario may be");
  return r;
}

// The replay writes its run outputs into out_dir and removes stale ones first: never into a live
// session's folder (its session.json holds the real session's latency and fault statistics, which
// no replay reproduces), and never over a different scenario.yaml.
void CheckOutputDir(const std::string& out_dir, const std::string& recording_path,
                    const std::string& scenario_yaml) {
  std::error_code ec;
  const fs::path rec_dir = fs::path(recording_path).parent_path().empty()
                               ? fs::path(".")
                               : fs::path(recording_path).parent_path();
  if (fs::exists(out_dir, ec) && fs::equivalent(out_dir, rec_dir, ec)) {
    throw core::ConfigError(out_dir, "--out",
                            "is the recording's own folder; replay into another folder (the replay "
                            "would replace the live session's outputs)");
  }
  for (const char* live : {"session.json", "session.vilrec"}) {
    if (fs::exists(fs::path(out_dir) / live, ec)) {
      throw core::ConfigError(out_dir, "--out",
                              std::string("holds a live session's ") + live +
                                  " (a replay writes neither); replay into another folder");
    }
  }
  const std::string scenario_path = out_dir + "/scenario.yaml";
  if (fs::exists(scenario_path, ec)) {
    const std::string existing =
        core::ReadInputFile(scenario_path, core::kMaxYamlFileBytes, "scenario");
    if (existing != scenario_yaml) {
      throw core::ConfigError(scenario_path, "",
                              "exists and differs from the recording's scenario; replay into an "
                              "empty folder (it is not overwritten)");
    }
  }
}

}  // namespace

ReplaySummary Replay(const ReplayOptions& o) {
  if (o.out_dir.empty()) throw std::invalid_argument("replay needs an output directory");
  const Recording rec = ReadRecording(o.recording_path);
  const ReplayHeader h = ReadHeader(rec.header_json, o.recording_path);
  const EgoControllerMode ego = [&] {
    try {
      return ParseEgoControllerMode(h.ego_controller);
    } catch (const std::invalid_argument& e) {
      throw RecordingError(o.recording_path + ": line 2: header: ego_controller: " + e.what());
    }
  }();
  CheckOutputDir(o.out_dir, o.recording_path, h.scenario_yaml);
  std::filesystem::create_directories(o.out_dir);
  // The scenario exactly as the live session read it.
  const std::string scenario_path = o.out_dir + "/scenario.yaml";
  core::WriteFileAtomic(scenario_path, h.scenario_yaml);
  ResolvedSession rs =
      ResolveSession(scenario_path, h.rate_hz, ego, o.out_dir, h.extrapolate_ahead_ns);
  rs.options.plot = o.plot;
  rs.options.command_line = o.command_line;
  Session session(rs.scenario, rs.options);

  ReplaySummary sum;
  sum.recording_complete = rec.clean_end;
  sum.bytes_ignored = rec.bytes_ignored;
  for (const auto& t : rec.ticks) {
    session.Tick({t.tick, t.now_ns, t.tick_time_ns, t.samples});
    ++sum.ticks;
    if (!t.has_output) continue;
    ++sum.ticks_compared;
    const TickOutputRecord out = session.OutputRecord(t.tick);
    if (!(out == t.output)) {
      if (sum.mismatches == 0) sum.first_mismatch_tick = t.tick;
      ++sum.mismatches;
    }
  }
  sum.result = session.Finish();
  return sum;
}

}  // namespace ecovil::vil
