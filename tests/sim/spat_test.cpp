#include "sim/spat.h"

#include <gtest/gtest.h>

namespace ecovil::sim {
namespace {

// Peachtree signal 1: 26 G, 3 y, 66 r (cycle 95), green onsets 3, 98, 193.
const std::vector<ProgramPhase> kS1 = {{26, 'G'}, {3, 'y'}, {66, 'r'}};

TEST(BuildSpat, InRedListsTheNextThreeWindows) {
  // t = 40: red since 32 (3 + 29), phase 2 ends at 98.
  const SignalSpat s = BuildSpat(kS1, 2, 98.0, 40.0);
  EXPECT_EQ(s.state, 'r');
  EXPECT_DOUBLE_EQ(s.state_start_s, 32.0);
  EXPECT_DOUBLE_EQ(s.next_change_s, 98.0);
  EXPECT_DOUBLE_EQ(s.TimeToChange(40.0), 58.0);
  ASSERT_GE(s.num_windows, 3);
  EXPECT_DOUBLE_EQ(s.windows[0].start_s, 98.0);
  EXPECT_DOUBLE_EQ(s.windows[0].end_s, 98.0 + 29.0);
  EXPECT_DOUBLE_EQ(s.windows[1].start_s, 193.0);
  EXPECT_DOUBLE_EQ(s.windows[2].start_s, 288.0);
}

TEST(BuildSpat, InGreenTheCurrentWindowComesFirst) {
  const SignalSpat s = BuildSpat(kS1, 0, 29.0, 10.0);  // green 3..29
  EXPECT_EQ(s.state, 'G');
  EXPECT_DOUBLE_EQ(s.state_start_s, 3.0);
  EXPECT_DOUBLE_EQ(s.next_change_s, 29.0);
  EXPECT_DOUBLE_EQ(s.windows[0].start_s, 3.0);
  EXPECT_DOUBLE_EQ(s.windows[0].end_s, 32.0);
  EXPECT_DOUBLE_EQ(s.windows[1].start_s, 98.0);
}

TEST(BuildSpat, InAmberTheWindowStartsAtItsGreenOnset) {
  const SignalSpat s = BuildSpat(kS1, 1, 32.0, 30.0);
  EXPECT_EQ(s.state, 'y');
  EXPECT_DOUBLE_EQ(s.state_start_s, 29.0);
  EXPECT_DOUBLE_EQ(s.windows[0].start_s, 3.0);
  EXPECT_DOUBLE_EQ(s.windows[0].end_s, 32.0);
}

TEST(BuildSpat, MergesConsecutivePhasesOfTheSameState) {
  const std::vector<ProgramPhase> split = {{10, 'G'}, {16, 'g'}, {3, 'y'}, {30, 'r'}, {36, 'r'}};
  const SignalSpat s = BuildSpat(split, 3, 59.0, 40.0);  // red 29..95 over two phases
  EXPECT_EQ(s.state, 'r');
  EXPECT_DOUBLE_EQ(s.state_start_s, 29.0);
  EXPECT_DOUBLE_EQ(s.next_change_s, 95.0);
  EXPECT_DOUBLE_EQ(s.windows[0].start_s, 95.0);
  EXPECT_DOUBLE_EQ(s.windows[0].end_s, 124.0);
}

TEST(BuildSpat, BadPhaseIndexGivesNoWindows) {
  const SignalSpat s = BuildSpat(kS1, 7, 10.0, 0.0);
  EXPECT_EQ(s.num_windows, 0);
}

}  // namespace
}  // namespace ecovil::sim
