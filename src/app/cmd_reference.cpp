// `ecovil reference`: the bi-level PMP planner (E6-E9, E10-E13) against the Ipopt direct
// transcriptions (src/reference) on random feasible problems and on the planner-only regression
// case. Exit code 0 when every problem was solved by both and the PMP cost is within --tolerance of
// Ipopt's.

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "app/cli_checks.h"
#include "app/command.h"
#include "control/cav_controller.h"
#include "control/fuel_model.h"
#include "core/scenario.h"
#include "experiment/behaviours.h"
#include "experiment/controller_behaviour.h"
#include "experiment/run.h"
#include "planner/fuel_planner.h"
#include "planner/planner.h"
#include "reference/comparison.h"
#include "reference/fuel_reference.h"
#include "reference/random_problems.h"
#include "reference/regression_case.h"
#include "sim/corridor.h"
#include "sim/network.h"

namespace ecovil::app {
namespace {

struct Summary {
  int problems = 0;
  int compared = 0;
  int failed = 0;  // a solver not usable, or rel diff above tolerance
  double max_rel = 0.0, sum_rel = 0.0;
  double max_dt_s = 0.0, max_dv_mps = 0.0;
  int constrained = 0;
  double max_gap = 0.0, sum_gap = 0.0;
  double max_guarded_gap = 0.0;
  double max_ratio = 0.0, min_ratio = 1e300;
  // Bounded planner vs Ipopt with 0 <= v <= v_max only.
  int bounded = 0, bounded_failed = 0, bounded_both_infeasible = 0, bounded_active = 0;
  double bounded_max_gap = -1e300, bounded_min_gap = 1e300, bounded_max_excess_mps = -1e300;
  std::vector<double> bounded_gaps;  // where the bound is active
};

void PrintTimes(const char* label, const planner::TimingProblem& p,
                const std::array<double, planner::kMaxPoints>& t) {
  std::printf("    t_ent %-6s", label);
  for (int i = 0; i < p.num_signals; ++i) std::printf(" %9.4f", t[i]);
  std::printf("   | t_f %8.3f s\n", t[p.num_signals]);
}

void PrintProblem(const planner::TimingProblem& p) {
  std::printf("    problem: s_i");
  for (int i = 0; i <= p.num_signals; ++i) std::printf(" %.3f", p.position_m[i]);
  std::printf(" m\n             xi_min");
  for (int i = 0; i <= p.num_signals; ++i) std::printf(" %.4f", p.xi_min_s[i]);
  std::printf(" s\n             [t_min,n, t_max,n]");
  for (int i = 0; i < p.num_signals; ++i) std::printf(" [%.4f, %.4f]", p.t_min_s[i], p.t_max_s[i]);
  std::printf(" s\n");
}

// The planner's bounded solution (default options) against Ipopt with the speed bounds only.
void ReportBounded(const planner::TimingProblem& p, const reference::TimingComparison& c,
                   double tolerance, Summary& sum) {
  ++sum.bounded;
  const bool pmp_ok = core::IsUsable(c.pmp_bounded.status);
  const bool ipopt_ok = core::IsUsable(c.ipopt_bounded.solution.status);
  std::printf("    bounded (0<=v<=v_max) PMP %s%s, Ipopt %s",
              std::string(core::ToString(c.pmp_bounded.status)).c_str(),
              c.pmp_bounded.speed_guard_active ? " (bound active)" : "",
              std::string(core::ToString(c.ipopt_bounded.solution.status)).c_str());
  if (!pmp_ok && !ipopt_ok) {
    ++sum.bounded_both_infeasible;
    std::printf(": both infeasible\n");
    return;
  }
  if (!pmp_ok || !ipopt_ok) {
    ++sum.bounded_failed;
    std::printf(": MISMATCH\n");
    return;
  }
  const double excess = std::max(c.pmp_bounded_max_speed_mps - std::max(p.v_max_mps, p.v0_mps),
                                 -c.pmp_bounded_min_speed_mps);
  std::printf(": J %.9g vs %.9g (%+.4f%%), plan speed [%.4f, %.4f] m/s, %d it\n",
              c.pmp_bounded.cost, c.ipopt_bounded.solution.cost, 100.0 * c.bounded_gap_rel,
              c.pmp_bounded_min_speed_mps, c.pmp_bounded_max_speed_mps, c.pmp_bounded.iterations);
  sum.bounded_max_excess_mps = std::max(sum.bounded_max_excess_mps, excess);
  if (c.pmp_bounded.speed_guard_active) {
    ++sum.bounded_active;
    sum.bounded_gaps.push_back(c.bounded_gap_rel);
  }
  sum.bounded_max_gap = std::max(sum.bounded_max_gap, c.bounded_gap_rel);
  sum.bounded_min_gap = std::min(sum.bounded_min_gap, c.bounded_gap_rel);
  if (c.bounded_gap_rel > tolerance || excess > 1e-9) ++sum.bounded_failed;
}

void Report(const std::string& name, const planner::TimingProblem& p,
            const reference::ComparisonOptions& opt, double tolerance, bool show_problem,
            Summary& sum) {
  const reference::TimingComparison c = reference::CompareTiming(p, opt);
  ++sum.problems;
  std::printf("%s: N=%d end=%s t0=%.2f s s0=%.1f m v0=%.2f m/s v_max=%.2f m/s t_f=%.2f s\n",
              name.c_str(), p.num_signals, p.fixed_final_speed ? "stop" : "free", p.t0_s, p.s0_m,
              p.v0_mps, p.v_max_mps, p.t_final_s);
  if (show_problem) PrintProblem(p);
  std::printf("    status PMP %s, Ipopt %s (%s)\n",
              std::string(core::ToString(c.pmp.status)).c_str(),
              std::string(core::ToString(c.ipopt.solution.status)).c_str(),
              c.ipopt.ipopt_status_name.c_str());
  if (!c.both_usable) {
    ++sum.failed;
    return;
  }
  ++sum.compared;
  std::printf(
      "    cost   PMP %.9g  Ipopt %.9g  m^2/s^3   rel diff %.2e   (E7/E8 at Ipopt's t_ent: %.9g)\n",
      c.pmp.cost, c.ipopt.solution.cost, c.cost_rel_diff, c.pmp_cost_at_ipopt_times);
  PrintTimes("PMP", p, c.pmp.t_enter_s);
  PrintTimes("Ipopt", p, c.ipopt.solution.t_enter_s);
  std::printf("    max |dt_ent| %.2e s   max |dv| %.2e m/s   PMP speed range [%.2f, %.2f] m/s\n",
              c.max_enter_time_diff_s, c.max_speed_diff_mps, c.pmp_min_speed_mps,
              c.pmp_max_speed_mps);
  const double ratio = c.ipopt.solve_time_s / std::max(c.pmp_solve_time_s, 1e-12);
  std::printf("    time   PMP %.2f us (%d it)   Ipopt %.2f ms (%d it)   Ipopt/PMP %.0fx\n",
              c.pmp_solve_time_s * 1e6, c.pmp.iterations, c.ipopt.solve_time_s * 1e3,
              c.ipopt.solution.iterations, ratio);
  if (c.has_constrained) {
    if (core::IsUsable(c.ipopt_constrained.solution.status)) {
      ++sum.constrained;
      std::printf(
          "    constrained (0<=v<=v_max, %.1f<=u<=%.1f) Ipopt %.9g (v between nodes [%.3f, %.3f] "
          "m/s): "
          "%+.3f%% vs unconstrained PMP",
          opt.constrained.accel_min_mps2, opt.constrained.accel_max_mps2,
          c.ipopt_constrained.solution.cost, c.ipopt_constrained.min_speed_between_nodes_mps,
          c.ipopt_constrained.max_speed_between_nodes_mps, 100.0 * c.constrained_gap_rel);
      if (core::IsUsable(c.pmp_guarded.status)) {
        std::printf("; PMP with speed guard %.9g: %+.3f%% vs constrained\n", c.pmp_guarded.cost,
                    100.0 * c.guarded_gap_rel);
        sum.max_guarded_gap = std::max(sum.max_guarded_gap, c.guarded_gap_rel);
      } else {
        std::printf("; PMP with speed guard: %s\n",
                    std::string(core::ToString(c.pmp_guarded.status)).c_str());
      }
      sum.max_gap = std::max(sum.max_gap, c.constrained_gap_rel);
      sum.sum_gap += c.constrained_gap_rel;
    } else {
      std::printf("    constrained Ipopt: %s (%s)\n",
                  std::string(core::ToString(c.ipopt_constrained.solution.status)).c_str(),
                  c.ipopt_constrained.ipopt_status_name.c_str());
    }
  }
  if (c.has_bounded) ReportBounded(p, c, tolerance, sum);
  if (c.cost_rel_diff > tolerance) ++sum.failed;
  sum.max_rel = std::max(sum.max_rel, c.cost_rel_diff);
  sum.sum_rel += c.cost_rel_diff;
  sum.max_dt_s = std::max(sum.max_dt_s, c.max_enter_time_diff_s);
  sum.max_dv_mps = std::max(sum.max_dv_mps, c.max_speed_diff_mps);
  sum.max_ratio = std::max(sum.max_ratio, ratio);
  sum.min_ratio = std::min(sum.min_ratio, ratio);
}

// ---- Fuel-optimal reference (--fuel)
// ---------------------------------------------------------------

struct RecordedPlan {
  std::string label;
  planner::TimingProblem problem;
  planner::TimingSolution timing;
  std::string route;  // empty: the planner-only case
  std::string kind;   // the ego's controller of the run ("cav", "cav-fuel"); empty: planner-only
  // What cav-fuel drives for this replan (control::RefineCavPlanForFuel, the controller's own code
  // path): from the analytic plan, the state and the controller's options (a planner-only case:
  // the default control::CavOptions). In a cav-fuel run also the refinement the controller made.
  planner::PlanResult analytic;
  planner::VehicleState state;
  control::CavOptions cav_options;
  double step_s = 0.1;
  bool driven_recorded = false;
  planner::FuelPlan driven_fuel;
  bool driven_tracked = false;
};

// cav-fuel's plan for a recorded replan: the refinement the controller drives (tracked) or the
// analytic plan (not tracked). In a cav-fuel run the controller's own refinement is used and
// checked against the replay (`replay_matches` false when they differ).
struct CavFuelReplay {
  planner::FuelPlan fuel;
  bool tracked = false;
  bool replay_matches = true;
};
CavFuelReplay ReplayCavFuel(const RecordedPlan& c) {
  CavFuelReplay r;
  const control::CavFuelRefinement x =
      control::RefineCavPlanForFuel(c.analytic, c.state, c.step_s, c.cav_options, r.fuel);
  r.tracked = x.tracked;
  if (c.driven_recorded) {
    r.replay_matches = x.tracked == c.driven_tracked &&
                       (!x.tracked || (r.fuel.fuel_g == c.driven_fuel.fuel_g &&
                                       r.fuel.arrival_s == c.driven_fuel.arrival_s));
    r.fuel = c.driven_fuel;
    r.tracked = c.driven_tracked;
  }
  return r;
}

// The ego's hosted CAV, recording the planner's problem and solution every `period_ms` of
// simulated time (a fresh plan from the free-flow trajectory with at least one connected signal).
class RecordingBehaviour final : public sim::HostedBehaviour {
 public:
  RecordingBehaviour(std::unique_ptr<experiment::ControllerBehaviour> inner,
                     core::SimTimeMs period_ms, std::string route, std::vector<RecordedPlan>* out)
      : inner_(std::move(inner)), period_ms_(period_ms), route_(std::move(route)), out_(out) {}

  double CommandAccel(const sim::BehaviourInput& in) override {
    const double a = inner_->CommandAccel(in);
    const auto* cav = dynamic_cast<const control::CavController*>(&inner_->controller());
    if (cav == nullptr || in.now_ms < next_ms_) return a;
    const planner::PlanResult& plan = cav->info().plan;
    const bool fresh = std::abs(plan.selection.problem.t0_s - core::ToSeconds(in.now_ms)) < 0.15;
    if (fresh && plan.source == planner::PlanSource::kTrajectory &&
        plan.selection.num_signals >= 1) {
      const bool fuel_run = cav->options().fuel_aware;
      char label[96];
      std::snprintf(label, sizeof label, "%s%s t=%.1f s s=%.0f m", route_.c_str(),
                    fuel_run ? "[cav-fuel]" : "", plan.selection.problem.t0_s,
                    plan.selection.problem.s0_m);
      RecordedPlan r;
      r.label = label;
      r.problem = plan.selection.problem;
      r.timing = plan.timing;
      r.route = route_;
      r.kind = std::string(cav->name());
      r.analytic = plan;
      r.state = {plan.selection.problem.t0_s, plan.selection.problem.s0_m,
                 plan.selection.problem.v0_mps};
      r.cav_options = cav->options();
      r.step_s = cav->options().planner.step_s;
      if (fuel_run) {
        r.driven_recorded = true;
        r.driven_fuel = cav->info().fuel;
        r.driven_tracked = cav->info().fuel_tracked;
      }
      out_->push_back(std::move(r));
      next_ms_ = in.now_ms + period_ms_;
    }
    return a;
  }

 private:
  std::unique_ptr<experiment::ControllerBehaviour> inner_;
  core::SimTimeMs period_ms_;
  std::string route_;
  std::vector<RecordedPlan>* out_;
  core::SimTimeMs next_ms_ = 0;
};

// Headless run of `scenario_file` with a CAV ego (as `ecovil run --ego-controller cav`, or
// cav-fuel with `fuel_kind`), sampling the ego's replans.
std::vector<RecordedPlan> RecordCavPlans(const std::string& scenario_file, double period_s,
                                         const std::string& out_dir, bool fuel_kind) {
  core::Scenario sc = core::LoadScenario(scenario_file);
  sc.ego_kind =
      fuel_kind ? core::DriverKind::kConnectedAutomatedFuel : core::DriverKind::kConnectedAutomated;
  core::ValidateScenario(sc);
  std::vector<RecordedPlan> plans;
  experiment::RunOptions opt;
  opt.run_dir = out_dir;
  opt.write_outputs = false;
  opt.plot = false;
  const std::string route = std::filesystem::path(scenario_file).stem().string();
  // The ego's behaviour as AttachBehaviours builds it for `ecovil run --ego-controller cav`,
  // wrapped by the recorder (which owns it, so the run's controller statistics stay valid).
  opt.wrap_behaviour = [&](const experiment::HostedVehicle& v,
                           std::unique_ptr<experiment::ControllerBehaviour> built)
      -> std::unique_ptr<sim::HostedBehaviour> {
    if (v.id != sim::kEgoId) return built;
    return std::make_unique<RecordingBehaviour>(std::move(built), core::FromSeconds(period_s),
                                                route, &plans);
  };
  const experiment::RunResult r = experiment::RunScenario(sc, opt);
  std::printf("# %s: headless %s run, %d steps, integrity %s, %zu replans sampled every %.0f s\n",
              scenario_file.c_str(), fuel_kind ? "cav-fuel" : "CAV", r.steps,
              r.IntegrityOk() ? "OK" : "FAILED", plans.size(), period_s);
  return plans;
}

// One compared case, for --fuel-table.
struct FuelRow {
  const RecordedPlan* plan = nullptr;
  reference::FuelComparison fuel;
  // The fuel-aware plan (planner::SolveFuelTiming from the same plan, docs/planner-fuel.md).
  planner::FuelPlan fuel_plan;
  reference::TrajectoryFuel fuel_aware;
  double fuel_aware_gap_rel = 0.0;  // (fuel_aware.exact - optimum.exact) / optimum.exact
  // The cav-fuel plan (what the cav-fuel controller drives for this replan, ReplayCavFuel).
  CavFuelReplay cav_fuel_plan;
  reference::TrajectoryFuel cav_fuel;
  double cav_fuel_gap_rel = 0.0;
};

// The gap of `x` above the optimum of `f`.
double GapRel(const reference::TrajectoryFuel& x, const reference::FuelComparison& f) {
  return f.optimum.exact_g > 0.0 ? (x.exact_g - f.optimum.exact_g) / f.optimum.exact_g : 0.0;
}

// The fuel-aware plan's fields of a fuel-table row.
std::string FuelAwareJson(const FuelRow& r, bool ok) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                ", \"fuel_aware_fuel_g\": %.4f, \"fuel_aware_gap_pct\": %.4f, "
                "\"fuel_aware_arrival_s\": %.3f, \"fuel_aware_evaluations\": %d, "
                "\"cav_fuel_fuel_g\": %.4f, \"cav_fuel_gap_pct\": %.4f, \"cav_fuel_tracked\": %s",
                r.fuel_aware.exact_g, ok ? 100.0 * r.fuel_aware_gap_rel : 0.0,
                r.fuel_plan.arrival_s, r.fuel_plan.evaluations, r.cav_fuel.exact_g,
                ok ? 100.0 * r.cav_fuel_gap_rel : 0.0, r.cav_fuel_plan.tracked ? "true" : "false");
  return buf;
}

std::string JsonEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\';
    if (static_cast<unsigned char>(c) >= 0x20) o += c;
  }
  return o;
}

// The per-phase fuel of both trajectories (TrajectoryFuel), as extra fields of a fuel-table row.
std::string PhasesJson(const reference::FuelComparison& f, bool ok) {
  if (!ok) return "";
  char buf[512];
  std::snprintf(buf, sizeof buf,
                ", \"plan_accel_g\": %.4f, \"optimum_accel_g\": %.4f, \"plan_hold_g\": %.4f, "
                "\"optimum_hold_g\": %.4f, \"plan_brake_g\": %.4f, \"optimum_brake_g\": %.4f, "
                "\"plan_fuel_cut_s\": %.2f, \"optimum_fuel_cut_s\": %.2f",
                f.plan.accel_g, f.optimum.accel_g, f.plan.hold_g, f.optimum.hold_g, f.plan.brake_g,
                f.optimum.brake_g, f.plan.fuel_cut_s, f.optimum.fuel_cut_s);
  return buf;
}

// The fuel-gap table (tools/report.py section_fuel_gap reads fuel_gap.json from a sweep directory):
// JSON when `path` ends in .json, else CSV. Returns false when the file cannot be written.
bool WriteFuelTable(const std::string& path, const std::vector<FuelRow>& rows,
                    const std::string& command) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  const bool json = path.size() >= 5 && path.compare(path.size() - 5, 5, ".json") == 0;
  auto problem = [](const reference::FuelComparison& x) {
    return core::IsUsable(x.status) ? std::string() : "Ipopt: " + x.ipopt_status_name;
  };
  if (!json) {
    std::fprintf(
        f,
        "case,route,kind,t0_s,num_signals,end,horizon_s,plan_fuel_g,optimum_fuel_g,gap_pct,"
        "cav_fuel_fuel_g,cav_fuel_gap_pct,ok,problem\n");
    for (const FuelRow& r : rows) {
      const bool ok = core::IsUsable(r.fuel.status);
      std::fprintf(f, "\"%s\",%s,%s,%.1f,%d,%s,%.2f,%.4f,%.4f,%s,%.4f,%s,%d,%s\n",
                   r.plan->label.c_str(), r.plan->route.c_str(), r.plan->kind.c_str(),
                   r.plan->problem.t0_s, r.plan->problem.num_signals,
                   r.plan->problem.fixed_final_speed ? "stop" : "free", r.fuel.duration_s,
                   r.fuel.plan.exact_g, ok ? r.fuel.optimum.exact_g : 0.0,
                   ok ? std::to_string(100.0 * r.fuel.gap_rel).c_str() : "", r.cav_fuel.exact_g,
                   ok ? std::to_string(100.0 * r.cav_fuel_gap_rel).c_str() : "", ok ? 1 : 0,
                   problem(r.fuel).c_str());
    }
    return std::fclose(f) == 0;
  }
  std::fprintf(f, "{\n  \"command\": \"%s\",\n  \"git_revision\": \"%s\",\n  \"planner_only\": [",
               JsonEscape(command).c_str(), JsonEscape(experiment::GitRevision()).c_str());
  bool first = true;
  for (const FuelRow& r : rows) {
    if (!r.plan->route.empty()) continue;
    const bool ok = core::IsUsable(r.fuel.status);
    std::fprintf(
        f,
        "%s\n    {\"case\": \"%s\", \"num_signals\": %d, \"horizon_s\": %.3f, "
        "\"plan_fuel_g\": %.4f, "
        "\"optimum_fuel_g\": %.4f, \"gap_pct\": %.4f, \"ok\": %s, \"problem\": \"%s\"%s%s}",
        first ? "" : ",", JsonEscape(r.plan->label).c_str(), r.plan->problem.num_signals,
        r.fuel.duration_s, r.fuel.plan.exact_g, ok ? r.fuel.optimum.exact_g : 0.0,
        ok ? 100.0 * r.fuel.gap_rel : 0.0, ok ? "true" : "false",
        JsonEscape(problem(r.fuel)).c_str(), PhasesJson(r.fuel, ok).c_str(),
        FuelAwareJson(r, ok).c_str());
    first = false;
  }
  std::fprintf(f, "\n  ],\n  \"routes\": [");
  std::vector<std::pair<std::string, std::string>> routes;  // route, the ego's kind of the run
  for (const FuelRow& r : rows) {
    const std::pair<std::string, std::string> key{r.plan->route, r.plan->kind};
    if (!r.plan->route.empty() && std::find(routes.begin(), routes.end(), key) == routes.end())
      routes.push_back(key);
  }
  for (std::size_t k = 0; k < routes.size(); ++k) {
    std::fprintf(f, "%s\n    {\"route\": \"%s\", \"kind\": \"%s\", \"replans\": [", k ? "," : "",
                 JsonEscape(routes[k].first).c_str(), JsonEscape(routes[k].second).c_str());
    first = true;
    for (const FuelRow& r : rows) {
      if (r.plan->route != routes[k].first || r.plan->kind != routes[k].second) continue;
      const bool ok = core::IsUsable(r.fuel.status);
      std::fprintf(
          f,
          "%s\n      {\"t_s\": %.1f, \"s_m\": %.1f, \"num_signals\": %d, \"horizon_s\": %.3f, "
          "\"plan_fuel_g\": %.4f, \"optimum_fuel_g\": %.4f, \"gap_pct\": %.4f, \"ok\": %s, "
          "\"problem\": \"%s\"%s%s}",
          first ? "" : ",", r.plan->problem.t0_s, r.plan->problem.s0_m, r.plan->problem.num_signals,
          r.fuel.duration_s, r.fuel.plan.exact_g, ok ? r.fuel.optimum.exact_g : 0.0,
          ok ? 100.0 * r.fuel.gap_rel : 0.0, ok ? "true" : "false",
          JsonEscape(problem(r.fuel)).c_str(), PhasesJson(r.fuel, ok).c_str(),
          FuelAwareJson(r, ok).c_str());
      first = false;
    }
    std::fprintf(f, "\n    ]}");
  }
  std::fprintf(f, "\n  ]\n}\n");
  return std::fclose(f) == 0;
}

// Where the plan's extra fuel goes: means over the compared cases, stop-ending and free-ending
// apart, of the fuel and time accelerating / holding speed / braking and of the fuel-cut time.
void PrintFuelPhases(const std::vector<FuelRow>& rows) {
  std::printf(
      "where the fuel goes (means over the compared cases, exact model; accelerating a > %.2f, "
      "holding |a| <= %.2f, braking below; plan / fuel optimum):\n",
      reference::kPhaseAccel_mps2, reference::kPhaseAccel_mps2);
  for (const bool stop : {true, false}) {
    int count = 0;
    reference::TrajectoryFuel p, o;  // sums
    auto add = [](reference::TrajectoryFuel& sum, const reference::TrajectoryFuel& x) {
      sum.exact_g += x.exact_g;
      sum.accel_s += x.accel_s;
      sum.accel_g += x.accel_g;
      sum.hold_s += x.hold_s;
      sum.hold_g += x.hold_g;
      sum.brake_s += x.brake_s;
      sum.brake_g += x.brake_g;
      sum.fuel_cut_s += x.fuel_cut_s;
    };
    for (const FuelRow& r : rows) {
      if (!core::IsUsable(r.fuel.status) || r.plan->problem.fixed_final_speed != stop) continue;
      add(p, r.fuel.plan);
      add(o, r.fuel.optimum);
      ++count;
    }
    if (count == 0) continue;
    const double k = 1.0 / count;
    std::printf(
        "  %s-ending, %d cases: total %.2f / %.2f g; accelerating %.2f / %.2f g (%.1f / %.1f s), "
        "holding %.2f / %.2f g (%.1f / %.1f s), braking %.2f / %.2f g (%.1f / %.1f s, of it in the "
        "fuel cut %.1f / %.1f s)\n",
        stop ? "stop" : "free", count, k * p.exact_g, k * o.exact_g, k * p.accel_g, k * o.accel_g,
        k * p.accel_s, k * o.accel_s, k * p.hold_g, k * o.hold_g, k * p.hold_s, k * o.hold_s,
        k * p.brake_g, k * o.brake_g, k * p.brake_s, k * o.brake_s, k * p.fuel_cut_s,
        k * o.fuel_cut_s);
  }
}

// One case's profiles every 0.1 s (--fuel-profiles DIR): the acceleration-optimal plan, Ipopt's
// fuel optimum and the cav-fuel plan, speed, acceleration and exact MidSUV rate of each.
bool WriteFuelProfile(const std::string& path, const FuelRow& r,
                      const reference::FuelReferenceOptions& fo) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (f == nullptr) return false;
  const planner::TimingProblem& p = r.plan->problem;
  const planner::TimingSolution& plan = r.plan->timing;
  const reference::FuelComparison& c = r.fuel;
  std::fprintf(f,
               "# %s\nt_s,plan_v_mps,plan_a_mps2,plan_gps,opt_v_mps,opt_a_mps2,opt_gps,"
               "cf_v_mps,cf_a_mps2,cf_gps\n",
               r.plan->label.c_str());
  const int steps = static_cast<int>(std::ceil((p.t_final_s - p.t0_s) / 0.1));
  for (int q = 0; q <= steps; ++q) {
    const double t = std::min(p.t0_s + 0.1 * q, p.t_final_s);
    int i = 0;
    while (i < p.num_signals && t > plan.t_enter_s[i]) ++i;
    const planner::SegmentPolynomial seg = planner::SolutionSegment(p, plan, i);
    const double pv = planner::SegmentSpeed(seg, t - seg.start_time_s);
    const double pa = planner::SegmentAccel(seg, t - seg.start_time_s);
    double ov = 0.0, oa = 0.0;
    const std::vector<double>& ts = c.optimum_time_s;
    if (ts.size() >= 2) {
      std::size_t j = static_cast<std::size_t>(
          std::max<std::ptrdiff_t>(0, std::upper_bound(ts.begin(), ts.end(), t) - ts.begin() - 1));
      j = std::min(j, ts.size() - 2);
      const double h = std::max(ts[j + 1] - ts[j], 1e-12), tau = t - ts[j];
      const double u0 = c.optimum_accel_mps2[j], u1 = c.optimum_accel_mps2[j + 1];
      oa = u0 + (u1 - u0) * tau / h;
      ov = c.optimum_speed_mps[j] + u0 * tau + (u1 - u0) * tau * tau / (2.0 * h);
    }
    double cv = pv, ca = pa;
    if (r.cav_fuel_plan.tracked) {
      const planner::FuelPlanState st = planner::SampleFuelPlan(p, r.cav_fuel_plan.fuel, t);
      cv = st.speed_mps;
      ca = st.accel_mps2;
    }
    std::fprintf(f, "%.2f,%.3f,%.3f,%.4f,%.3f,%.3f,%.4f,%.3f,%.3f,%.4f\n", t, pv, pa,
                 control::FuelRate(std::max(pv, 0.0), pa, 0.0, fo.fuel), ov, oa,
                 control::FuelRate(std::max(ov, 0.0), oa, 0.0, fo.fuel), cv, ca,
                 control::FuelRate(std::max(cv, 0.0), ca, 0.0, fo.fuel));
  }
  return std::fclose(f) == 0;
}

int RunFuelReference(const std::vector<std::string>& scenarios, double period_s, int max_per_route,
                     const std::string& out_dir, const std::string& table_path,
                     const std::string& command, const planner::FuelPlanOptions& fuel_aware,
                     const std::vector<std::string>& kinds, const std::string& profiles_dir) {
  reference::FuelReferenceOptions fo;
  const reference::SmoothingError se = reference::SmoothingErrorOnGrid(
      22.2, fo.accel_min_mps2, fo.accel_max_mps2, fo.fuel, fo.smoothing);
  std::printf(
      "# Fuel-optimal reference: Ipopt, MidSUV fuel (smoothed: eps_a %.2f m/s^2, eps_f %.2f g/s, "
      "cut width "
      "%.2f m/s^2, v_c width %.2f m/s) + %.0e * integral u^2/2, K=%d, 0<=v<=v_max, "
      "%.1f<=u<=%.1f,\n",
      fo.smoothing.accel_vertex_eps_mps2, fo.smoothing.floor_eps_gps, fo.smoothing.cut_width_mps2,
      fo.smoothing.cut_speed_width_mps, fo.u2_weight, fo.intervals_per_segment, fo.accel_min_mps2,
      fo.accel_max_mps2);
  std::printf(
      "#   same windows, entering-time bounds, final time; free end speed fixed to the plan's. "
      "Ipopt starts from\n"
      "#   the plan, the fuel-aware plan and the cav-fuel plan; the optimum is the best of them "
      "(column 'from').\n"
      "#   Every trajectory's fuel integrated with the exact model (%.2f s midpoint rule).\n",
      fo.eval_step_s);
  std::printf(
      "# Smoothing error of the rate on a grid (v 0..22.2 m/s, a %.1f..%.1f): max %.3f g/s (at the "
      "switching "
      "lines), max %.4f g/s away from them, mean %.4f g/s\n",
      fo.accel_min_mps2, fo.accel_max_mps2, se.max_abs_gps, se.max_abs_away_gps, se.mean_abs_gps);
  std::printf(
      "# Fuel-aware plan (docs/planner-fuel.md E23-E31): %d virtual knot(s) per segment, %d "
      "midpoint samples per piece, coarse-to-fine compass search from the plan, at most %d "
      "evaluations\n",
      fuel_aware.splits_per_segment, fuel_aware.samples_per_segment, fuel_aware.max_evaluations);
  const control::CavOptions cav_defaults;
  std::printf(
      "# cav-fuel plan (control::RefineCavPlanForFuel, what the cav-fuel controller drives): %d "
      "evaluations at most, the departure rule; not tracked ('-'): the analytic plan drives\n",
      cav_defaults.fuel_plan.max_evaluations);
  std::vector<RecordedPlan> cases;
  for (const reference::RegressionCase& rc : reference::BuildRegressionCases()) {
    if (rc.selection.status != core::SolveStatus::kSolved) continue;
    RecordedPlan c;
    c.label = "planner-only " + rc.tuning.label;
    c.problem = rc.selection.problem;
    c.timing = planner::SolveTiming(rc.selection.problem);  // the planner's default options
    // The analytic plan as planner::Planner hands it to the controller (segments, a_FF).
    c.analytic.selection = rc.selection;
    c.analytic.timing = c.timing;
    c.analytic.source = planner::PlanSource::kTrajectory;
    c.analytic.num_segments = c.problem.num_signals + 1;
    for (int i = 0; i < c.analytic.num_segments; ++i)
      c.analytic.segments[i] = planner::SolutionSegment(c.problem, c.timing, i);
    c.cav_options = cav_defaults;
    c.step_s = core::ToSeconds(cav_defaults.control_step_ms);
    c.state = {c.problem.t0_s, c.problem.s0_m, c.problem.v0_mps};
    c.analytic.a_ff_mps2 =
        (planner::EvaluateTrajectory(c.analytic, c.state.t_s + c.step_s).v_mps - c.state.v_mps) /
        c.step_s;
    cases.push_back(std::move(c));
  }
  for (const std::string& kind : kinds) {
    for (const std::string& sc : scenarios) {
      std::vector<RecordedPlan> plans = RecordCavPlans(
          sc, period_s, out_dir + "/" + kind + "/" + std::filesystem::path(sc).stem().string(),
          kind == "cav-fuel");
      if (max_per_route > 0 && static_cast<int>(plans.size()) > max_per_route)
        plans.resize(max_per_route);
      cases.insert(cases.end(), plans.begin(), plans.end());
    }
  }
  std::printf("%-38s %2s %4s %7s %9s %9s %4s %8s %9s %8s %9s %8s %9s %9s %6s %s\n", "case", "N",
              "end", "T[s]", "plan[g]", "fuelopt[g]", "from", "gap[%]", "fuelaw[g]", "gap_fa[%]",
              "cavfuel[g]", "gap_cf[%]", "smooth_pl", "smooth_op", "it", "ipopt");
  int failed = 0, compared = 0, replay_mismatches = 0;
  double sum_gap = 0.0, max_gap = -1e300, min_gap = 1e300;
  double sum_gap_fa = 0.0, max_gap_fa = -1e300, min_gap_fa = 1e300;
  // cav-fuel's gap per group: planner-only, replans of cav runs, replans of cav-fuel runs, all.
  struct GapSum {
    int n = 0;
    double sum = 0.0, max = -1e300, sum_plan = 0.0, max_plan = -1e300;
    std::string worst;
    void Add(double cf, double plan, const std::string& label) {
      ++n;
      sum += cf;
      sum_plan += plan;
      max_plan = std::max(max_plan, plan);
      if (cf > max) {
        max = cf;
        worst = label;
      }
    }
  };
  GapSum cf_planner_only, cf_cav_runs, cf_fuel_runs, cf_all;
  const planner::FuelRateModel rate = reference::MidSuvRateModel(fo.fuel);
  std::vector<FuelRow> rows;
  for (const RecordedPlan& c : cases) {
    if (!core::IsUsable(c.timing.status)) continue;
    FuelRow row;
    row.plan = &c;
    row.fuel_plan = planner::SolveFuelTiming(c.problem, c.timing, rate, fuel_aware);
    row.cav_fuel_plan = ReplayCavFuel(c);
    // Ipopt from the plan, then from both fuel plans (a non-convex problem: the optimum is the
    // best of the three local optima, column "from").
    const reference::FuelComparison f = reference::CompareFuel(
        c.problem, c.timing, fo,
        {&row.fuel_plan, row.cav_fuel_plan.tracked ? &row.cav_fuel_plan.fuel : nullptr});
    row.fuel = f;
    row.fuel_aware = core::IsUsable(row.fuel_plan.status)
                         ? reference::FuelOfPlan(c.problem, row.fuel_plan, fo)
                         : f.plan;  // no fuel-aware plan: the acceleration-optimal one is driven
    row.fuel_aware_gap_rel = GapRel(row.fuel_aware, f);
    if (!row.cav_fuel_plan.replay_matches) {
      ++replay_mismatches;
      std::printf("    %s: the replayed cav-fuel refinement differs from the controller's\n",
                  c.label.c_str());
    }
    row.cav_fuel = row.cav_fuel_plan.tracked
                       ? reference::FuelOfPlan(c.problem, row.cav_fuel_plan.fuel, fo)
                       : f.plan;  // not tracked: cav-fuel drives the analytic plan
    row.cav_fuel_gap_rel = GapRel(row.cav_fuel, f);
    rows.push_back(row);
    const bool ok = core::IsUsable(f.status);
    char cf_gap[32];
    std::snprintf(cf_gap, sizeof cf_gap, "%8.2f%s", 100.0 * row.cav_fuel_gap_rel,
                  row.cav_fuel_plan.tracked ? "" : "-");
    static const char* const kFrom[] = {"plan", "fa", "cf"};
    std::printf(
        "%-38s %2d %4s %7.1f %9.3f %9.3f %4s %8.2f %9.3f %8.2f %9.3f %-9s %+9.4f %+9.4f %6d %s "
        "(%.2f s)%s\n",
        c.label.c_str(), c.problem.num_signals, c.problem.fixed_final_speed ? "stop" : "free",
        f.duration_s, f.plan.exact_g, f.optimum.exact_g, kFrom[std::clamp(f.optimum_start, 0, 2)],
        100.0 * f.gap_rel, row.fuel_aware.exact_g, 100.0 * row.fuel_aware_gap_rel,
        row.cav_fuel.exact_g, cf_gap, f.plan.smoothed_g - f.plan.exact_g,
        f.optimum.smoothed_g - f.optimum.exact_g, f.iterations, f.ipopt_status_name.c_str(),
        f.solve_time_s,
        (f.accel_min_used_mps2 < fo.accel_min_mps2 || f.accel_max_used_mps2 > fo.accel_max_mps2)
            ? " [accel bounds widened to the plan's range]"
            : "");
    if (!ok) {
      std::printf("    plan: v [%.3f, %.3f] m/s, a [%.3f, %.3f] m/s^2, v0 %.3f, v_max %.3f\n",
                  f.plan.min_speed_mps, f.plan.max_speed_mps, f.plan.min_accel_mps2,
                  f.plan.max_accel_mps2, c.problem.v0_mps, c.problem.v_max_mps);
      PrintProblem(c.problem);
      PrintTimes("plan", c.problem, c.timing.t_enter_s);
      ++failed;
      continue;
    }
    ++compared;
    sum_gap += f.gap_rel;
    max_gap = std::max(max_gap, f.gap_rel);
    min_gap = std::min(min_gap, f.gap_rel);
    sum_gap_fa += row.fuel_aware_gap_rel;
    max_gap_fa = std::max(max_gap_fa, row.fuel_aware_gap_rel);
    min_gap_fa = std::min(min_gap_fa, row.fuel_aware_gap_rel);
    GapSum& group = c.kind.empty()         ? cf_planner_only
                    : c.kind == "cav-fuel" ? cf_fuel_runs
                                           : cf_cav_runs;
    group.Add(row.cav_fuel_gap_rel, f.gap_rel, c.label);
    cf_all.Add(row.cav_fuel_gap_rel, f.gap_rel, c.label);
  }
  PrintFuelPhases(rows);
  if (compared > 0)
    std::printf("summary fuel: %d cases compared (%d Ipopt failures); acceleration-optimal plan above the fuel optimum: "
                "mean %+.2f%%, min %+.2f%%, max %+.2f%% (exact MidSUV model on both)\n",
                compared, failed, 100.0 * sum_gap / compared, 100.0 * min_gap, 100.0 * max_gap);
  if (compared > 0)
    std::printf(
        "summary fuel: fuel-aware plan (planner::SolveFuelTiming) above the fuel optimum: "
        "mean %+.2f%%, min %+.2f%%, max %+.2f%%\n",
        100.0 * sum_gap_fa / compared, 100.0 * min_gap_fa, 100.0 * max_gap_fa);
  const std::pair<const char*, const GapSum*> groups[] = {
      {"planner-only cases", &cf_planner_only},
      {"replans of cav runs", &cf_cav_runs},
      {"replans of cav-fuel runs", &cf_fuel_runs},
      {"all cases", &cf_all}};
  for (const auto& [name, g] : groups) {
    if (g->n == 0) continue;
    std::printf(
        "summary cav-fuel: %s (%d): cav-fuel plan above the fuel optimum mean %+.2f%%, worst "
        "%+.2f%% (%s); acceleration-optimal plan mean %+.2f%%, worst %+.2f%%\n",
        name, g->n, 100.0 * g->sum / g->n, 100.0 * g->max, g->worst.c_str(),
        100.0 * g->sum_plan / g->n, 100.0 * g->max_plan);
  }
  if (replay_mismatches > 0) {
    std::printf(
        "summary cav-fuel: %d replan(s) whose replayed refinement differs from the controller's\n",
        replay_mismatches);
    ++failed;
  }
  if (!profiles_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(profiles_dir, ec);
    for (std::size_t q = 0; q < rows.size(); ++q) {
      char name[32];
      std::snprintf(name, sizeof name, "/case%02zu.csv", q);
      if (!WriteFuelProfile(profiles_dir + name, rows[q], fo)) {
        std::fprintf(stderr, "ecovil reference: error: cannot write the fuel profile '%s%s'\n",
                     profiles_dir.c_str(), name);
        return 2;
      }
    }
    std::printf("fuel profiles written to %s/case*.csv (case order as above)\n",
                profiles_dir.c_str());
  }
  if (!table_path.empty()) {
    if (!WriteFuelTable(table_path, rows, command)) {
      std::fprintf(stderr, "ecovil reference: error: cannot write the fuel table '%s'\n",
                   table_path.c_str());
      return 2;
    }
    std::printf("fuel table written to %s\n", table_path.c_str());
  }
  return failed > 0 ? 1 : 0;
}

int CmdReference(int argc, char** argv) {
  CLI::App cli{
      "Compare the PMP planner with the Ipopt reference solutions (cost, entering times, speeds, "
      "time)."};
  int random_count = 0;
  long long seed = 1;
  bool regression = false;
  int min_signals = 1, max_signals = 6;
  int intervals = 12, constrained_intervals = 24;
  bool no_constrained = false;
  bool bounded = false;
  bool fuel = false;
  std::vector<std::string> fuel_scenarios;
  double fuel_period_s = 20.0;
  int fuel_max_per_route = 0;
  std::string fuel_out = "runs/reference_fuel";
  int cf_count = 0;
  double tolerance = 0.005;
  bool show_problem = false;
  cli.add_option("--random", random_count, "number of random feasible problems")
      ->check(CLI::Range(1, 100000));
  cli.add_option("--seed", seed, "seed of the random problems (0 .. 2147483647)")
      ->check(CLI::Range(0LL, static_cast<long long>(core::kMaxSeed)));
  cli.add_flag("--regression", regression, "the planner-only regression case, four tunings");
  cli.add_option("--min-signals", min_signals, "random problems: fewest signals")
      ->check(CLI::Range(0, 8));
  cli.add_option("--max-signals", max_signals, "random problems: most signals")
      ->check(CLI::Range(0, 8));
  cli.add_option("--intervals", intervals, "Ipopt intervals per segment (unconstrained)")
      ->check(CLI::Range(1, 1000));
  cli.add_option("--constrained-intervals", constrained_intervals,
                 "Ipopt intervals per segment (constrained)")
      ->check(CLI::Range(1, 1000));
  cli.add_flag("--no-constrained", no_constrained,
               "skip the constrained variant (speed and acceleration bounds)");
  cli.add_flag(
      "--bounded", bounded,
      "also compare the planner's exact bounded solution with Ipopt under 0 <= v <= v_max only");
  cli.add_option("--car-following", cf_count,
                 "also compare this many random car-following problems (E11)")
      ->check(CLI::Range(0, 100000));
  cli.add_flag("--show-problem", show_problem,
               "print each problem's positions, xi_min and entering-time bounds");
  cli.add_flag("--fuel", fuel,
               "fuel-optimal reference: planner-only case and CAV replans sampled from headless "
               "runs (--fuel-scenario)");
  cli.add_option("--fuel-scenario", fuel_scenarios,
                 "scenario(s) for the CAV run (default: synthetic and peachtree)");
  cli.add_option("--fuel-period", fuel_period_s,
                 "sample a replan every this many simulated seconds")
      ->check(Finite())
      ->check(CLI::PositiveNumber);
  cli.add_option("--fuel-max-per-route", fuel_max_per_route,
                 "at most this many replans per route (0 = all)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--fuel-out", fuel_out, "work directory of the headless runs")->check(OutputDir());
  std::vector<std::string> fuel_kinds = {"cav", "cav-fuel"};
  cli.add_option("--fuel-kinds", fuel_kinds,
                 "with --fuel: the ego controllers of the headless runs whose replans are compared")
      ->check(CLI::IsMember({"cav", "cav-fuel"}))
      ->delimiter(',');
  planner::FuelPlanOptions fuel_aware;
  cli.add_option("--fuel-aware-splits", fuel_aware.splits_per_segment,
                 "with --fuel: virtual knots per segment of the fuel-aware plan (E26)")
      ->check(CLI::Range(0, planner::kMaxFuelSplits));
  cli.add_option("--fuel-aware-evaluations", fuel_aware.max_evaluations,
                 "with --fuel: fuel evaluations of the fuel-aware search (E27)")
      ->check(CLI::Range(1, 10000000));
  std::string fuel_table;
  cli.add_option("--fuel-table", fuel_table,
                 "with --fuel: also write the table to this file (.json, else CSV); as "
                 "SWEEP_DIR/fuel_gap.json "
                 "tools/report.py adds it to the sweep report");
  std::string fuel_profiles;
  cli.add_option("--fuel-profiles", fuel_profiles,
                 "with --fuel: write every case's speed / acceleration / fuel-rate profile (plan, "
                 "Ipopt fuel optimum, cav-fuel plan) every 0.1 s to DIR/caseNN.csv");
  cli.add_option("--tolerance", tolerance, "accepted relative cost difference")
      ->check(Finite())
      ->check(CLI::PositiveNumber);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  if (fuel) {
    if (fuel_scenarios.empty()) fuel_scenarios = {"scenarios/synthetic.yaml", "scenarios/peachtree.yaml"};
    std::string command = "ecovil reference";
    for (int k = 1; k < argc; ++k) command += std::string(" ") + argv[k];
    return RunFuelReference(fuel_scenarios, fuel_period_s, fuel_max_per_route, fuel_out, fuel_table,
                            command, fuel_aware, fuel_kinds, fuel_profiles);
  }
  if (random_count == 0 && !regression && cf_count == 0) {
    std::fprintf(
        stderr,
        "ecovil reference: give --random N, --regression, --car-following N and/or --fuel\n");
    return 2;
  }
  if (min_signals > max_signals) {
    std::fprintf(stderr, "ecovil reference: --min-signals > --max-signals\n");
    return 2;
  }

  reference::ComparisonOptions opt;
  opt.reference.intervals_per_segment = intervals;
  opt.constrained.intervals_per_segment = constrained_intervals;
  opt.run_constrained = !no_constrained;
  opt.run_bounded = bounded;
  opt.bounded.intervals_per_segment = constrained_intervals;
  std::printf(
      "# PMP: planner::SolveTiming, peak-speed guard off (same problem as the unconstrained "
      "reference)\n");
  std::printf(
      "# Ipopt: direct transcription, K=%d (constrained K=%d) intervals per segment, continuous\n",
      intervals, constrained_intervals);
  std::printf(
      "#        piecewise-linear u, exact integration; rel diff = |J_pmp - J_ipopt| / max(J_ipopt, "
      "%.0e)\n",
      reference::kCostFloor);

  Summary sum;
  if (regression) {
    for (const reference::RegressionCase& rc : reference::BuildRegressionCases()) {
      const std::string name = "regression " + rc.tuning.label + " (r_des " +
                               std::to_string(rc.tuning.r_des).substr(0, 3) + ", dt_des " +
                               std::to_string(static_cast<int>(rc.tuning.dt_des_s)) + ", dt_fea " +
                               std::to_string(static_cast<int>(rc.tuning.dt_fea_s)) + ")";
      if (rc.selection.status != core::SolveStatus::kSolved) {
        std::printf("%s: window selector %s\n", name.c_str(),
                    std::string(core::ToString(rc.selection.status)).c_str());
        ++sum.problems;
        ++sum.failed;
        continue;
      }
      Report(name, rc.selection.problem, opt, tolerance, show_problem, sum);
    }
  }
  reference::RandomProblemOptions ro;
  ro.min_signals = min_signals;
  ro.max_signals = max_signals;
  for (int i = 0; i < random_count; ++i) {
    Report("random " + std::to_string(i) + " (seed " + std::to_string(seed) + ")",
           reference::RandomTimingProblem(static_cast<std::uint64_t>(seed), i, ro), opt, tolerance,
           show_problem, sum);
  }
  if (sum.problems > 0) {
    std::printf(
        "summary: %d problems, %d compared, %d failed; cost rel diff max %.2e mean %.2e (tolerance "
        "%.1e); "
        "max |dt_ent| %.2e s; max |dv| %.2e m/s; Ipopt/PMP time %.0fx..%.0fx\n",
        sum.problems, sum.compared, sum.failed, sum.max_rel,
        sum.compared ? sum.sum_rel / sum.compared : 0.0, tolerance, sum.max_dt_s, sum.max_dv_mps,
        sum.compared ? sum.min_ratio : 0.0, sum.max_ratio);
    if (sum.constrained > 0) {
      std::printf(
          "summary constrained: %d problems; J_constrained vs J_pmp(unconstrained) max %+.3f%% "
          "mean %+.3f%%; "
          "PMP with speed guard above constrained optimum by at most %+.3f%%\n",
          sum.constrained, 100.0 * sum.max_gap, 100.0 * sum.sum_gap / sum.constrained,
          100.0 * sum.max_guarded_gap);
    }
  }

  if (sum.bounded > 0) {
    std::vector<double> g = sum.bounded_gaps;
    std::sort(g.begin(), g.end());
    const auto q = [&](double f) {
      return g.empty() ? 0.0 : g[static_cast<std::size_t>(f * (g.size() - 1))];
    };
    std::printf(
        "summary bounded: %d problems, %d both infeasible, %d failed (mismatch, gap > %.2f%% or "
        "speed "
        "outside the bounds); bound active in %d: gap to Ipopt min %+.4f%% median %+.4f%% max "
        "%+.4f%%; "
        "over all: max %+.4f%%; max speed excess %.2e m/s\n",
        sum.bounded, sum.bounded_both_infeasible, sum.bounded_failed, 100.0 * tolerance,
        sum.bounded_active, 100.0 * (g.empty() ? 0.0 : g.front()), 100.0 * q(0.5),
        100.0 * (g.empty() ? 0.0 : g.back()), 100.0 * sum.bounded_max_gap,
        sum.bounded_max_excess_mps);
    if (sum.bounded_failed > 0) ++sum.failed;
  }

  int cf_failed = 0;
  if (cf_count > 0) {
    double max_rel = 0.0, sum_rel = 0.0, max_da = 0.0;
    for (int i = 0; i < cf_count; ++i) {
      const planner::CarFollowingProblem cp =
          reference::RandomCarFollowingProblem(static_cast<std::uint64_t>(seed), i);
      const reference::CarFollowingComparison c = reference::CompareCarFollowing(cp);
      const bool ok = core::IsUsable(c.closed_form.status) && core::IsUsable(c.ipopt.status);
      std::printf(
          "car-following %d: s0=%.1f v0=%.2f lead s=%.1f v=%.2f a=%.2f -> E13 J=%.9g v_f=%.4f "
          "a=%.4f | "
          "Ipopt J=%.9g v_f=%.4f a=%.4f (%s) rel diff %.2e, %.2f ms\n",
          i, cp.s0_m, cp.v0_mps, cp.lead_position_m, cp.lead_speed_mps, cp.lead_accel_mps2,
          c.closed_form.cost, c.closed_form.v_f_mps, c.closed_form.accel_mps2, c.ipopt.cost,
          c.ipopt.v_f_mps, c.ipopt.accel_mps2, std::string(core::ToString(c.ipopt.status)).c_str(),
          c.cost_rel_diff, c.ipopt.solve_time_s * 1e3);
      if (!ok || c.cost_rel_diff > tolerance) ++cf_failed;
      max_rel = std::max(max_rel, c.cost_rel_diff);
      sum_rel += c.cost_rel_diff;
      max_da = std::max(max_da, c.accel_diff_mps2);
    }
    std::printf(
        "summary car-following: %d problems, %d failed; cost rel diff max %.2e mean %.2e; max "
        "|da_CF| %.2e m/s^2\n",
        cf_count, cf_failed, max_rel, sum_rel / cf_count, max_da);
  }
  return (sum.failed > 0 || cf_failed > 0) ? 1 : 0;
}

const CommandRegistrar kRegistrar{
    "reference", "PMP planner vs Ipopt reference solutions (random, regression)", &CmdReference};

}  // namespace
}  // namespace ecovil::app
