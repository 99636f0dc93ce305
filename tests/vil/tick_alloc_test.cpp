// Heap allocations of a VIL session tick with real SUMO (issue 9: "no allocation in the tick").
// The server's own per-tick code does not allocate: take / publish / counters
// (bridge_dds_test PerTickPublishAndTakeDoNotAllocate), the recording and the latency statistics
// (vil_recording_test), and here the session's status and output record. libsumo's step itself
// allocates (its vehicles' internal containers, moveToXY's map matching): that count is measured
// and printed, and must not grow over the session (no per-tick leak or growth).

#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "test_dirs.h"
#include "testing/alloc_counter.h"
#include "testing/text.h"
#include "vil/frame.h"
#include "vil/session.h"

namespace ecovil::vil {
namespace {

// 300 ticks of a car that waits 2 s at the start, then drives at 4 m/s, left_m to the left of the
// start pose's line; returns the session's selected lane and SUMO's lane of the ego at the end.
std::pair<int, int> RunTicks(const std::string& scenario_file, const std::string& dir,
                             double left_m) {
  ResolvedSession rs = ResolveSession(scenario_file, 10, EgoControllerMode::kCav, dir);
  rs.options.write_outputs = false;
  Session session(rs.scenario, rs.options);
  const TrackTransform tf = TrackTransform::FromScenario(rs.scenario.vil);
  const double x0 = rs.scenario.start_signal.position_m - 5.0 -
                    rs.scenario.virtual_vehicles * rs.scenario.queue_spacing_m;
  const std::int64_t t0 = 1'700'000'000'000'000'000LL;
  std::vector<bridge::EgoSample> sample(1);
  bridge::SessionStatus status;
  std::vector<long> per_tick;
  long status_allocs = 0;
  for (std::uint64_t k = 0; k < 300; ++k) {
    const std::int64_t now = t0 + static_cast<std::int64_t>(k) * 100'000'000;
    bridge::EgoState& s = sample[0].state;
    s.vehicle_id = "ego";
    s.publisher_id = 1;
    s.sequence_number = static_cast<std::uint32_t>(k);
    s.stamp_ns = now - 20'000'000;
    const double v = k < 20 ? 0.0 : 4.0;
    const Pose p = NetworkToTrack({x0 + (k < 20 ? 0.0 : v * 0.1 * static_cast<double>(k - 20)),
                                   kLaneCentreY_m + left_m, 90.0},
                                  tf);
    s.x_m = p.x_m;
    s.y_m = p.y_m;
    s.heading_deg = p.heading_deg;
    s.speed_mps = v;
    s.accel_mps2 = 0.0;
    sample[0].arrival_ns = now;
    const long a0 = ecovil::testing::AllocationCount();
    session.Tick({k, now, now, {sample.data(), 1}});
    const long a1 = ecovil::testing::AllocationCount();
    session.FillStatus(&status);
    const TickOutputRecord rec = session.OutputRecord(k);
    (void)rec;
    (void)session.surroundings();
    (void)session.spat();
    const long a2 = ecovil::testing::AllocationCount();
    if (k >= 50) {
      per_tick.push_back(a1 - a0);
      status_allocs += a2 - a1;
    }
  }
  EXPECT_EQ(status.ego_health, bridge::EgoHealth::kOk) << "the synthetic car must be accepted";
  EXPECT_EQ(status_allocs, 0) << "status / output record of the tick allocated";
  const std::size_t half = per_tick.size() / 2;
  double first = 0.0, second = 0.0;
  for (std::size_t i = 0; i < per_tick.size(); ++i)
    (i < half ? first : second) += static_cast<double>(per_tick[i]);
  first /= static_cast<double>(half);
  second /= static_cast<double>(per_tick.size() - half);
  std::printf(
      "allocations per Session::Tick (libsumo step, moveToXY, controllers): %.1f then %.1f\n",
      first, second);
  EXPECT_LE(second, first * 1.5 + 5.0) << "allocations per tick grow over the session";
  return {session.selected_lane(), session.ego().lane};
}

TEST(SessionTick, StatusAndOutputsDoNotAllocateAndSumosAllocationsDoNotGrow) {
  const auto lanes = RunTicks(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml",
                              ecovil::testing::FreshTestDir("vil_tick_alloc"), 0.0);
  EXPECT_EQ(lanes, std::make_pair(0, 0));
}

// Issue 20: the same on two lanes with the car in lane 1 (the lane selection, the lanes of the
// surroundings and of the output record allocate nothing either).
TEST(SessionTick, OnTwoLanesTheLaneSelectionAllocatesNothingEither) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_tick_alloc_lanes");
  std::filesystem::create_directories(dir);
  std::string yaml =
      ecovil::testing::ReadText(std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml");
  const auto at = yaml.find("\nroad:\n");
  ASSERT_NE(at, std::string::npos);
  yaml.insert(at + 7, "  lanes: 2\n");
  std::ofstream(dir + "/two-lanes.yaml") << yaml;
  const auto lanes = RunTicks(dir + "/two-lanes.yaml", dir + "/run", 3.2);
  EXPECT_EQ(lanes, std::make_pair(1, 1)) << "selected lane, SUMO's lane of the ego";
}

}  // namespace
}  // namespace ecovil::vil
