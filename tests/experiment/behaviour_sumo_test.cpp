// AV and CAV hosted in real SUMO: lights, amber, a hard-braking leader, SPaT preview, range 0.

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "experiment/behaviours.h"
#include "experiment/run.h"
#include "sim/corridor.h"
#include "test_dirs.h"

namespace ecovil::experiment {
namespace {

core::Scenario Load(const std::string& name) {
  return core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

std::string Dir(const std::string& name) { return ecovil::testing::FreshTestDir("behaviour_test_" + name); }

RunResult RunQuiet(const core::Scenario& sc, const std::string& name) {
  RunOptions o;
  o.write_outputs = false;
  o.run_dir = Dir(name);
  return RunScenario(sc, o);
}

// Steps a corridor with hosted behaviours attached, calling `each` after every step.
template <typename F>
void Drive(const core::Scenario& sc, const std::string& name, F&& each,
           const std::function<void(sim::Corridor&)>& setup = {}) {
  sim::Corridor c(sc, {Dir(name), false, false});
  (void)AttachBehaviours(c, sc);
  if (setup) setup(c);
  while (!c.AllArrived() && core::ToSeconds(c.now_ms()) < sc.max_duration_s) {
    c.Step();
    each(c);
  }
}

const sim::VehicleState& Ego(const sim::Corridor& c) { return c.ego(); }

TEST(AvInSumo, StopsBeforeARedLineWithoutViolation) {
  auto sc = Load("peachtree");  // alone: reaches s1 (460 m) during its red 32..98 s
  sc.virtual_vehicles = 0;
  sc.ego_kind = core::DriverKind::kAutomated;
  double stop_pos = -1.0, cross_time = -1.0, prev_s = 0.0;
  Drive(sc, "av_red", [&](const sim::Corridor& c) {
    const auto& e = Ego(c);
    const double t = core::ToSeconds(c.now_ms());
    if (!e.present) return;
    if (t > 45.0 && t < 98.0 && e.speed_mps < 0.05 && e.s_m > 300.0) stop_pos = e.s_m;
    if (prev_s < 460.0 && e.s_m >= 460.0) cross_time = t;
    prev_s = e.s_m;
  });
  ASSERT_GT(stop_pos, 0.0) << "the AV never stood at the red s1";
  EXPECT_LT(stop_pos, 460.0);
  EXPECT_GT(stop_pos, 460.0 - 10.0) << "stopped far from the line";
  EXPECT_GE(cross_time, 98.0) << "crossed s1 before its green";
  const auto r = RunQuiet(sc, "av_red_run");
  EXPECT_EQ(r.red_violations, 0);
  EXPECT_TRUE(r.ego_reached_end);
}

// Time at which the lone ego's front crosses `line_m`.
double CrossingTime(const core::Scenario& sc, double line_m, const std::string& name) {
  double t_cross = -1.0, prev = 0.0;
  Drive(sc, name, [&](const sim::Corridor& c) {
    const auto& e = Ego(c);
    if (e.present && prev < line_m && e.s_m >= line_m && t_cross < 0) t_cross = core::ToSeconds(c.now_ms());
    if (e.present) prev = e.s_m;
  });
  return t_cross;
}

TEST(AvInSumo, ClearsAnAmberItCanClear) {
  auto sc = Load("peachtree");
  sc.virtual_vehicles = 0;
  sc.ego_kind = core::DriverKind::kAutomated;
  // Probe: s1 green for the whole approach.
  auto probe = sc;
  probe.signals[0] = {"s1", 460.0, 520.0, 500.0, 3.0, 17.0, 0.0};
  const double arrival = CrossingTime(probe, 460.0, "av_amber_probe");
  ASSERT_GT(arrival, 40.0);
  // Amber begins 1.0 s before that arrival: v * 3 s of amber left covers the ~17 m to the line.
  sc.signals[0] = {"s1", 460.0, 95.0, 26.0, 3.0, 66.0, arrival - 1.0 - 26.0};
  double min_speed = 1e9, prev = 0.0, cross = -1.0;
  Drive(sc, "av_amber", [&](const sim::Corridor& c) {
    const auto& e = Ego(c);
    if (!e.present) return;
    if (e.s_m > 400.0 && e.s_m < 470.0) min_speed = std::min(min_speed, e.speed_mps);
    if (prev < 460.0 && e.s_m >= 460.0) cross = core::ToSeconds(c.now_ms());
    prev = e.s_m;
  });
  EXPECT_NEAR(cross, arrival, 0.5) << "the AV did not carry on through the amber";
  EXPECT_GT(min_speed, 10.0) << "the AV braked for a clearable amber";
  EXPECT_LT(cross, arrival - 1.0 + 3.0) << "crossed after the amber ended";
  const auto r = RunQuiet(sc, "av_amber_run");
  EXPECT_EQ(r.red_violations, 0);
}

// A leader that cruises, then brakes at the limit to a standstill, then goes again.
class HardBrakingLeader final : public sim::HostedBehaviour {
 public:
  double CommandAccel(const sim::BehaviourInput& in) override {
    const double t = core::ToSeconds(in.now_ms);
    const double v = in.self->speed_mps;
    if (t >= 45.0 && t < 55.0) return -std::min(4.5, v / in.step_s);  // brake hard, then stand
    return v < 14.0 ? 2.0 : 0.0;
  }
};

TEST(AvInSumo, FollowsAHardBrakingLeaderWithoutCollision) {
  auto sc = Load("synthetic");  // s1 is green from 97 s: the braking happens between signals
  sc.virtual_vehicles = 1;
  sc.ego_kind = core::DriverKind::kAutomated;
  double min_gap = 1e9;
  int collisions = 0;
  bool leader_stopped = false;
  Drive(
      sc, "av_brake",
      [&](const sim::Corridor& c) {
        const auto& e = Ego(c);
        const auto& l = c.vehicles()[0];
        collisions += c.collisions_this_step();
        const double t = core::ToSeconds(c.now_ms());
        if (l.present && t > 50.0 && t < 55.0 && l.speed_mps < 0.1) leader_stopped = true;
        if (e.present && l.present && t < 80.0) min_gap = std::min(min_gap, l.s_m - sc.vehicle_length_m - e.s_m);
      },
      [](sim::Corridor& c) { c.SetBehaviour("1", std::make_unique<HardBrakingLeader>()); });
  EXPECT_TRUE(leader_stopped);
  EXPECT_EQ(collisions, 0);
  EXPECT_GT(min_gap, 0.5) << "the AV came within " << min_gap << " m of the braking leader";
}

class CavOnRoute : public ::testing::TestWithParam<std::tuple<std::string, double>> {};

TEST_P(CavOnRoute, PassesEverySignalWithoutAStopWhenAlone) {
  auto sc = Load(std::get<0>(GetParam()));
  sc.virtual_vehicles = 0;
  sc.ego_kind = core::DriverKind::kConnectedAutomated;
  sc.v2i_range_m = std::get<1>(GetParam());
  const auto r = RunQuiet(sc, "cav_alone");
  EXPECT_TRUE(r.ego_reached_end);
  EXPECT_EQ(r.ego().stops, 0);
  EXPECT_EQ(r.red_violations, 0);
  EXPECT_EQ(r.ego().signal_crossings.size(), sc.signals.size() + 1);
}

TEST_P(CavOnRoute, NeverRunsARedBehindHumanTraffic) {
  for (std::uint32_t seed : {1u, 2u, 3u}) {
    auto sc = Load(std::get<0>(GetParam()));
    sc.seed = seed;
    sc.ego_kind = core::DriverKind::kConnectedAutomated;
    sc.v2i_range_m = std::get<1>(GetParam());
    const auto r = RunQuiet(sc, "cav_traffic");
    EXPECT_EQ(r.red_violations, 0) << "seed " << seed;
    EXPECT_EQ(r.collisions, 0) << "seed " << seed;
    EXPECT_TRUE(r.ego_reached_end) << "seed " << seed;
  }
}

TEST_P(CavOnRoute, PartialVirtualCavsKeepTheRunIntact) {
  auto sc = Load(std::get<0>(GetParam()));
  sc.automated_ids = {1, 11};
  sc.v2i_range_m = std::get<1>(GetParam());
  const auto r = RunQuiet(sc, "partial");
  EXPECT_EQ(r.vehicles[0].kind, core::DriverKind::kConnectedAutomated);
  EXPECT_EQ(r.red_violations, 0);
  EXPECT_EQ(r.collisions, 0);
  for (const auto& v : r.vehicles) EXPECT_TRUE(v.window_complete) << v.id;
}

INSTANTIATE_TEST_SUITE_P(RoutesAndRanges, CavOnRoute,
                         ::testing::Combine(::testing::Values("peachtree", "synthetic"), ::testing::Values(300.0, 1200.0)));

TEST(CavInSumo, BehavesAsTheAvAtRangeZero) {
  for (const char* route : {"peachtree", "synthetic"}) {
    auto sc = Load(route);
    sc.v2i_range_m = 0.0;
    sc.ego_kind = core::DriverKind::kAutomated;
    const auto av = RunQuiet(sc, "range0_av");
    sc.ego_kind = core::DriverKind::kConnectedAutomated;
    const auto cav = RunQuiet(sc, "range0_cav");
    EXPECT_DOUBLE_EQ(cav.ego().fuel_midsuv_g, av.ego().fuel_midsuv_g) << route;
    EXPECT_DOUBLE_EQ(cav.ego().travel_time_s, av.ego().travel_time_s) << route;
  }
}

TEST(CavInSumo, SavesFuelAgainstTheHumanEgoOnAnEmptyCorridor) {
  auto sc = Load("peachtree");
  sc.virtual_vehicles = 0;
  const auto hv = RunQuiet(sc, "empty_hv");
  sc.ego_kind = core::DriverKind::kConnectedAutomated;
  const auto cav = RunQuiet(sc, "empty_cav");
  EXPECT_LT(cav.ego().fuel_midsuv_g, hv.ego().fuel_midsuv_g);
  EXPECT_LT(cav.ego().stops, std::max(1, hv.ego().stops));
}

// What `ecovil reference --fuel` records through: the wrapper gets the behaviour built for each
// hosted vehicle, the wrapped one drives, and the run's controller statistics are those of the
// behaviour inside it. Before the wrapper existed the recorder replaced the ego's behaviour after
// AttachBehaviours, and the statistics read the destroyed one (a use after free, which ended the
// command with std::bad_array_new_length on some heap layouts).
class CountingWrapper final : public sim::HostedBehaviour {
 public:
  CountingWrapper(std::unique_ptr<ControllerBehaviour> inner, int* calls)
      : inner_(std::move(inner)), calls_(calls) {}
  double CommandAccel(const sim::BehaviourInput& in) override {
    ++*calls_;
    return inner_->CommandAccel(in);
  }

 private:
  std::unique_ptr<ControllerBehaviour> inner_;
  int* calls_;
};

TEST(HostedBehaviours, AWrappedBehaviourDrivesTheVehicleAndKeepsItsStatistics) {
  auto sc = Load("peachtree");
  sc.automated_ids = {1};
  sc.ego_kind = core::DriverKind::kConnectedAutomated;
  int ego_calls = 0;
  std::vector<std::string> offered;
  RunOptions o;
  o.write_outputs = false;
  o.run_dir = Dir("wrapped");
  o.wrap_behaviour =
      [&](const HostedVehicle& v,
          std::unique_ptr<ControllerBehaviour> built) -> std::unique_ptr<sim::HostedBehaviour> {
    offered.push_back(v.id);
    if (v.id != sim::kEgoId) return built;
    return std::make_unique<CountingWrapper>(std::move(built), &ego_calls);
  };
  const RunResult wrapped = RunScenario(sc, o);
  const RunResult plain = RunQuiet(sc, "unwrapped");
  EXPECT_EQ(offered, (std::vector<std::string>{"1", sim::kEgoId}));
  EXPECT_DOUBLE_EQ(wrapped.ego().fuel_midsuv_g, plain.ego().fuel_midsuv_g);
  EXPECT_DOUBLE_EQ(wrapped.ego().travel_time_s, plain.ego().travel_time_s);
  ASSERT_EQ(wrapped.controllers.size(), 2U);
  const ControllerStats& ego = wrapped.controllers.back();
  EXPECT_EQ(ego.id, sim::kEgoId);
  EXPECT_GT(ego_calls, 1000);
  EXPECT_EQ(ego.step_wall_us.size(), static_cast<std::size_t>(ego_calls));
  EXPECT_EQ(ego.fallback_steps, plain.controllers.back().fallback_steps);
  EXPECT_EQ(ego.best_effort_steps, plain.controllers.back().best_effort_steps);
}

TEST(HostedBehaviours, AWrapperThatReturnsNothingIsAnErrorNamingTheVehicle) {
  auto sc = Load("peachtree");
  sc.virtual_vehicles = 0;
  sc.ego_kind = core::DriverKind::kAutomated;
  RunOptions o;
  o.write_outputs = false;
  o.run_dir = Dir("wrapped_null");
  o.wrap_behaviour = [](const HostedVehicle&, std::unique_ptr<ControllerBehaviour>)
      -> std::unique_ptr<sim::HostedBehaviour> { return nullptr; };
  try {
    (void)RunScenario(sc, o);
    FAIL() << "a null behaviour was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(std::string("'") + sim::kEgoId + "'"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace ecovil::experiment
