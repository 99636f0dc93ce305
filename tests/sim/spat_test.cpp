#include "sim/spat.h"

#include <gtest/gtest.h>

#include <tuple>

namespace ecovil::sim {
namespace {

using core::LightState;
using core::SimTimeMs;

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

void ExpectSameSpat(const SignalSpat& a, const SignalSpat& b) {
  EXPECT_EQ(a.state, b.state);
  EXPECT_EQ(a.state_start_ms, b.state_start_ms);
  EXPECT_EQ(a.next_change_ms, b.next_change_ms);
  EXPECT_EQ(a.next_change_max_ms, b.next_change_max_ms);
  EXPECT_EQ(a.actuated, b.actuated);
  EXPECT_EQ(a.cycle_ms, b.cycle_ms);
  EXPECT_EQ(a.num_windows, b.num_windows);
  EXPECT_EQ(a.windows, b.windows);
}

TEST(BuildSpat, FixedTimeGivesSingleValuedBoundsWhateverTheMinMaxSpelling) {
  // min = max = duration spelled out, and the phase start given, is the fixed-time SPaT.
  std::vector<ProgramPhase> spelled = kS1;
  for (auto& p : spelled) p.min_duration_ms = p.max_duration_ms = p.duration_ms;
  for (const auto& [phase, next_switch, now] :
       {std::tuple{2, 98'000, 40'000}, {0, 29'000, 10'000}, {1, 32'000, 30'000}}) {
    const SignalSpat plain = BuildSpat(kS1, phase, next_switch, now);
    const SimTimeMs phase_start = next_switch - kS1[phase].duration_ms;
    ExpectSameSpat(BuildSpat(spelled, phase, next_switch, now), plain);
    ExpectSameSpat(BuildSpat(spelled, phase, next_switch, now, 3, phase_start), plain);
    EXPECT_FALSE(plain.actuated);
    EXPECT_EQ(plain.next_change_max_ms, plain.next_change_ms);
    EXPECT_EQ(plain.cycle_ms, 95'000);
    for (int w = 0; w < plain.num_windows; ++w) {
      EXPECT_EQ(plain.windows[w].latest_start_ms, plain.windows[w].start_ms);
      EXPECT_EQ(plain.windows[w].max_end_ms, plain.windows[w].end_ms);
      EXPECT_TRUE(plain.windows[w].IsFixed());
    }
  }
}

TEST(BuildSpat, TwoValueGreenWindowIsAFixedWindow) {
  const core::GreenWindow w{10'000, 40'000};
  EXPECT_EQ(w.latest_start_ms, 10'000);
  EXPECT_EQ(w.max_end_ms, 40'000);
  EXPECT_TRUE(w.IsFixed());
  EXPECT_TRUE(w.HasGuaranteedPart());
}

// An actuated main-street green (minDur 10, maxDur 40), then 3 s amber and a fixed 50 s red.
const std::vector<ProgramPhase> kActuatedGreen = {{20'000, LightState::kGreen, 10'000, 40'000},
                                                  {3'000, LightState::kAmber},
                                                  {50'000, LightState::kRed}};

TEST(BuildSpat, ActuatedGreenNowEndsBetweenMinAndMaxDuration) {
  // Green since 100 s, now 105 s: it ends in [100 + 10, 100 + 40].
  const SignalSpat s = BuildSpat(kActuatedGreen, 0, 120'000, 105'000, 3, 100'000);
  EXPECT_TRUE(s.actuated);
  EXPECT_EQ(s.cycle_ms, 0);  // not periodic
  EXPECT_EQ(s.state, LightState::kGreen);
  EXPECT_EQ(s.state_start_ms, 100'000);
  EXPECT_EQ(s.next_change_ms, 110'000);
  EXPECT_EQ(s.next_change_max_ms, 140'000);
  ASSERT_GE(s.num_windows, 2);
  // The window in progress: its onset is past (one value), its end is a range.
  EXPECT_EQ(s.windows[0].start_ms, 100'000);
  EXPECT_EQ(s.windows[0].latest_start_ms, 100'000);
  EXPECT_EQ(s.windows[0].end_ms, 113'000);
  EXPECT_EQ(s.windows[0].max_end_ms, 143'000);
  EXPECT_TRUE(s.windows[0].HasGuaranteedPart());
  // After minDur the controller may end the green at any step: the earliest end is now.
  const SignalSpat late = BuildSpat(kActuatedGreen, 0, 120'000, 115'000, 3, 100'000);
  EXPECT_EQ(late.next_change_ms, 115'000);
  EXPECT_EQ(late.next_change_max_ms, 140'000);
  EXPECT_EQ(late.windows[0].end_ms, 118'000);
  EXPECT_EQ(late.windows[0].max_end_ms, 143'000);
}

TEST(BuildSpat, LaterWindowsAddMinDurationsEarlyAndMaxDurationsLate) {
  const SignalSpat s = BuildSpat(kActuatedGreen, 0, 120'000, 105'000, 3, 100'000);
  ASSERT_GE(s.num_windows, 3);
  // Next green: after amber and red from [113, 143] -> onset in [163, 193]; it lasts 10..40 s.
  EXPECT_EQ(s.windows[1].start_ms, 163'000);
  EXPECT_EQ(s.windows[1].latest_start_ms, 193'000);
  EXPECT_EQ(s.windows[1].end_ms, 176'000);
  EXPECT_EQ(s.windows[1].max_end_ms, 236'000);
  EXPECT_EQ(s.windows[2].start_ms, 176'000 + 50'000);
  EXPECT_EQ(s.windows[2].latest_start_ms, 236'000 + 50'000);
  for (int w = 1; w < s.num_windows; ++w) {
    EXPECT_LT(s.windows[w].start_ms, s.windows[w].latest_start_ms) << w;
    EXPECT_LE(s.windows[w].end_ms, s.windows[w].max_end_ms) << w;
    EXPECT_GE(s.windows[w].start_ms, s.windows[w - 1].end_ms) << w;
  }
}

TEST(BuildSpat, WindowWithoutGuaranteedPartIsRepresented) {
  // The second window's latest onset (193 s) is after its earliest end (176 s): the light may be
  // green at any moment in [163, 236) but at no moment for sure.
  const SignalSpat s = BuildSpat(kActuatedGreen, 0, 120'000, 105'000, 3, 100'000);
  ASSERT_GE(s.num_windows, 2);
  EXPECT_GE(s.windows[1].latest_start_ms, s.windows[1].end_ms);
  EXPECT_FALSE(s.windows[1].HasGuaranteedPart());
  EXPECT_FALSE(s.windows[1].IsFixed());
}

TEST(BuildSpat, ActuatedRedGivesAFutureWindowWithBothBounds) {
  // Our movement: actuated green (20..40 s), 3 s amber, then the side street's actuated green
  // (25..35 s) seen as red. Red since 50 s, now 55 s: it ends in [75, 85].
  const std::vector<ProgramPhase> p = {{30'000, LightState::kGreen, 20'000, 40'000},
                                       {3'000, LightState::kAmber},
                                       {30'000, LightState::kRed, 25'000, 35'000}};
  const SignalSpat s = BuildSpat(p, 2, 80'000, 55'000, 3, 50'000);
  EXPECT_TRUE(s.actuated);
  EXPECT_EQ(s.state, LightState::kRed);
  EXPECT_EQ(s.state_start_ms, 50'000);
  EXPECT_EQ(s.next_change_ms, 75'000);
  EXPECT_EQ(s.next_change_max_ms, 85'000);
  ASSERT_GE(s.num_windows, 2);
  EXPECT_EQ(s.windows[0].start_ms, 75'000);
  EXPECT_EQ(s.windows[0].latest_start_ms, 85'000);
  EXPECT_EQ(s.windows[0].end_ms, 98'000);            // 75 + 20 + 3
  EXPECT_EQ(s.windows[0].max_end_ms, 128'000);       // 85 + 40 + 3
  EXPECT_TRUE(s.windows[0].HasGuaranteedPart());     // [85, 98) is green or amber for sure
  EXPECT_EQ(s.windows[1].start_ms, 123'000);         // 98 + 25
  EXPECT_EQ(s.windows[1].latest_start_ms, 163'000);  // 128 + 35
}

TEST(BuildSpat, ActuatedPhaseStartDefaultsToNextSwitchMinusDuration) {
  const SignalSpat known = BuildSpat(kActuatedGreen, 0, 120'000, 105'000, 3, 100'000);
  const SignalSpat unknown = BuildSpat(kActuatedGreen, 0, 120'000, 105'000);
  ExpectSameSpat(unknown, known);
}

TEST(BuildSpat, ActuatedProgrammeWithZeroMinimaStaysBounded) {
  const std::vector<ProgramPhase> p = {{20'000, LightState::kGreen, 0, 40'000},
                                       {3'000, LightState::kAmber, 0, 3'000},
                                       {50'000, LightState::kRed, 0, 60'000}};
  const SignalSpat s = BuildSpat(p, 2, 60'000, 20'000, 3, 10'000);
  EXPECT_TRUE(s.actuated);
  EXPECT_EQ(s.next_change_ms, 20'000);  // may end now
  EXPECT_EQ(s.next_change_max_ms, 70'000);
  EXPECT_LE(s.num_windows, kMaxSpatWindows);
  EXPECT_GT(s.num_windows, 0);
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
