// Native part of the Python module `ecovil` (pybind11): the eco-speed planner (PLANNER.md) and one
// headless scenario run. Inputs are plain dicts / lists with the unit-suffixed names of the C++
// structs; unknown keys and non-finite numbers raise ValueError naming the key. The pure-Python
// package (python/ecovil/__init__.py) wraps these and adds the run / sweep loaders.

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "core/config_error.h"
#include "core/install_paths.h"
#include "core/run_overrides.h"
#include "core/scenario.h"
#include "experiment/corridor_run.h"
#include "experiment/run.h"
#include "planner/planner.h"

namespace py = pybind11;

namespace ecovil::python {
namespace {

// SUMO (libsumo) runs one simulation per process (STACK.md): a second one started while the first
// runs crashes the interpreter. Every entry point that starts SUMO takes this process-wide slot
// first; a second caller (another thread, or a run while a Simulation is open) gets
// SimulationActiveError instead.
class SimulationActive : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};
std::atomic<bool> g_simulation_active{false};

class SimulationSlot {
 public:
  explicit SimulationSlot(const std::string& who) {
    bool expected = false;
    if (!g_simulation_active.compare_exchange_strong(expected, true))
      throw SimulationActive(
          who +
          ": another simulation is running in this process (SUMO allows one per process); "
          "wait for it to end, or run the second one in another process (multiprocessing)");
    held_ = true;
  }
  ~SimulationSlot() {
    if (held_) g_simulation_active.store(false);
  }
  SimulationSlot(const SimulationSlot&) = delete;
  SimulationSlot& operator=(const SimulationSlot&) = delete;

 private:
  bool held_ = false;
};

// The most points plan(sample_s=...) returns (a 1 h plan at 0.01 s is 360001).
constexpr int kMaxTrajectorySamples = 1'000'000;

// A path handed to C++ ends at its first NUL; one with a NUL inside is refused, not truncated.
void RequireNoNul(const std::string& text, const std::string& what) {
  if (text.find('\0') != std::string::npos)
    throw py::value_error(what + ": contains a NUL character");
}

// Reads named numbers out of a dict, refusing keys it does not know.
class DictReader {
 public:
  DictReader(const py::dict& d, std::string what) : what_(std::move(what)) {
    for (const auto& kv : d) {
      if (!py::isinstance<py::str>(kv.first))
        throw py::value_error(what_ + ": keys must be strings");
      values_[kv.first.cast<std::string>()] = py::reinterpret_borrow<py::object>(kv.second);
    }
  }
  // Sets *out if the key is present; `required` makes a missing key an error.
  void Number(const std::string& key, double* out, bool required = false) {
    const auto it = values_.find(key);
    if (it == values_.end()) {
      if (required) throw py::value_error(what_ + ": missing key '" + key + "'");
      return;
    }
    double v = 0.0;
    try {
      v = it->second.cast<double>();
    } catch (const py::cast_error&) {
      throw py::value_error(what_ + ": '" + key + "' must be a number");
    }
    if (!std::isfinite(v)) throw py::value_error(what_ + ": '" + key + "' must be finite");
    *out = v;
    used_.insert(key);
  }
  std::optional<py::object> Object(const std::string& key) {
    const auto it = values_.find(key);
    if (it == values_.end()) return std::nullopt;
    used_.insert(key);
    return it->second;
  }
  // Every key must have been read.
  void Finish(const std::string& known) const {
    for (const auto& kv : values_) {
      if (!used_.count(kv.first))
        throw py::value_error(what_ + ": unknown key '" + kv.first + "' (known: " + known + ")");
    }
  }

 private:
  std::string what_;
  std::map<std::string, py::object> values_;
  std::set<std::string> used_;
};

planner::SignalSpat ReadSignal(const py::handle& h, int index, double now_s) {
  const std::string what = "signals[" + std::to_string(index) + "]";
  if (!py::isinstance<py::dict>(h)) throw py::value_error(what + ": must be a dict");
  DictReader r(py::reinterpret_borrow<py::dict>(h), what);
  planner::PeriodicTiming t;
  r.Number("position_m", &t.position_m, true);
  if (auto windows = r.Object("windows")) {
    // Explicit green windows [(start_s, end_s), ...] (SPaT as received).
    planner::SignalSpat spat;
    spat.position_m = t.position_m;
    // Any other type (a number, a string, pairs of strings) is the documented ValueError, not
    // the RuntimeError pybind11's cast would raise.
    const std::string pairs = what + ": windows are (start_s, end_s) pairs with end_s > start_s";
    if (!py::isinstance<py::list>(*windows) && !py::isinstance<py::tuple>(*windows))
      throw py::value_error(what + ": windows must be a list of (start_s, end_s) pairs");
    for (const auto& w : *windows) {
      if (!py::isinstance<py::list>(w) && !py::isinstance<py::tuple>(w))
        throw py::value_error(pairs);
      const py::sequence seq = py::reinterpret_borrow<py::sequence>(w);
      if (seq.size() != 2) throw py::value_error(pairs);
      std::array<double, 2> pair{};
      for (std::size_t i = 0; i < 2; ++i) {
        const py::object item = seq[i];
        if (py::isinstance<py::bool_>(item) ||
            !(py::isinstance<py::float_>(item) || py::isinstance<py::int_>(item)))
          throw py::value_error(pairs + " (numbers)");
        pair[i] = item.cast<double>();
      }
      if (!std::isfinite(pair[0]) || !std::isfinite(pair[1]) || pair[1] <= pair[0])
        throw py::value_error(pairs);
      if (spat.num_windows == planner::kMaxWindows)
        throw py::value_error(what + ": at most " + std::to_string(planner::kMaxWindows) +
                              " windows");
      if (spat.num_windows > 0 && pair[0] < spat.windows[spat.num_windows - 1].end_s)
        throw py::value_error(what + ": windows must be sorted and must not overlap");
      spat.windows[spat.num_windows++] = {pair[0], pair[1]};
    }
    r.Finish("position_m, windows");
    return spat;
  }
  // Fixed-time programme.
  r.Number("cycle_s", &t.cycle_s, true);
  r.Number("green_onset_s", &t.green_onset_s, true);
  r.Number("green_s", &t.green_s, true);
  r.Number("amber_s", &t.amber_s, true);
  r.Finish("position_m, cycle_s, green_onset_s, green_s, amber_s | position_m, windows");
  if (t.cycle_s <= 0.0 || t.green_s < 0.0 || t.amber_s < 0.0 || t.green_s + t.amber_s <= 0.0 ||
      t.green_s + t.amber_s > t.cycle_s)
    throw py::value_error(what + ": needs cycle_s > 0 and 0 < green_s + amber_s <= cycle_s");
  return planner::MakePeriodicSpat(t, now_s);
}

planner::PlannerOptions ReadTuning(const py::dict& d) {
  planner::PlannerOptions o;
  DictReader r(d, "tuning");
  r.Number("v2i_range_m", &o.v2i_range_m);
  r.Number("speed_limit_mps", &o.speed_limit_mps);
  r.Number("r_des", &o.r_des);
  r.Number("dt_grn0_s", &o.dt_grn0_s);
  r.Number("dt_grnf_s", &o.dt_grnf_s);
  r.Number("dt_des_s", &o.dt_des_s);
  r.Number("dt_fea_s", &o.dt_fea_s);
  r.Number("virtual_point_m", &o.virtual_point_m);
  r.Number("stop_time_factor", &o.stop_time_factor);
  r.Number("cf_horizon_s", &o.cf_horizon_s);
  r.Number("time_gap_s", &o.time_gap_s);
  r.Number("standstill_gap_m", &o.standstill_gap_m);
  r.Number("accel_min_mps2", &o.accel_min_mps2);
  r.Number("accel_max_mps2", &o.accel_max_mps2);
  r.Number("step_s", &o.step_s);
  r.Number("fallback_decel_mps2", &o.fallback_decel_mps2);
  r.Number("commit_decel_mps2", &o.commit_decel_mps2);
  r.Number("min_segment_time_s", &o.min_segment_time_s);
  r.Finish(
      "v2i_range_m, speed_limit_mps, r_des, dt_grn0_s, dt_grnf_s, dt_des_s, dt_fea_s, "
      "virtual_point_m, stop_time_factor, cf_horizon_s, time_gap_s, standstill_gap_m, "
      "accel_min_mps2, accel_max_mps2, step_s, fallback_decel_mps2, commit_decel_mps2, "
      "min_segment_time_s");
  if (std::string why; !o.IsValid(&why)) throw py::value_error("tuning: " + why);
  return o;
}

py::dict Plan(const py::list& signals, const py::dict& state, const py::dict& tuning,
              double stop_sign_m, const std::optional<py::dict>& leader, double sample_s) {
  planner::VehicleState st;
  {
    DictReader r(state, "state");
    r.Number("t_s", &st.t_s);
    r.Number("s_m", &st.s_m, true);
    r.Number("v_mps", &st.v_mps, true);
    r.Finish("t_s, s_m, v_mps");
    if (st.v_mps < 0.0) throw py::value_error("state: 'v_mps' must be >= 0");
  }
  const planner::PlannerOptions options = ReadTuning(tuning);
  planner::SignalPreview preview;
  int index = 0;
  for (const auto& h : signals) {
    if (!planner::AddSignal(preview, ReadSignal(h, index, st.t_s)))
      throw py::value_error("signals: at most " + std::to_string(planner::kMaxRouteSignals) +
                            " signals");
    ++index;
  }
  std::optional<planner::LeadState> lead;
  if (leader) {
    planner::LeadState l;
    DictReader r(*leader, "leader");
    r.Number("position_m", &l.position_m, true);
    r.Number("speed_mps", &l.speed_mps, true);
    r.Number("accel_mps2", &l.accel_mps2);
    r.Finish("position_m, speed_mps, accel_mps2");
    lead = l;
  }
  if (!std::isfinite(stop_sign_m)) throw py::value_error("stop_sign_m must be finite (< 0: none)");
  if (!(sample_s >= 0.0) || !std::isfinite(sample_s))
    throw py::value_error("sample_s must be >= 0");

  planner::Planner p(options);
  const planner::PlanResult res = p.Plan(st, preview, stop_sign_m, lead);

  py::dict out;
  out["status"] = std::string(core::ToString(res.status));
  out["usable"] = core::IsUsable(res.status);
  out["timing_status"] = std::string(core::ToString(res.timing_status));
  out["source"] = planner::ToString(res.source);
  const auto& prob = res.selection.problem;
  const int n_points = res.selection.problem.num_signals + 1;  // N signals + the end point
  std::vector<double> pos, t_enter, v_enter;
  std::vector<std::pair<double, double>> windows;
  if (IsUsable(res.timing_status) || res.source == planner::PlanSource::kBestEffort) {
    for (int i = 0; i < n_points; ++i) {
      pos.push_back(prob.position_m[i]);
      t_enter.push_back(res.timing.t_enter_s[i]);
      v_enter.push_back(res.timing.v_enter_mps[i]);
    }
    for (int i = 0; i < res.selection.num_signals; ++i)
      windows.emplace_back(res.selection.selected[i].start_s, res.selection.selected[i].end_s);
  }
  out["position_m"] = pos;       // s_1..s_N, then the end point
  out["t_enter_s"] = t_enter;    // t_ent,1..t_ent,N, then t_f
  out["v_enter_mps"] = v_enter;  // v_1..v_N, then v_{N+1}
  out["green_windows_s"] = windows;
  out["ends_at_stop_sign"] = res.selection.ends_at_stop_sign;
  out["a_ff_mps2"] = res.a_ff_mps2;
  out["a_cf_mps2"] = res.a_cf_mps2;
  out["a_ref_mps2"] = res.a_ref_mps2;
  out["v_ref_mps"] = res.v_ref_mps;
  out["cost"] = res.cost;
  if (sample_s > 0.0 && !t_enter.empty()) {
    const double tf = t_enter.back();
    // The sample count is bounded before anything is allocated: a tiny sample_s (or a t_s so
    // large that t_s + sample_s == t_s) would otherwise grow the lists without end.
    const double span_s = std::max(0.0, tf - st.t_s);
    const double count = std::ceil(span_s / sample_s) + 1.0;
    if (!(count <= static_cast<double>(kMaxTrajectorySamples)))
      throw py::value_error("sample_s: " + std::to_string(sample_s) + " s gives more than " +
                            std::to_string(kMaxTrajectorySamples) + " samples over the " +
                            std::to_string(span_s) + " s plan; use a larger sample_s");
    const int n = static_cast<int>(count);
    std::vector<double> ts, ss, vs, as;
    ts.reserve(n);
    ss.reserve(n);
    vs.reserve(n);
    as.reserve(n);
    for (int k = 0; k < n; ++k) {
      const double t = std::min(st.t_s + k * sample_s, tf);
      const auto pt = planner::EvaluateTrajectory(res, t);
      ts.push_back(t);
      ss.push_back(pt.s_m);
      vs.push_back(pt.v_mps);
      as.push_back(pt.a_mps2);
      if (t >= tf) break;
    }
    py::dict traj;
    traj["t_s"] = ts;
    traj["s_m"] = ss;
    traj["v_mps"] = vs;
    traj["a_mps2"] = as;
    out["trajectory"] = traj;
  }
  return out;
}

// The scenario a run starts from: the file with the overrides of `ecovil run`
// (core/run_overrides.h), named as the keywords. A bad value is a ValueError, a bad scenario file a
// ConfigError
// "<file>: <key>: <problem>". `who` names the entry point in errors.
core::Scenario LoadForRun(const std::string& who, const std::string& scenario_file,
                          const std::string& out_dir, std::optional<long long> seed,
                          std::optional<std::string> ego_controller,
                          std::optional<double> v2i_range_m,
                          std::optional<std::vector<int>> automated_ids, bool no_automated,
                          const std::vector<std::string>& overrides,
                          const std::optional<std::string>& automated_controller) {
  RequireNoNul(scenario_file, "scenario_file");
  RequireNoNul(out_dir, "out_dir");
  core::RunOverrides ov;
  ov.seed = seed;
  ov.ego_controller = std::move(ego_controller);
  ov.v2i_range_m = v2i_range_m;
  ov.automated_ids = std::move(automated_ids);
  ov.no_automated = no_automated;
  for (const auto& o : overrides) RequireNoNul(o, "overrides");
  ov.set = overrides;
  // traffic.automated_controller as a keyword: the scenario key, checked by the loader.
  if (automated_controller) {
    RequireNoNul(*automated_controller, "automated_controller");
    ov.set.push_back("traffic.automated_controller=" + *automated_controller);
  }
  try {
    core::CheckRunOverrides(ov, who, core::OverrideNaming::kPython);
  } catch (const core::ConfigError& e) {
    throw py::value_error(e.what());
  }
  return core::LoadScenarioWithOverrides(scenario_file, ov, who, core::OverrideNaming::kPython);
}

py::dict RunScenario(const std::string& scenario_file, const std::string& out_dir,
                     std::optional<long long> seed, std::optional<std::string> ego_controller,
                     std::optional<double> v2i_range_m,
                     std::optional<std::vector<int>> automated_ids, bool plot, bool no_automated,
                     const std::vector<std::string>& overrides,
                     std::optional<std::string> automated_controller) {
  const core::Scenario sc = LoadForRun(
      "run_scenario", scenario_file, out_dir, seed, std::move(ego_controller), v2i_range_m,
      std::move(automated_ids), no_automated, overrides, automated_controller);
  SimulationSlot slot("run_scenario");  // before anything is written
  experiment::RunOptions opt;
  opt.run_dir = out_dir;
  opt.plot = plot;
  opt.command_line = {"python: ecovil.run_scenario", scenario_file};
  experiment::RunResult r;
  {
    py::gil_scoped_release release;  // SUMO runs for seconds; let other Python threads go on
    r = experiment::RunScenario(sc, opt);
  }
  py::dict out;
  out["run_dir"] = r.run_dir;
  out["simulated_s"] = r.simulated_s;
  out["integrity_ok"] = r.IntegrityOk();
  out["wall_s"] = r.wall_s;
  return out;
}

// ---- The step API: one corridor run (experiment::CorridorRun, the harness of `ecovil run` and
// of a VIL session) stepped from Python.

py::object OptionalSeconds(core::SimTimeMs ms) {
  if (ms >= core::kUnknownChangeMs || ms <= -core::kUnknownChangeMs) return py::none();
  return py::float_(core::ToSeconds(ms));
}

py::dict VehicleDict(const sim::VehicleState& v) {
  py::dict d;
  d["id"] = v.id;
  d["kind"] = std::string(core::ToString(v.kind));
  d["present"] = v.present;
  d["arrived"] = v.arrived;
  d["s_m"] = v.s_m;
  d["x_m"] = v.x_m;
  d["y_m"] = v.y_m;
  d["speed_mps"] = v.speed_mps;
  d["accel_mps2"] = v.accel_mps2;
  d["leader_id"] = v.leader_id.empty() ? py::object(py::none()) : py::object(py::str(v.leader_id));
  d["gap_m"] = v.gap_m < 0.0 ? py::object(py::none()) : py::object(py::float_(v.gap_m));
  return d;
}

py::dict SpatDict(const sim::SignalSpat& s) {
  py::dict d;
  d["id"] = s.id;
  d["position_m"] = s.position_m;
  d["state"] = std::string(core::ToString(s.state));
  d["next_change_s"] = OptionalSeconds(s.next_change_ms);
  d["next_change_max_s"] = OptionalSeconds(s.next_change_max_ms);
  d["actuated"] = s.actuated;
  d["cycle_s"] = core::ToSeconds(s.cycle_ms);
  // (start_s, end_s) of each green (+ amber) window, as plan(signals=[{windows: ...}]) takes them;
  // actuated programmes: the earliest onset and the earliest end.
  py::list windows;
  for (int i = 0; i < s.num_windows; ++i)
    windows.append(py::make_tuple(core::ToSeconds(s.windows[i].start_ms),
                                  core::ToSeconds(s.windows[i].end_ms)));
  d["windows"] = windows;
  return d;
}

py::list SpatList(const std::vector<sim::SignalSpat>& spat) {
  py::list out;
  for (const auto& s : spat) out.append(SpatDict(s));
  return out;
}

// Braking command of a Python ego whose controller failed this step (the error is raised by
// step() afterwards; nothing throws inside the corridor's step).
constexpr double kPythonEgoErrorDecel_mps2 = -4.5;

// The ego's behaviour when Python drives it: the acceleration set with set_ego_accel, or the
// controller callback's return value. Called inside Corridor::Step with the GIL released.
class PythonEgoBehaviour final : public sim::HostedBehaviour {
 public:
  double CommandAccel(const sim::BehaviourInput& in) override {
    if (!controller_) return accel_mps2_;
    py::gil_scoped_acquire gil;
    try {
      py::dict view;
      view["t_s"] = core::ToSeconds(in.now_ms);
      view["step_s"] = in.step_s;
      view["ego"] = VehicleDict(*in.self);
      view["leader"] = in.leader ? py::object(VehicleDict(*in.leader)) : py::object(py::none());
      view["signals"] = SpatList(*in.signals);
      view["speed_limit_mps"] = in.speed_limit_mps;
      view["stop_sign_m"] = in.stop_sign_m;
      const py::object result = (*controller_)(view);
      double a = 0.0;
      try {
        a = result.cast<double>();
      } catch (const py::cast_error&) {
        PyErr_SetString(PyExc_TypeError,
                        "ego controller: must return a number (the acceleration, m/s^2)");
        throw py::error_already_set();
      }
      if (!std::isfinite(a)) {
        const std::string m =
            "ego controller: returned " + std::to_string(a) + " (the acceleration must be finite)";
        PyErr_SetString(PyExc_ValueError, m.c_str());
        throw py::error_already_set();
      }
      return a;
    } catch (py::error_already_set& e) {
      if (!error_) error_ = std::make_unique<py::error_already_set>(std::move(e));
    } catch (const std::exception& e) {
      if (!error_) error_message_ = e.what();
    }
    return kPythonEgoErrorDecel_mps2;
  }
  // GIL held.
  void SetAccel(double a) { accel_mps2_ = a; }
  void SetController(std::optional<py::function> f) { controller_ = std::move(f); }
  void RaiseIfFailed() {
    if (error_) {
      auto e = std::move(error_);
      throw std::move(*e);
    }
    if (!error_message_.empty()) {
      const std::string m = std::move(error_message_);
      error_message_.clear();
      throw std::runtime_error(m);
    }
  }
  void Clear() {  // GIL held: drops the Python objects
    controller_.reset();
    error_.reset();
  }

 private:
  double accel_mps2_ = 0.0;
  std::optional<py::function> controller_;
  std::unique_ptr<py::error_already_set> error_;
  std::string error_message_;
};

class Simulation {
 public:
  Simulation(const std::string& scenario_file, const std::string& out_dir,
             std::optional<long long> seed, std::optional<std::string> ego_controller,
             std::optional<double> v2i_range_m, std::optional<std::vector<int>> automated_ids,
             bool plot, bool no_automated, const std::vector<std::string>& overrides,
             std::optional<std::string> automated_controller) {
    // "python": the scenario's ego is a human (hv) whose commands come from Python instead of
    // SUMO's car-following model.
    python_ego_ = ego_controller && *ego_controller == "python";
    if (python_ego_) ego_controller = "hv";
    try {
      scenario_ = std::make_unique<core::Scenario>(LoadForRun(
          "Simulation", scenario_file, out_dir, seed, std::move(ego_controller), v2i_range_m,
          std::move(automated_ids), no_automated, overrides, automated_controller));
    } catch (const py::value_error& e) {
      const std::string what = e.what();
      if (what.find("ego_controller:") == std::string::npos) throw;
      throw py::value_error(what + "; Simulation also takes 'python' (the ego driven from Python)");
    }
    slot_ = std::make_unique<SimulationSlot>("Simulation");
    experiment::RunOptions opt;
    opt.run_dir = out_dir;
    opt.plot = plot;
    opt.command_line = {"python: ecovil.Simulation", scenario_file};
    if (python_ego_) opt.command_line.push_back("ego_controller=python");
    max_ms_ = scenario_->BeginMs() + core::FromSeconds(scenario_->max_duration_s);
    {
      py::gil_scoped_release release;
      run_ = std::make_unique<experiment::CorridorRun>(*scenario_, experiment::HeadlessSetup(opt));
    }
    if (python_ego_) {
      auto ego = std::make_unique<PythonEgoBehaviour>();
      ego_ = ego.get();
      run_->corridor().SetBehaviour(run_->corridor().ego().id, std::move(ego));
    }
    wall0_ = std::chrono::steady_clock::now();
  }
  ~Simulation() {
    if (ego_) ego_->Clear();
    if (run_) {
      py::gil_scoped_release release;
      run_.reset();  // SUMO closed; no outputs committed (finish() was not called)
    }
  }
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  [[nodiscard]] bool done() const {
    return !run_ || run_->corridor().now_ms() >= max_ms_ || run_->corridor().AllArrived();
  }

  // One step; false (and nothing done) once the run is over.
  bool Step() {
    Busy busy(this, "step");
    Running("step");
    if (done()) return false;
    {
      py::gil_scoped_release release;
      const auto t0 = std::chrono::steady_clock::now();
      run_->corridor().Step();
      step_wall_us_.push_back(
          std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
      run_->Observe();
    }
    if (ego_) ego_->RaiseIfFailed();
    return !done();
  }

  // Steps until the run is over, then finish().
  py::dict Run() {
    while (Step()) {
    }
    return Finish();
  }

  py::dict Finish() {
    Busy busy(this, "finish");
    if (finished_) return finish_result_;
    Running("finish");
    const double wall_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0_).count();
    // The ego behaviour's Python objects go first: the corridor (and the behaviour) is destroyed
    // below without the GIL.
    if (ego_) ego_->Clear();
    ego_ = nullptr;
    experiment::RunResult r;
    {
      py::gil_scoped_release release;
      r = run_->Finish(wall_s, std::move(step_wall_us_));
      run_.reset();
    }
    slot_.reset();  // another simulation may start now
    finished_ = true;
    finish_result_["run_dir"] = r.run_dir;
    finish_result_["simulated_s"] = r.simulated_s;
    finish_result_["integrity_ok"] = r.IntegrityOk();
    finish_result_["wall_s"] = r.wall_s;
    return finish_result_;
  }

  double time_s() const { return core::ToSeconds(Corridor("time_s").now_ms()); }
  double step_s() const { return core::ToSeconds(scenario_->step_ms); }
  std::string run_dir() const {
    return run_ ? run_->run_dir() : finish_result_["run_dir"].cast<std::string>();
  }
  bool python_ego() const { return python_ego_; }

  py::list Vehicles() const {
    py::list out;
    for (const auto& v : Corridor("vehicles").vehicles()) out.append(VehicleDict(v));
    return out;
  }
  py::dict Ego() const { return VehicleDict(Corridor("ego").ego()); }
  py::list Spat() const { return SpatList(Corridor("spat").spat()); }

  void SetEgoAccel(double a_mps2) {
    RequirePythonEgo("set_ego_accel");
    if (!std::isfinite(a_mps2)) throw py::value_error("set_ego_accel: a_mps2 must be finite");
    ego_->SetAccel(a_mps2);
  }
  void SetEgoController(std::optional<py::function> f) {
    RequirePythonEgo("set_ego_controller");
    ego_->SetController(std::move(f));
  }

 private:
  // One call at a time: step() releases the GIL, so another thread could otherwise enter.
  class Busy {
   public:
    Busy(Simulation* s, const char* what) : s_(s) {
      if (s_->busy_)
        throw std::runtime_error(std::string("Simulation.") + what +
                                 (s_->busy_thread_ == std::this_thread::get_id()
                                      ? ": called from inside the ego controller"
                                      : ": the simulation is stepping in another thread"));
      s_->busy_ = true;
      s_->busy_thread_ = std::this_thread::get_id();
    }
    ~Busy() { s_->busy_ = false; }
    Busy(const Busy&) = delete;
    Busy& operator=(const Busy&) = delete;

   private:
    Simulation* s_;
  };
  void Running(const char* what) const {
    if (!run_)
      throw std::runtime_error(std::string("Simulation.") + what + ": the run is finished");
  }
  const sim::Corridor& Corridor(const char* what) const {
    Running(what);
    // The ego controller (same thread, inside step()) may read the state; another thread may not.
    if (busy_ && busy_thread_ != std::this_thread::get_id())
      throw std::runtime_error(std::string("Simulation.") + what +
                               ": the simulation is stepping in another thread");
    return run_->corridor();
  }
  void RequirePythonEgo(const char* what) const {
    Running(what);
    if (!ego_)
      throw py::value_error(std::string("Simulation.") + what +
                            ": needs Simulation(..., ego_controller=\"python\")");
  }

  std::unique_ptr<core::Scenario> scenario_;  // outlives run_
  std::unique_ptr<SimulationSlot> slot_;
  std::unique_ptr<experiment::CorridorRun> run_;
  PythonEgoBehaviour* ego_ = nullptr;  // owned by the corridor
  bool python_ego_ = false;
  bool finished_ = false;
  bool busy_ = false;  // GIL held whenever it is read or written
  std::thread::id busy_thread_;
  core::SimTimeMs max_ms_ = 0;
  std::chrono::steady_clock::time_point wall0_;
  std::vector<double> step_wall_us_;
  py::dict finish_result_;
};

}  // namespace
}  // namespace ecovil::python

PYBIND11_MODULE(_ecovil, m) {
  using namespace ecovil::python;
  m.doc() = "ecovil native module: eco-speed planner and headless scenario runs";
  // A bad scenario or option (core::ConfigError, a C++ invalid_argument) stays a RuntimeError
  // "<file>: <key>: <problem>" here, as documented (pybind11 would make it a ValueError).
  py::register_exception<ecovil::core::ConfigError>(m, "ConfigError", PyExc_RuntimeError);
  py::register_exception<SimulationActive>(m, "SimulationActiveError", PyExc_RuntimeError);
  m.def("plan", &Plan, py::arg("signals"), py::arg("state"), py::arg("tuning") = py::dict(),
        py::arg("stop_sign_m") = -1.0, py::arg("leader") = py::none(), py::arg("sample_s") = 0.0,
        "One planning step of the CAV eco-speed planner (PLANNER.md). Returns a dict.");
  m.def("run_scenario", &RunScenario, py::arg("scenario_file"), py::arg("out_dir") = "",
        py::arg("seed") = py::none(), py::arg("ego_controller") = py::none(),
        py::arg("v2i_range_m") = py::none(), py::arg("automated_ids") = py::none(),
        py::arg("plot") = false, py::arg("no_automated") = false,
        py::arg("overrides") = std::vector<std::string>{},
        py::arg("automated_controller") = py::none(),
        "One headless SUMO run; writes the run directory.");
  m.def(
      "_simulation_active", [] { return g_simulation_active.load(); },
      "True while a simulation holds the process-wide slot (tests)");
  py::class_<Simulation>(m, "Simulation",
                         "One corridor run stepped from Python (the harness of `ecovil run`)")
      .def(py::init<const std::string&, const std::string&, std::optional<long long>,
                    std::optional<std::string>, std::optional<double>,
                    std::optional<std::vector<int>>, bool, bool, const std::vector<std::string>&,
                    std::optional<std::string>>(),
           py::arg("scenario_file"), py::arg("out_dir") = "", py::arg("seed") = py::none(),
           py::arg("ego_controller") = py::none(), py::arg("v2i_range_m") = py::none(),
           py::arg("automated_ids") = py::none(), py::arg("plot") = false,
           py::arg("no_automated") = false, py::arg("overrides") = std::vector<std::string>{},
           py::arg("automated_controller") = py::none())
      .def("step", &Simulation::Step, "one step; False once the run is over")
      .def("run", &Simulation::Run, "steps to the end, then finish()")
      .def("finish", &Simulation::Finish, "ends the run and commits its outputs")
      .def_property_readonly("done", &Simulation::done)
      .def_property_readonly("time_s", &Simulation::time_s)
      .def_property_readonly("step_s", &Simulation::step_s)
      .def_property_readonly("run_dir", &Simulation::run_dir)
      .def_property_readonly("python_ego", &Simulation::python_ego)
      .def("vehicles", &Simulation::Vehicles, "every vehicle's state, 1..N then the ego")
      .def("ego", &Simulation::Ego, "the ego's state")
      .def("spat", &Simulation::Spat, "every signal's SPaT, ascending position")
      .def("set_ego_accel", &Simulation::SetEgoAccel, py::arg("a_mps2"),
           "the Python ego's acceleration from the next step on")
      .def("set_ego_controller", &Simulation::SetEgoController, py::arg("controller"),
           "controller(view) -> a_mps2, called every step; None: set_ego_accel again");
  m.def("version", &ecovil::core::VersionString, "'<version> (git <revision>[, dirty])'");
  m.def("data_dir", &ecovil::core::DataDir, "where the scripts and scenarios are found");
  // core::ConfigError (a bad scenario file) arrives as RuntimeError with "file: key: problem".
}
