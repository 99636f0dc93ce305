#include "sim/spat.h"

#include <gtest/gtest.h>

namespace ecovil::sim {
namespace {

using core::LightState;

// Peachtree signal 1: 26 G, 3 y, 66 r (cycle 95), green onsets 3, 98, 193 s.
const std::vector<ProgramPhase> kS1 = {
    {26'000, LightState::kGreen}, {3'000, LightState::kAmber}, {66'000, LightState::kRed}};

TEST(BuildSpat, InRedListsTheNextThreeWindows) {
  // t = 40: red since 32 (3 + 29), phase 2 ends at 98.
  const SignalSpat s = BuildSpat(kS1, 2, 98'000, 40'000);
  EXPECT_EQ(s.state, LightState::kRed);
  EXPECT_EQ(s.state_start_ms, 32'000);
  EXPECT_EQ(s.next_change_ms, 98'000);
  EXPECT_EQ(s.cycle_ms, 95'000);
  EXPECT_DOUBLE_EQ(s.TimeToChangeS(40'000), 58.0);
  ASSERT_GE(s.num_windows, 3);
  EXPECT_EQ(s.windows[0].start_ms, 98'000);
  EXPECT_EQ(s.windows[0].end_ms, 98'000 + 29'000);
  EXPECT_EQ(s.windows[1].start_ms, 193'000);
  EXPECT_EQ(s.windows[2].start_ms, 288'000);
}

TEST(BuildSpat, InGreenTheCurrentWindowComesFirst) {
  const SignalSpat s = BuildSpat(kS1, 0, 29'000, 10'000);  // green 3..29
  EXPECT_EQ(s.state, LightState::kGreen);
  EXPECT_EQ(s.state_start_ms, 3'000);
  EXPECT_EQ(s.next_change_ms, 29'000);
  EXPECT_EQ(s.windows[0].start_ms, 3'000);
  EXPECT_EQ(s.windows[0].end_ms, 32'000);
  EXPECT_EQ(s.windows[1].start_ms, 98'000);
}

TEST(BuildSpat, InAmberTheWindowStartsAtItsGreenOnset) {
  const SignalSpat s = BuildSpat(kS1, 1, 32'000, 30'000);
  EXPECT_EQ(s.state, LightState::kAmber);
  EXPECT_EQ(s.state_start_ms, 29'000);
  EXPECT_EQ(s.windows[0].start_ms, 3'000);
  EXPECT_EQ(s.windows[0].end_ms, 32'000);
}

TEST(BuildSpat, MergesConsecutivePhasesOfTheSameState) {
  // SUMO's 'G' and 'g' are both green (core::LightStateFromSumo).
  const std::vector<ProgramPhase> split = {{10'000, core::LightStateFromSumo('G')},
                                           {16'000, core::LightStateFromSumo('g')},
                                           {3'000, core::LightStateFromSumo('y')},
                                           {30'000, core::LightStateFromSumo('r')},
                                           {36'000, core::LightStateFromSumo('r')}};
  const SignalSpat s = BuildSpat(split, 3, 59'000, 40'000);  // red 29..95 over two phases
  EXPECT_EQ(s.state, LightState::kRed);
  EXPECT_EQ(s.state_start_ms, 29'000);
  EXPECT_EQ(s.next_change_ms, 95'000);
  EXPECT_EQ(s.windows[0].start_ms, 95'000);
  EXPECT_EQ(s.windows[0].end_ms, 124'000);
}

TEST(BuildSpat, KeepsMillisecondsOfAFractionalProgramme) {
  // 20 Hz switch times: the windows are SUMO's own milliseconds, no seconds round-off.
  const std::vector<ProgramPhase> p = {
      {26'050, LightState::kGreen}, {3'000, LightState::kAmber}, {65'950, LightState::kRed}};
  const SignalSpat s = BuildSpat(p, 2, 95'000, 40'050);
  EXPECT_EQ(s.windows[0].start_ms, 95'000);
  EXPECT_EQ(s.windows[0].end_ms, 124'050);
  EXPECT_EQ(s.windows[1].start_ms, 190'000);
}

TEST(BuildSpat, BadPhaseIndexGivesNoWindows) {
  const SignalSpat s = BuildSpat(kS1, 7, 10'000, 0);
  EXPECT_EQ(s.num_windows, 0);
}

TEST(LightStateFromSumo, MapsEverySumoStateCharacter) {
  EXPECT_EQ(core::LightStateFromSumo('G'), LightState::kGreen);
  EXPECT_EQ(core::LightStateFromSumo('g'), LightState::kGreen);
  EXPECT_EQ(core::LightStateFromSumo('y'), LightState::kAmber);
  EXPECT_EQ(core::LightStateFromSumo('Y'), LightState::kAmber);
  for (char c : {'r', 'u', 's', 'o', 'O', '?'})
    EXPECT_EQ(core::LightStateFromSumo(c), LightState::kRed) << c;
}

}  // namespace
}  // namespace ecovil::sim
