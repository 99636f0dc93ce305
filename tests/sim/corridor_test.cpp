// Real SUMO: the generated network, its signal programs, SPaT, the queue and the stop sign.

#include "sim/corridor.h"

#include <gtest/gtest.h>

#include "test_dirs.h"
#include <libsumo/libsumo.h>

#include <algorithm>
#include <filesystem>

#include "core/scenario.h"

namespace ecovil::sim {
namespace {

core::Scenario Load(const std::string& name) {
  return core::LoadScenario(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
}

std::string WorkDir(const std::string& name) { return ecovil::testing::FreshTestDir("corridor_test_" + name); }

class CorridorOnRoute : public ::testing::TestWithParam<std::string> {};

TEST_P(CorridorOnRoute, StopLinesSitAtTheStatedPositions) {
  const auto sc = Load(GetParam());
  Corridor c(sc, {WorkDir(GetParam() + "_lines"), false, false});
  for (const auto& s : sc.AllSignals()) {
    const auto lanes = libsumo::TrafficLight::getControlledLanes(s.id);
    ASSERT_EQ(lanes.size(), 1u) << s.id;
    const auto shape = libsumo::Lane::getShape(lanes[0]);
    EXPECT_NEAR(shape.value.back().x, s.position_m, 0.05) << s.id;
  }
}

TEST_P(CorridorOnRoute, SignalProgramsFollowTheTimingTableAtEveryStep) {
  const auto sc = Load(GetParam());
  Corridor c(sc, {WorkDir(GetParam() + "_programs"), false, false});
  const auto specs = sc.AllSignals();
  int checked = 0;
  for (int k = 0; k < 3000; ++k) {  // 300 s, more than three cycles of every signal
    const double t = core::ToSeconds(c.now_ms());
    for (const auto& s : specs) {
      // Skip the instants of a switch, where rounding decides the side.
      const double into = t - s.CycleStartAt(t);
      if (into < 1e-6 || std::abs(into - s.green_s) < 1e-6 || std::abs(into - s.green_s - s.amber_s) < 1e-6) continue;
      const std::string state = libsumo::TrafficLight::getRedYellowGreenState(s.id);
      ASSERT_EQ(core::LightStateFromSumo(state.at(0)), s.StateAt(t)) << s.id << " at t = " << t;
      ++checked;
    }
    c.Step();
  }
  EXPECT_GT(checked, 10000);
}

TEST_P(CorridorOnRoute, SpatMatchesTheTimingTable) {
  const auto sc = Load(GetParam());
  Corridor c(sc, {WorkDir(GetParam() + "_spat"), false, false});
  const auto specs = sc.AllSignals();
  for (int k = 0; k < 2500; ++k) {
    c.Step();
    const double t = core::ToSeconds(c.now_ms());
    ASSERT_EQ(c.spat().size(), specs.size());
    for (std::size_t i = 0; i < specs.size(); ++i) {
      const auto& s = specs[i];
      const auto& p = c.spat()[i];
      const double into = t - s.CycleStartAt(t);
      if (into < 1e-6 || std::abs(into - s.green_s) < 1e-6 || std::abs(into - s.green_s - s.amber_s) < 1e-6) continue;
      ASSERT_EQ(p.id, s.id);
      ASSERT_EQ(p.state, s.StateAt(t)) << s.id << " t=" << t;
      ASSERT_GE(p.num_windows, 3) << s.id;
      // The first window is the current one in green/amber, else the next one.
      const double first =
          p.state == core::LightState::kRed ? s.CycleStartAt(t) + s.cycle_s : s.CycleStartAt(t);
      for (int w = 0; w < 3; ++w) {
        EXPECT_NEAR(core::ToSeconds(p.windows[w].start_ms), first + w * s.cycle_s, 1e-6)
            << s.id << " t=" << t << " w=" << w;
        EXPECT_NEAR(core::ToSeconds(p.windows[w].end_ms - p.windows[w].start_ms),
                    s.green_s + s.amber_s, 1e-6);
      }
      const double change =
          s.CycleStartAt(t) + (p.state == core::LightState::kGreen   ? s.green_s
                               : p.state == core::LightState::kAmber ? s.green_s + s.amber_s
                                                                     : s.cycle_s);
      EXPECT_NEAR(core::ToSeconds(p.next_change_ms), change, 1e-6) << s.id << " t=" << t;
    }
  }
}

TEST_P(CorridorOnRoute, QueueFormsAtTheRedStartSignal) {
  const auto sc = Load(GetParam());
  Corridor c(sc, {WorkDir(GetParam() + "_queue"), false, false});
  const double green = sc.StartGreenTime();
  while (core::ToSeconds(c.now_ms()) < green - 0.5) c.Step();
  const auto& v = c.vehicles();
  ASSERT_EQ(v.size(), 14u);
  for (const auto& x : v) {
    ASSERT_TRUE(x.present) << x.id;
    EXPECT_LT(x.speed_mps, 0.1) << x.id << " still moving before green";
    EXPECT_LT(x.s_m, sc.start_signal.position_m) << x.id << " passed the red start signal";
  }
  // Vehicle 1 waits at the line (SUMO stops about 1 m before it); the others close up behind.
  EXPECT_GT(v[0].s_m, sc.start_signal.position_m - 3.0);
  for (std::size_t i = 1; i < v.size(); ++i) {
    const double spacing = v[i - 1].s_m - v[i].s_m;
    EXPECT_GT(spacing, sc.vehicle_length_m) << v[i].id;
    EXPECT_LT(spacing, sc.vehicle_length_m + 4.0) << v[i].id << " did not close up";
  }
  // After green the front of the queue discharges.
  while (core::ToSeconds(c.now_ms()) < green + 10.0) c.Step();
  EXPECT_GT(c.vehicles()[0].s_m, sc.start_signal.position_m);
}

TEST_P(CorridorOnRoute, TheStringStopsAtTheStopSign) {
  const auto sc = Load(GetParam());
  Corridor c(sc, {WorkDir(GetParam() + "_stop"), false, false});
  const std::size_t n = c.vehicles().size();
  std::vector<double> min_speed_near_stop(n, 1e9);
  while (!c.AllArrived() && core::ToSeconds(c.now_ms()) < sc.max_duration_s) {
    c.Step();
    for (std::size_t i = 0; i < n; ++i) {
      const auto& v = c.vehicles()[i];
      if (v.present && v.s_m > sc.stop_sign_m - 15.0 && v.s_m <= sc.stop_sign_m + 0.5) {
        min_speed_near_stop[i] = std::min(min_speed_near_stop[i], v.speed_mps);
      }
    }
  }
  EXPECT_TRUE(c.AllArrived());
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_LT(min_speed_near_stop[i], 0.1) << c.vehicles()[i].id << " rolled through the stop sign";
  }
}

INSTANTIATE_TEST_SUITE_P(Routes, CorridorOnRoute, ::testing::Values("peachtree", "synthetic"));

TEST(Corridor, UnknownVehicleForBehaviourIsAnError) {
  const auto sc = Load("peachtree");
  Corridor c(sc, {WorkDir("behaviour"), false, false});
  EXPECT_THROW(c.SetBehaviour("nobody", nullptr), std::invalid_argument);
}

}  // namespace
}  // namespace ecovil::sim
