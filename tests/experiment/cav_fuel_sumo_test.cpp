// cav-fuel in real SUMO (issue 22): a short Peachtree run with the fuel-aware CAV ego behind three
// humans completes with no collision and no red-light violation, its replans drive the refined
// plan, and the ego's vType is the kind's own.

#include <gtest/gtest.h>
#include <time.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "control/cav_controller.h"
#include "experiment/run.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

// Per replan of the ego: thread CPU time of the step [us] and E23 evaluations (CPU time, not wall
// time: the measurement should not count the time the process is descheduled on a busy machine).
struct ReplanCost {
  std::vector<double> cpu_us;
  std::vector<int> evaluations;
};

double ThreadCpuUs() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return 1e6 * static_cast<double>(ts.tv_sec) + 1e-3 * static_cast<double>(ts.tv_nsec);
}

// Forwards to the built behaviour and keeps the CAV's fuel counters and the cost of each replan
// (the corridor owns and destroys the behaviour when the run ends).
class CountingBehaviour final : public sim::HostedBehaviour {
 public:
  CountingBehaviour(std::unique_ptr<ControllerBehaviour> inner, control::CavFuelCounts* counts,
                    ReplanCost* cost)
      : inner_(std::move(inner)), counts_(counts), cost_(cost) {}
  double CommandAccel(const sim::BehaviourInput& in) override {
    const double t0 = ThreadCpuUs();
    const double a = inner_->CommandAccel(in);
    const double t1 = ThreadCpuUs();
    if (const auto* cav = dynamic_cast<const control::CavController*>(&inner_->controller())) {
      const control::CavFuelCounts& c = cav->fuel_counts();
      if (c.tracked + c.fallbacks + c.not_refined >
          counts_->tracked + counts_->fallbacks + counts_->not_refined) {
        cost_->cpu_us.push_back(t1 - t0);
        cost_->evaluations.push_back(c.evaluations - counts_->evaluations);
      }
      *counts_ = c;
    }
    return a;
  }

 private:
  std::unique_ptr<ControllerBehaviour> inner_;
  control::CavFuelCounts* counts_;
  ReplanCost* cost_;
};

struct EgoRun {
  RunResult result;
  control::CavFuelCounts counts;
  ReplanCost cost;
};

EgoRun RunEgo(const std::string& scenario, const std::vector<std::string>& overrides,
              const std::string& dir) {
  const core::Scenario sc =
      core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/" + scenario, overrides);
  RunOptions opt;
  opt.run_dir = ecovil::testing::FreshTestDir(dir);
  opt.plot = false;
  EgoRun run;
  opt.wrap_behaviour =
      [&run](const HostedVehicle& v,
             std::unique_ptr<ControllerBehaviour> b) -> std::unique_ptr<sim::HostedBehaviour> {
    if (v.id != sim::kEgoId) return b;
    return std::make_unique<CountingBehaviour>(std::move(b), &run.counts, &run.cost);
  };
  run.result = RunScenario(sc, opt);
  return run;
}

template <typename T>
double Quantile(std::vector<T> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return static_cast<double>(v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))]);
}

void PrintCost(const char* what, const EgoRun& r) {
  std::printf(
      "%s: %zu replans, CPU per replan median %.0f us, p99 %.0f us, max %.0f us; E23 evaluations "
      "median %.0f, p99 %.0f, max %.0f; tracked %d, fallbacks %d, not refined %d\n",
      what, r.cost.cpu_us.size(), Quantile(r.cost.cpu_us, 0.5), Quantile(r.cost.cpu_us, 0.99),
      Quantile(r.cost.cpu_us, 1.0), Quantile(r.cost.evaluations, 0.5),
      Quantile(r.cost.evaluations, 0.99), Quantile(r.cost.evaluations, 1.0), r.counts.tracked,
      r.counts.fallbacks, r.counts.not_refined);
  const auto worst = std::max_element(r.cost.cpu_us.begin(), r.cost.cpu_us.end());
  if (worst != r.cost.cpu_us.end()) {
    const auto i = static_cast<std::size_t>(worst - r.cost.cpu_us.begin());
    std::printf("  the costliest replan: #%zu, %d evaluations\n", i, r.cost.evaluations[i]);
  }
}

TEST(CavFuelInSumo, ShortPeachtreeRunHasNoCollisionNoRedViolationAndTracksTheRefinedPlan) {
  const EgoRun run = RunEgo(
      "peachtree.yaml",
      {"traffic.ego_controller=cav-fuel", "traffic.virtual_vehicles=3", "traffic.automated_ids=[]"},
      "cav_fuel_sumo_test");
  const RunResult& r = run.result;
  std::printf("cav-fuel ego: %.1f s simulated, fuel %.2f g, tt %.1f s\n", r.simulated_s,
              r.ego().fuel_midsuv_g, r.ego().travel_time_s);
  PrintCost("peachtree, 3 humans", run);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.red_violations, 0);
  EXPECT_TRUE(r.ego_reached_end);
  EXPECT_GT(run.counts.tracked, 100);
  EXPECT_GT(run.counts.evaluations, run.counts.tracked);  // the search ran, not just the start
  // The cap bounds every replan's search (CavFuelPlanOptions).
  EXPECT_LE(Quantile(run.cost.evaluations, 1.0), control::kCavFuelMaxEvaluations);
  // The ego is a hosted cav-fuel controller, and SUMO knows the kind's vType.
  ASSERT_FALSE(r.controllers.empty());
  EXPECT_EQ(r.controllers.back().kind, core::DriverKind::kConnectedAutomatedFuel);
  EXPECT_NE(ecovil::testing::ReadText(r.run_dir + "/tripinfo.xml").find("vType=\"cav-fuel\""),
            std::string::npos);
}

// The per-replan cost on both full corridors (docs/controllers.md "cav-fuel"); a measurement, not a
// check (~10 s): cav_fuel_sumo_test --gtest_also_run_disabled_tests --gtest_filter='*Cost*'
TEST(CavFuelInSumo, DISABLED_ReplanCostOnBothCorridors) {
  for (const char* route : {"peachtree", "synthetic"}) {
    for (int seed = 1; seed <= 5; ++seed) {
      const EgoRun run = RunEgo(std::string(route) + ".yaml",
                                {"traffic.ego_controller=cav-fuel", "seed=" + std::to_string(seed)},
                                std::string("cav_fuel_cost_") + route);
      PrintCost((std::string(route) + " seed " + std::to_string(seed)).c_str(), run);
    }
  }
}

}  // namespace
}  // namespace ecovil::experiment
