// cav-fuel in real SUMO (issue 22): a short Peachtree run with the fuel-aware CAV ego behind three
// humans completes with no collision and no red-light violation, its replans drive the refined
// plan, and the ego's vType is the kind's own.

#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "control/cav_controller.h"
#include "experiment/run.h"
#include "test_dirs.h"
#include "testing/text.h"

namespace ecovil::experiment {
namespace {

// Forwards to the built behaviour and keeps the CAV's fuel counters after each step (the corridor
// owns and destroys the behaviour when the run ends).
class CountingBehaviour final : public sim::HostedBehaviour {
 public:
  CountingBehaviour(std::unique_ptr<ControllerBehaviour> inner, control::CavFuelCounts* counts)
      : inner_(std::move(inner)), counts_(counts) {}
  double CommandAccel(const sim::BehaviourInput& in) override {
    const double a = inner_->CommandAccel(in);
    if (const auto* cav = dynamic_cast<const control::CavController*>(&inner_->controller()))
      *counts_ = cav->fuel_counts();
    return a;
  }

 private:
  std::unique_ptr<ControllerBehaviour> inner_;
  control::CavFuelCounts* counts_;
};

TEST(CavFuelInSumo, ShortPeachtreeRunHasNoCollisionNoRedViolationAndTracksTheRefinedPlan) {
  const core::Scenario sc =
      core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml",
                         {"traffic.ego_controller=cav-fuel", "traffic.virtual_vehicles=3",
                          "traffic.automated_ids=[]"});
  ASSERT_EQ(sc.ego_kind, core::DriverKind::kConnectedAutomatedFuel);
  RunOptions opt;
  opt.run_dir = ecovil::testing::FreshTestDir("cav_fuel_sumo_test");
  opt.plot = false;
  control::CavFuelCounts counts;
  opt.wrap_behaviour =
      [&counts](const HostedVehicle& v,
                std::unique_ptr<ControllerBehaviour> b) -> std::unique_ptr<sim::HostedBehaviour> {
    if (v.id != sim::kEgoId) return b;
    return std::make_unique<CountingBehaviour>(std::move(b), &counts);
  };
  const RunResult r = RunScenario(sc, opt);
  std::printf(
      "cav-fuel ego: %.1f s simulated, fuel %.2f g, tt %.1f s; replans tracked %d, "
      "fallbacks %d, not refined %d, %d E23 evaluations\n",
      r.simulated_s, r.ego().fuel_midsuv_g, r.ego().travel_time_s, counts.tracked, counts.fallbacks,
      counts.not_refined, counts.evaluations);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_EQ(r.red_violations, 0);
  EXPECT_TRUE(r.ego_reached_end);
  EXPECT_GT(counts.tracked, 100);
  EXPECT_GT(counts.evaluations, counts.tracked);  // the search ran, not just the start plan
  // The ego is a hosted cav-fuel controller, and SUMO knows the kind's vType.
  ASSERT_FALSE(r.controllers.empty());
  EXPECT_EQ(r.controllers.back().kind, core::DriverKind::kConnectedAutomatedFuel);
  EXPECT_NE(ecovil::testing::ReadText(opt.run_dir + "/tripinfo.xml").find("vType=\"cav-fuel\""),
            std::string::npos);
}

}  // namespace
}  // namespace ecovil::experiment
