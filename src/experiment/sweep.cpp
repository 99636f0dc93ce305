#include "experiment/sweep.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "core/build_info.h"
#include "core/config_error.h"
#include "core/install_paths.h"
#include "core/file_io.h"
#include "core/process.h"
#include "core/strict_yaml.h"
#include "experiment/run.h"
#include "experiment/shard.h"

namespace ecovil::experiment {

namespace fs = std::filesystem;
using nlohmann::json;
using nlohmann::ordered_json;

namespace {

std::string RangeLabel(double r_m) {
  char buf[32];
  if (r_m == std::floor(r_m))
    std::snprintf(buf, sizeof buf, "%.0f", r_m);
  else
    std::snprintf(buf, sizeof buf, "%g", r_m);
  return buf;
}

bool IsName(const std::string& s) { return std::regex_match(s, std::regex("[A-Za-z0-9-]+")); }

// Keys of a YAML mapping in document order (StrictMap reads values, this lists what is there).
std::vector<std::string> KeysOf(const YAML::Node& n) {
  std::vector<std::string> keys;
  for (const auto& kv : n) keys.push_back(kv.first.as<std::string>());
  return keys;
}

std::optional<json> ReadJson(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    return json::parse(in);
  } catch (const json::exception&) {
    return std::nullopt;
  }
}

std::string Csv(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

std::string IdsText(const std::vector<int>& ids) {
  std::string s;
  for (int id : ids) s += (s.empty() ? "" : " ") + std::to_string(id);
  return s;
}

std::string Duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

// The columns runs.csv takes from a run's summary.json (kEgoColumns of them), and its vehicle rows
// (after the identity columns). A summary that is not an object, misses a field or holds a value
// of the wrong type is rejected as a whole with the reason: the run is flagged, never half-read.
constexpr int kEgoColumns = 8;  // fuel_midsuv_g .. integrity_ok
struct SummaryColumns {
  double simulated_s = 0.0;
  bool integrity_ok = false;
  std::string ego_cols;
  std::vector<std::string> vehicle_cols;
};

std::optional<SummaryColumns> ParseSummary(const json& j, std::string* problem) {
  try {
    if (!j.is_object()) throw std::invalid_argument("not a JSON object");
    SummaryColumns c;
    const auto num = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();  // how JSON writes NaN
      if (!v.is_number()) throw std::invalid_argument(std::string(k) + " is not a number");
      return v.get<double>();
    };
    const auto integer = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (!v.is_number_integer()) throw std::invalid_argument(std::string(k) + " is not an integer");
      return v.get<long long>();
    };
    const auto boolean = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (!v.is_boolean()) throw std::invalid_argument(std::string(k) + " is not a boolean");
      return v.get<bool>();
    };
    const auto text = [](const json& o, const char* k) {
      const json& v = o.at(k);
      if (!v.is_string()) throw std::invalid_argument(std::string(k) + " is not a string");
      return v.get<std::string>();
    };
    c.simulated_s = num(j, "simulated_s");
    const json& e = j.at("ego");
    const json& in = j.at("integrity");
    if (!e.is_object() || !in.is_object()) throw std::invalid_argument("ego / integrity are not objects");
    c.integrity_ok = boolean(in, "ok");
    c.ego_cols = Num(num(e, "fuel_midsuv_g"), 4) + "," + Num(num(e, "fuel_sumo_g"), 4) + "," +
                 Num(num(e, "travel_time_s"), 3) + "," + std::to_string(integer(e, "stops")) + "," +
                 (boolean(in, "ego_reached_end") ? "1" : "0") + "," +
                 std::to_string(integer(in, "collisions")) + "," +
                 std::to_string(integer(in, "red_violations")) + "," + (c.integrity_ok ? "1" : "0");
    const json& vs = j.at("vehicles");
    if (!vs.is_array()) throw std::invalid_argument("vehicles is not an array");
    for (const auto& v : vs) {
      if (!v.is_object()) throw std::invalid_argument("a vehicle is not an object");
      c.vehicle_cols.push_back(Csv(text(v, "id")) + "," + Csv(text(v, "kind")) + "," +
                               (boolean(v, "window_complete") ? "1" : "0") + "," +
                               Num(num(v, "fuel_midsuv_g"), 4) + "," + Num(num(v, "fuel_sumo_g"), 4) + "," +
                               Num(num(v, "travel_time_s"), 3) + "," + std::to_string(integer(v, "stops")) +
                               "," + std::to_string(integer(v, "collisions")) + "," +
                               std::to_string(integer(v, "red_violations")));
    }
    return c;
  } catch (const std::exception& ex) {  // json::exception (missing key) or the checks above
    if (problem) *problem = std::string("summary.json unusable: ") + ex.what();
    return std::nullopt;
  }
}

// Fills status / wall time of a run from its directory (summary.json, run_info.json). A summary
// that is present but unusable makes the run an error, with the reason in o.problem.
void ReadRunFiles(RunOutcome& o) {
  o.wall_s = std::numeric_limits<double>::quiet_NaN();
  if (const auto info = ReadJson(o.run_dir + "/run_info.json");
      info && info->is_object() && info->contains("wall_s") && (*info)["wall_s"].is_number()) {
    o.wall_s = (*info)["wall_s"].get<double>();
  }
  if (const auto sum = ReadJson(o.run_dir + "/summary.json")) {
    if (const auto c = ParseSummary(*sum, &o.problem)) {
      o.simulated_s = c->simulated_s;
      o.status = c->integrity_ok ? RunStatus::kOk : RunStatus::kIntegrityFailed;
    } else {
      o.status = RunStatus::kError;
    }
  }
}

class Progress {
 public:
  Progress(std::FILE* out, int total, int skipped)
      : out_(out),
        tty_(out && isatty(fileno(out))),
        total_(total),
        skipped_(skipped),
        t0_(std::chrono::steady_clock::now()) {}

  void Finished(const RunOutcome& o, int done, int failed, int running) {
    ++finished_here_;
    if (!out_) return;
    if (tty_) {
      if (o.status == RunStatus::kError || o.status == RunStatus::kCrashed) {
        std::fprintf(out_, "\r\033[K%s: %s (exit %d), log %s\n", o.spec.Id().c_str(),
                     ToString(o.status), o.exit_code, o.log_path.c_str());
      }
      Line(done, failed, running);
      return;
    }
    std::fprintf(out_, "[%d/%d] %s: %s%s | failed %d, elapsed %s, remaining ~%s\n", done, total_,
                 o.spec.Id().c_str(), ToString(o.status),
                 (o.status == RunStatus::kError || o.status == RunStatus::kCrashed)
                     ? (" (log " + o.log_path + ")").c_str()
                     : "",
                 failed, Duration(Elapsed()).c_str(), Duration(Remaining(done)).c_str());
    std::fflush(out_);
  }
  void Tick(int done, int failed, int running) {
    if (out_ && tty_) Line(done, failed, running);
  }
  void End() {
    if (out_ && tty_) std::fputc('\n', out_);
  }
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

 private:
  double Remaining(int done) const {
    if (finished_here_ == 0) return std::numeric_limits<double>::quiet_NaN();
    return Elapsed() / finished_here_ * (total_ - done);
  }
  void Line(int done, int failed, int running) {
    std::fprintf(
        out_,
        "\r\033[Ksweep: %d/%d done (%d skipped), %d running, %d failed, elapsed %s, remaining ~%s",
        done, total_, skipped_, running, failed, Duration(Elapsed()).c_str(),
        Duration(Remaining(done)).c_str());
    std::fflush(out_);
  }
  std::FILE* out_;
  bool tty_;
  int total_;
  int skipped_;
  int finished_here_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

// Starts `exe args...` with stdout/stderr to `log`; returns the pid (or -1).
pid_t Spawn(const std::string& exe, const std::vector<std::string>& args, const std::string& log) {
  std::vector<std::string> all;
  all.push_back(exe);
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) return -1;
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // Child: only async-signal-safe calls until exec. A worker dies with the sweep (kill -9 of the
    // sweep must not leave workers running); the getppid() check closes the race with an early
    // death of the parent.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent) ::_exit(127);
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    const int devnull = ::open("/dev/null", O_RDONLY);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::execv(exe.c_str(), argv.data());
    const char msg[] = "sweep: exec failed\n";
    (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

ordered_json VariantsJson(const SweepMatrix& m) {
  ordered_json a = ordered_json::array();
  for (const auto& v : m.controller_variants) a.push_back({{"name", v.name}, {"overrides", v.overrides}});
  return a;
}

ordered_json MatrixJson(const SweepMatrix& m, const std::string& sumo_version) {
  ordered_json routes = ordered_json::array();
  for (const auto& r : m.routes) {
    RunOptions none;
    routes.push_back({{"name", r.name},
                      {"scenario_file", r.scenario_file},
                      {"scenario", ordered_json::parse(ResolvedConfigJson(
                                       r.scenario, none, sumo_version))["scenario"]}});
  }
  ordered_json traffic = ordered_json::array();
  for (const auto& t : m.traffic)
    traffic.push_back({{"name", t.name},
                       {"automated_ids", t.automated_ids},
                       {"controller", t.controller ? core::ToString(*t.controller) : "auto"}});
  ordered_json egos = ordered_json::array();
  for (auto e : m.ego_controllers) egos.push_back(core::ToString(e));
  return {{"name", m.name},     {"source_file", m.source_file}, {"routes", routes},
          {"traffic", traffic}, {"ego_controllers", egos},      {"v2i_ranges_m", m.v2i_ranges_m},
          {"seeds", m.seeds},   {"plot_seeds", m.plot_seeds},   {"output_dir", m.output_dir},
          {"controller_variants", VariantsJson(m)}};
}

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(v.begin(), v.end());
  const double idx = p * static_cast<double>(v.size() - 1);
  const auto lo = static_cast<std::size_t>(std::floor(idx));
  const auto hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (idx - static_cast<double>(lo)) * (v[hi] - v[lo]);
}

// "av_time_headway_s,cav_tuning" of a run, from its resolved config (empty when missing).
std::string ControllerColumns(const std::string& run_dir) {
  const auto cfg = ReadJson(run_dir + "/config.json");
  if (!cfg || !cfg->contains("scenario") || !(*cfg)["scenario"].contains("controllers")) return ",";
  const auto& c = (*cfg)["scenario"]["controllers"];
  double th = NAN;
  std::string tuning;
  try {
    th = c.at("av").at("time_headway_s").get<double>();
    tuning = c.at("cav").at("tuning").get<std::string>();
  } catch (const json::exception&) {
    return ",";
  }
  return Num(th, 3) + "," + Csv(tuning);
}

// runs.csv and vehicles.csv, each written whole (temporary file, fsync, rename); a run whose
// summary is missing or unusable gets empty result columns, the same number as a complete row.
void WriteTables(const SweepResult& res) {
  std::string runs =
      "run_id,route,traffic,automated_ids,ego_controller,v2i_range_m,seed,status,exit_code,"
      "ego_fuel_midsuv_g,ego_fuel_sumo_g,ego_travel_time_s,ego_stops,ego_reached_end,collisions,"
      "red_violations,integrity_ok,simulated_s,wall_s,real_time_factor,worker_wall_s,run_dir,"
      "log,controller_variant,av_time_headway_s,cav_tuning\n";
  std::string veh =
      "run_id,route,traffic,ego_controller,v2i_range_m,seed,vehicle_id,kind,window_complete,"
      "fuel_midsuv_g,fuel_sumo_g,travel_time_s,stops,collisions,red_violations,controller_variant\n";
  for (const auto& o : res.runs) {
    const auto& s = o.spec;
    const std::string id_cols = Csv(o.spec.Id()) + "," + s.route + "," + s.traffic;
    const std::string range = s.v2i_range_m ? RangeLabel(*s.v2i_range_m) : "n/a";
    std::string ego_cols(kEgoColumns - 1, ',');
    const auto sum = ReadJson(o.run_dir + "/summary.json");
    const auto cols = sum ? ParseSummary(*sum, nullptr) : std::nullopt;
    if (cols && o.status != RunStatus::kError && o.status != RunStatus::kCrashed) {
      ego_cols = cols->ego_cols;
      for (const auto& v : cols->vehicle_cols) {
        veh += id_cols + "," + core::ToString(s.ego) + "," + range + "," + std::to_string(s.seed) + "," + v + "," +
               s.variant + "\n";
      }
    }
    const double rtf = (std::isfinite(o.wall_s) && o.wall_s > 0.0) ? o.simulated_s / o.wall_s : NAN;
    std::ostringstream row;
    row << id_cols << "," << Csv(IdsText(s.automated_ids)) << "," << core::ToString(s.ego) << ","
         << range << "," << s.seed << "," << ToString(o.status) << "," << o.exit_code << ","
         << ego_cols << "," << Num(o.simulated_s, 3) << "," << Num(o.wall_s, 3) << ","
         << Num(rtf, 2) << "," << Num(o.worker_wall_s, 3) << "," << Csv(o.run_dir) << ","
         << Csv(o.log_path) << "," << s.variant << "," << ControllerColumns(o.run_dir) << "\n";
    runs += row.str();
  }
  core::WriteFileAtomic(res.out_dir + "/runs.csv", runs);
  core::WriteFileAtomic(res.out_dir + "/vehicles.csv", veh);
}

// One table-writing sweep per directory at a time: an exclusive flock on <dir>/sweep.lock, held
// (close-on-exec, so workers never inherit it) until the sweep returns; the kernel drops it if the
// sweep dies. Sharded sweeps write no tables (only their shard records; their runs are guarded by
// claim files, experiment/shard.h), so they share the lock with each other: overlapping shards may
// run side by side, and the merging (unsharded) sweep starts only once none is running.
class SweepLock {
 public:
  SweepLock(const std::string& dir, bool shared) {
    const std::string path = dir + "/sweep.lock";
    fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw core::IoError(path, "open", errno);
    if (::flock(fd_, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
      const int err = errno;
      ::close(fd_);
      if (err == EWOULDBLOCK) {
        throw std::runtime_error("another sweep is running in " + dir + " (" + path + " is locked)");
      }
      throw core::IoError(path, "flock", err);
    }
  }
  ~SweepLock() { ::close(fd_); }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace

// ---------------------------------------------------------------------------------------------

std::string RunSpec::RangeText() const { return v2i_range_m ? RangeLabel(*v2i_range_m) : "n/a"; }

std::string RunSpec::Id() const {
  return route + "_" + traffic + "_" + core::ToString(ego) + "_r" +
         (v2i_range_m ? RangeLabel(*v2i_range_m) : "na") + "_s" + std::to_string(seed) +
         (variant.empty() ? "" : "_" + variant);
}

std::vector<std::string> RunSpec::WorkerArgs(const std::string& run_dir) const {
  std::vector<std::string> a = {"run",
                                scenario_file,
                                "--out",
                                run_dir,
                                "--seed",
                                std::to_string(seed),
                                "--ego-controller",
                                core::ToString(ego),
                                "--v2i-range",
                                RangeLabel(v2i_range_m.value_or(0.0)),
                                "--quiet"};
  if (!plot) a.push_back("--no-plot");
  if (automated_ids.empty()) {
    a.push_back("--no-automated");
  } else {
    a.push_back("--automated-ids");
    for (int id : automated_ids) a.push_back(std::to_string(id));
  }
  if (automated_controller) {
    a.push_back("--set");
    a.push_back(std::string("traffic.automated_controller=") + core::ToString(*automated_controller));
  }
  for (const auto& o : overrides) {
    a.push_back("--set");
    a.push_back(o);
  }
  return a;
}

bool RangeMatters(core::DriverKind ego, const TrafficLevel& traffic) {
  return core::IsConnected(ego) || !traffic.automated_ids.empty();
}

const char* ToString(RunStatus s) {
  switch (s) {
    case RunStatus::kOk:
      return "ok";
    case RunStatus::kIntegrityFailed:
      return "integrity_failed";
    case RunStatus::kError:
      return "error";
    case RunStatus::kCrashed:
      return "crashed";
  }
  return "?";
}

int SweepResult::ExitCode() const {
  if (worker_failures > 0 || !report_ok) return 1;
  return integrity_failures > 0 ? 3 : 0;
}

SweepMatrix LoadSweepMatrix(const std::string& path) {
  const YAML::Node root = core::LoadYamlFile(path);
  core::StrictMap m(root, path, "");
  SweepMatrix out;
  out.source_file = path;
  out.name = m.Required<std::string>("name");
  const fs::path base = fs::absolute(fs::path(path)).parent_path();

  // routes: name -> scenario file (relative to this file)
  {
    const YAML::Node rn = root["routes"];
    core::StrictMap routes = m.Map("routes");
    const auto keys = KeysOf(rn);
    if (keys.empty()) m.Fail("routes", "needs at least one route");
    for (const auto& name : keys) {
      if (!IsName(name)) routes.Fail(name, "route names use letters, digits and '-' only");
      SweepRoute r;
      r.name = name;
      const std::string file = routes.Required<std::string>(name);
      // error_code overload: a name too long for the file system (found by fuzz_matrix) is a
      // configuration error, not a filesystem_error escaping the loader.
      std::error_code ec;
      r.scenario_file =
          fs::weakly_canonical(fs::path(file).is_absolute() ? fs::path(file) : base / file, ec)
              .string();
      if (ec) routes.Fail(name, "scenario path '" + file + "': " + ec.message());
      try {
        r.scenario = core::LoadScenario(r.scenario_file);
      } catch (const core::ConfigError& e) {
        routes.Fail(name, std::string("scenario does not load: ") + e.what());
      }
      out.routes.push_back(std::move(r));
    }
    routes.Finish();
  }

  // traffic: name -> automated ids ([] for all human)
  {
    const YAML::Node tn = root["traffic"];
    core::StrictMap traffic = m.Map("traffic");
    const auto keys = KeysOf(tn);
    if (keys.empty()) m.Fail("traffic", "needs at least one traffic level");
    for (const auto& name : keys) {
      if (!IsName(name)) traffic.Fail(name, "traffic level names use letters, digits and '-' only");
      TrafficLevel t;
      t.name = name;
      if (tn[name].IsMap()) {  // name: {vehicles: [..], controller: auto|av|cav|cav-q}
        core::StrictMap level = traffic.Map(name);
        t.automated_ids = level.List<int>("vehicles", true);
        const std::string c = level.Optional<std::string>("controller", "auto");
        if (c != "auto") {
          const auto k = core::ParseDriverKind(c);
          if (!k || *k == core::DriverKind::kHuman)
            level.Fail("controller", "unknown controller '" + c + "' (auto, av, cav or cav-q)");
          t.controller = *k;
        }
        level.Finish();
      } else {
        t.automated_ids = traffic.List<int>(name, true);
      }
      std::set<int> seen;
      for (int id : t.automated_ids) {
        for (const auto& r : out.routes) {
          if (id < 1 || id > r.scenario.virtual_vehicles) {
            traffic.Fail(name, "automated id " + std::to_string(id) + " outside 1.." +
                                   std::to_string(r.scenario.virtual_vehicles) + " (route " +
                                   r.name + ")");
          }
        }
        if (!seen.insert(id).second)
          traffic.Fail(name, "automated id " + std::to_string(id) + " listed twice");
      }
      out.traffic.push_back(std::move(t));
    }
    traffic.Finish();
  }

  for (const auto& e : m.List<std::string>("ego_controllers", true)) {
    const auto k = core::ParseDriverKind(e);
    if (!k) m.Fail("ego_controllers", "unknown controller '" + e + "' (hv, av, cav or cav-q)");
    if (std::find(out.ego_controllers.begin(), out.ego_controllers.end(), *k) !=
        out.ego_controllers.end()) {
      m.Fail("ego_controllers", "'" + e + "' listed twice");
    }
    out.ego_controllers.push_back(*k);
  }
  if (out.ego_controllers.empty()) m.Fail("ego_controllers", "needs at least one controller");

  out.v2i_ranges_m = m.List<double>("v2i_ranges_m", true);
  if (out.v2i_ranges_m.empty()) m.Fail("v2i_ranges_m", "needs at least one range");
  for (std::size_t i = 0; i < out.v2i_ranges_m.size(); ++i) {
    const double r = out.v2i_ranges_m[i];
    if (!std::isfinite(r) || r < 0.0 || r > 10000.0)
      m.Fail("v2i_ranges_m", "range " + RangeLabel(r) + " m outside 0..10000");
    for (std::size_t j = 0; j < i; ++j) {
      if (out.v2i_ranges_m[j] == r)
        m.Fail("v2i_ranges_m", "range " + RangeLabel(r) + " listed twice");
    }
  }

  auto seeds_of = [&](const std::string& key, bool required) {
    std::vector<std::uint32_t> seeds;
    for (long long s : m.List<long long>(key, required)) {
      if (s < 0 || s > 2147483647LL)
        m.Fail(key, "seed " + std::to_string(s) + " outside 0..2147483647");
      if (std::find(seeds.begin(), seeds.end(), static_cast<std::uint32_t>(s)) != seeds.end()) {
        m.Fail(key, "seed " + std::to_string(s) + " listed twice");
      }
      seeds.push_back(static_cast<std::uint32_t>(s));
    }
    return seeds;
  };
  out.seeds = seeds_of("seeds", true);
  if (out.seeds.empty()) m.Fail("seeds", "needs at least one seed");
  out.plot_seeds = seeds_of("plot_seeds", false);

  // controller_variants: name -> {dotted controllers key: value}
  if (m.Has("controller_variants")) {
    const YAML::Node vn = root["controller_variants"];
    core::StrictMap variants = m.Map("controller_variants");
    const auto names = KeysOf(vn);
    if (names.empty()) m.Fail("controller_variants", "needs at least one variant (or leave the key out)");
    for (const auto& name : names) {
      if (!IsName(name)) variants.Fail(name, "variant names use letters, digits and '-' only");
      const YAML::Node body = vn[name];
      if (!body.IsMap()) variants.Fail(name, "expected a mapping of controllers keys, e.g. {av.time_headway_s: 0}");
      core::StrictMap fields = variants.Map(name);
      ControllerVariant v;
      v.name = name;
      for (const auto& key : KeysOf(body)) {
        const std::string value = fields.Required<std::string>(key);
        v.overrides.push_back("controllers." + key + "=" + value);
      }
      fields.Finish();
      for (const auto& r : out.routes) {
        try {
          (void)core::LoadScenario(r.scenario_file, v.overrides);
        } catch (const core::ConfigError& e) {
          variants.Fail(name, "does not apply to route " + r.name + ": " + e.what());
        }
      }
      out.controller_variants.push_back(std::move(v));
    }
    variants.Finish();
  }
  out.output_dir = m.Required<std::string>("output_dir");
  if (out.output_dir.empty()) m.Fail("output_dir", "must not be empty");
  m.Finish();
  // An upper bound of ExpandMatrix's size, checked before anything is expanded.
  const double runs = static_cast<double>(out.routes.size()) * static_cast<double>(out.traffic.size()) *
                      static_cast<double>(out.ego_controllers.size()) *
                      static_cast<double>(out.v2i_ranges_m.size()) * static_cast<double>(out.seeds.size());
  if (runs > static_cast<double>(kMaxMatrixRuns)) {
    m.Fail("seeds", "the matrix has up to " + RangeLabel(runs) + " runs, more than " +
                        std::to_string(kMaxMatrixRuns));
  }
  return out;
}

std::vector<RunSpec> ExpandMatrix(const SweepMatrix& m) {
  std::vector<RunSpec> runs;
  for (const auto& route : m.routes) {
    for (const auto& traffic : m.traffic) {
      for (const auto ego : m.ego_controllers) {
        std::vector<std::optional<double>> ranges;
        if (RangeMatters(ego, traffic)) {
          for (double r : m.v2i_ranges_m) ranges.emplace_back(r);
        } else {
          ranges.emplace_back(std::nullopt);  // runs once, range n/a
        }
        // Controller variants matter only with an automated vehicle present.
        std::vector<const ControllerVariant*> variants;
        const bool automated = ego != core::DriverKind::kHuman || !traffic.automated_ids.empty();
        if (m.controller_variants.empty()) {
          variants.push_back(nullptr);
        } else if (!automated) {
          variants.push_back(&m.controller_variants.front());
        } else {
          for (const auto& v : m.controller_variants) variants.push_back(&v);
        }
        for (const auto& range : ranges) {
          for (const ControllerVariant* variant : variants) {
          for (auto seed : m.seeds) {
            RunSpec s;
            if (variant != nullptr) {
              s.variant = variant->name;
              s.overrides = variant->overrides;
            }
            s.route = route.name;
            s.scenario_file = route.scenario_file;
            s.traffic = traffic.name;
            s.automated_ids = traffic.automated_ids;
            s.automated_controller = traffic.controller;
            s.ego = ego;
            s.v2i_range_m = range;
            s.seed = seed;
            s.plot =
                std::find(m.plot_seeds.begin(), m.plot_seeds.end(), seed) != m.plot_seeds.end();
            runs.push_back(std::move(s));
          }
          }
        }
      }
    }
  }
  return runs;
}

bool IsRunComplete(const std::string& run_dir) {
  const auto j = ReadJson(run_dir + "/summary.json");
  return j && ParseSummary(*j, nullptr).has_value();
}

SweepResult RunSweep(const SweepMatrix& matrix, const SweepOptions& options) {
  if (options.jobs < 1) throw std::invalid_argument("sweep: jobs must be >= 1");
  const auto t0 = std::chrono::steady_clock::now();
  SweepResult res;
  res.out_dir = fs::absolute(options.out_dir.empty() ? matrix.output_dir : options.out_dir)
                    .lexically_normal()
                    .string();
  fs::create_directories(res.out_dir + "/runs");
  const SweepLock lock(res.out_dir, /*shared=*/options.shard_count > 0);

  const bool sharded = options.shard_count > 0;
  const Shard shard{options.shard_index, options.shard_count};
  if (sharded && (shard.index < 1 || shard.index > shard.count))
    throw std::invalid_argument("sweep: shard index outside 1..count");
  ClaimStore claims(res.out_dir, {options.claim_stale_after_s, options.claim_heartbeat_s});
  auto specs = ExpandMatrix(matrix);
  if (sharded) specs = ShardRuns(specs, shard);
  std::vector<std::size_t> pending;
  std::vector<std::size_t> waiting;  // unsharded: claimed by another live sweep, retried
  for (std::size_t i = 0; i < specs.size(); ++i) {
    RunOutcome o;
    o.spec = specs[i];
    o.run_dir = res.out_dir + "/runs/" + specs[i].Id();
    o.log_path = o.run_dir + "/worker.log";
    if (IsRunComplete(o.run_dir)) {
      o.skipped = true;
      o.worker_wall_s = std::numeric_limits<double>::quiet_NaN();
      ReadRunFiles(o);
      o.exit_code = o.status == RunStatus::kOk ? 0 : 3;
      ++res.skipped;
    } else {
      pending.push_back(i);
    }
    res.runs.push_back(std::move(o));
  }
  std::reverse(pending.begin(), pending.end());  // pop_back in matrix order

  const int total = static_cast<int>(specs.size());
  int done = res.skipped;
  int failed = 0;
  for (const auto& o : res.runs) failed += o.status == RunStatus::kIntegrityFailed ? 1 : 0;
  Progress progress(options.progress, total, res.skipped);
  if (options.progress) {
    std::fprintf(options.progress, "sweep %s: %d runs (%d already complete), %d jobs, output %s\n",
                 matrix.name.c_str(), total, res.skipped, options.jobs, res.out_dir.c_str());
  }

  std::map<pid_t, std::size_t> running;
  std::map<pid_t, std::chrono::steady_clock::time_point> started;
  auto tick = std::chrono::steady_clock::now();
  while (!pending.empty() || !running.empty() || !waiting.empty()) {
    while (!pending.empty() && static_cast<int>(running.size()) < options.jobs) {
      const std::size_t i = pending.back();
      pending.pop_back();
      RunOutcome& o = res.runs[i];
      // Claim it (experiment/shard.h); another live sweep may hold it, or have finished it.
      if (const auto c = ClaimRun(claims, o, sharded, options.progress); c != ClaimOutcome::kRun) {
        if (c == ClaimOutcome::kWait) {
          waiting.push_back(i);
        } else {
          ++res.held_elsewhere;
          ++done;
        }
        continue;
      }
      if (IsRunComplete(o.run_dir)) {
        claims.Release(o.spec.Id());
        o.skipped = true;
        o.worker_wall_s = std::numeric_limits<double>::quiet_NaN();
        ReadRunFiles(o);
        o.exit_code = o.status == RunStatus::kOk ? 0 : 3;
        ++res.skipped;
        ++done;
        progress.Finished(o, done, failed, static_cast<int>(running.size()));
        continue;
      }
      fs::create_directories(o.run_dir);
      const pid_t pid = Spawn(options.executable, o.spec.WorkerArgs(o.run_dir), o.log_path);
      if (pid < 0) {
        claims.Release(o.spec.Id());
        o.status = RunStatus::kError;
        o.exit_code = -1;
        ++res.worker_failures;
        ++failed;
        ++done;
        progress.Finished(o, done, failed, static_cast<int>(running.size()));
        continue;
      }
      running[pid] = i;
      started[pid] = std::chrono::steady_clock::now();
    }
    int wstatus = 0;
    const pid_t pid = ::waitpid(-1, &wstatus, WNOHANG);
    if (pid > 0 && running.count(pid)) {
      RunOutcome& o = res.runs[running[pid]];
      running.erase(pid);
      o.worker_wall_s =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - started[pid]).count();
      started.erase(pid);
      ++res.executed;
      claims.Release(o.spec.Id());
      ReadRunFiles(o);
      const bool have_summary = IsRunComplete(o.run_dir);
      if (!have_summary && o.problem.empty() && fs::exists(o.run_dir + "/summary.json")) {
        o.problem = "summary.json unreadable";
      }
      if (WIFSIGNALED(wstatus)) {
        o.status = RunStatus::kCrashed;
        o.exit_code = WTERMSIG(wstatus);
      } else {
        o.exit_code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
        if (!have_summary || (o.exit_code != 0 && o.exit_code != 3)) o.status = RunStatus::kError;
      }
      if (o.status == RunStatus::kError || o.status == RunStatus::kCrashed) ++res.worker_failures;
      if (o.status != RunStatus::kOk) ++failed;
      ++done;
      progress.Finished(o, done, failed, static_cast<int>(running.size()));
      continue;
    }
    if (pid < 0 && errno == ECHILD && pending.empty() && waiting.empty())
      break;  // nothing left to wait for (should not happen)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    claims.Heartbeat();
    if (std::chrono::steady_clock::now() - tick > std::chrono::seconds(1)) {
      tick = std::chrono::steady_clock::now();
      pending.insert(pending.begin(), waiting.begin(), waiting.end());  // retry their claims
      waiting.clear();
      progress.Tick(done, failed, static_cast<int>(running.size()));
    }
  }
  progress.End();
  for (const auto& o : res.runs)
    res.integrity_failures += o.status == RunStatus::kIntegrityFailed ? 1 : 0;
  if (sharded) {  // the tables and the report are the final, unsharded sweep's job
    res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    WriteShardRecord(res, shard, claims.self(), options);
    return res;
  }

  WriteTables(res);

  // Real-time factor per run (simulated s / wall s of the stepping loop).
  std::vector<double> rtf;
  for (const auto& o : res.runs) {
    if (std::isfinite(o.wall_s) && o.wall_s > 0.0) rtf.push_back(o.simulated_s / o.wall_s);
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ordered_json failures = ordered_json::array();
  for (const auto& o : res.runs) {
    if (o.status == RunStatus::kOk) continue;
    failures.push_back({{"run_id", o.spec.Id()},
                        {"status", ToString(o.status)},
                        {"exit_code", o.exit_code},
                        {"problem", o.problem},
                        {"run_dir", o.run_dir},
                        {"log", o.log_path}});
  }
  // SUMO's version as the runs recorded it (libsumo reports it at run time).
  std::string sumo_version = core::build::kSumoVersion;
  for (const auto& o : res.runs) {
    const auto cfg = ReadJson(o.run_dir + "/config.json");
    if (cfg && cfg->is_object() && cfg->contains("versions") && (*cfg)["versions"].is_object() &&
        (*cfg)["versions"].contains("sumo") && (*cfg)["versions"]["sumo"].is_string()) {
      sumo_version = (*cfg)["versions"]["sumo"].get<std::string>();
      break;
    }
  }
  ordered_json sweep = {
      {"matrix", MatrixJson(matrix, sumo_version)},
      {"versions", VersionsJson(sumo_version)},
      {"command_line", options.command_line},
      {"jobs", options.jobs},
      {"runs",
       {{"total", total},
        {"executed", res.executed},
        {"skipped", res.skipped},
        {"integrity_failures", res.integrity_failures},
        {"worker_failures", res.worker_failures}}},
      {"failures", failures},
      {"wall_s_this_invocation", res.wall_s},
      {"real_time_factor",
       {{"runs", rtf.size()},
        {"median", rtf.empty() ? 0.0 : Percentile(rtf, 0.5)},
        {"min", rtf.empty() ? 0.0 : *std::min_element(rtf.begin(), rtf.end())},
        {"max", rtf.empty() ? 0.0 : *std::max_element(rtf.begin(), rtf.end())}}},
  };
  core::WriteFileAtomic(res.out_dir + "/sweep.json", sweep.dump(2) + "\n");

  if (options.report) {
    const std::string script = core::ToolScript("report.py");
    core::ProcessOptions po;
    po.log_path = res.out_dir + "/report.log";
    res.report_ok = core::RunProcess({core::build::kPython, script, res.out_dir}, po).ok();
    if (options.progress && !res.report_ok) {
      std::fprintf(options.progress, "sweep: report failed, see %s/report.log\n",
                   res.out_dir.c_str());
    }
  }
  if (options.progress) {
    std::fprintf(options.progress,
                 "sweep: %d runs (%d executed, %d skipped): %d integrity failures, %d worker "
                 "failures; wall %.1f s; "
                 "real-time factor median %.1f (min %.1f, max %.1f) over %zu runs\n",
                 total, res.executed, res.skipped, res.integrity_failures, res.worker_failures,
                 res.wall_s, rtf.empty() ? 0.0 : Percentile(rtf, 0.5),
                 rtf.empty() ? 0.0 : *std::min_element(rtf.begin(), rtf.end()),
                 rtf.empty() ? 0.0 : *std::max_element(rtf.begin(), rtf.end()), rtf.size());
    for (const auto& o : res.runs) {
      if (o.status == RunStatus::kOk) continue;
      std::fprintf(options.progress, "  %s: %s (exit %d%s%s), log %s\n", o.spec.Id().c_str(),
                   ToString(o.status), o.exit_code, o.problem.empty() ? "" : "; ", o.problem.c_str(),
                   o.log_path.c_str());
    }
  }
  return res;
}

}  // namespace ecovil::experiment
