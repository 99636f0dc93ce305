// Hosted AV / CAV on a two-lane generated road (issue 20): the leader and follower are those of
// its own lane, a human cutting in within the car-following horizon is handled without a
// collision and within the braking limit, and controllers.lane_policy decides whether the hosted
// vehicle changes lane for speed.

#include <gtest/gtest.h>
#include <libsumo/libsumo.h>

#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "experiment/behaviours.h"
#include "sim/corridor.h"
#include "test_dirs.h"

namespace ecovil::experiment {
namespace {

// Peachtree on two lanes with one human ("1", in front) and a hosted ego; the start signal turns
// green at 3 s so the run reaches speed quickly.
core::Scenario TwoLanes(const std::string& ego, const std::string& policy) {
  return core::LoadScenario(
      std::string(ECOVIL_SOURCE_DIR) + "/scenarios/peachtree.yaml",
      {"road.lanes=2", "traffic.virtual_vehicles=1", "traffic.ego_controller=" + ego,
       "controllers.lane_policy=" + policy, "start_signal.green_onset_s=3", "max_duration_s=60"});
}

std::string EdgeOf(const std::string& lane_id) { return lane_id.substr(0, lane_id.rfind('_')); }

const sim::VehicleState& Vehicle(const sim::Corridor& c, const std::string& id) {
  for (const auto& v : c.vehicles()) {
    if (v.id == id) return v;
  }
  throw std::runtime_error("no vehicle " + id);
}

struct CutInResult {
  bool follower_other_lane_ignored = false;  // "1" in lane 1 behind: not the ego's follower
  bool leader_after_cut_in = false;          // the ego's leader is "1" the step after
  double cut_in_gap_m = -1.0;
  double min_gap_m = 1e9;       // ego to "1" after the cut-in
  double min_accel_mps2 = 0.0;  // the ego's, after the cut-in
  int collisions = 0;
};

// "1" is moved into lane 1 at the start and held a few metres ahead of the ego; once the ego
// drives at speed, "1" cuts into the ego's lane 6 m ahead and brakes at 3 m/s^2 to a stop.
CutInResult CutIn(const std::string& ego_kind) {
  const core::Scenario sc = TwoLanes(ego_kind, "keep");
  sim::Corridor c(sc, {ecovil::testing::FreshTestDir("lanes_cut_in_" + ego_kind), false, false});
  (void)AttachBehaviours(c, sc);
  CutInResult r;
  c.Step();  // the string departs in the first step
  libsumo::Vehicle::setSpeedMode("1", 0);
  libsumo::Vehicle::setLaneChangeMode("1", 0);
  const std::string lane0 = libsumo::Vehicle::getLaneID("1");
  // Beside the ego, in lane 1: behind it first, so the follower query is per lane.
  libsumo::Vehicle::moveTo("1", EdgeOf(lane0) + "_1",
                           libsumo::Vehicle::getLanePosition("ego") - 6.0);
  c.Step();
  const sim::BehaviourInput first = c.BehaviourInputFor(Vehicle(c, "ego"));
  r.follower_other_lane_ignored =
      Vehicle(c, "1").lane == 1 && first.follower == nullptr && first.leader == nullptr;
  bool cut = false;
  double t_cut = -1.0;
  while (core::ToSeconds(c.now_ms()) < sc.max_duration_s) {
    const auto& e = c.ego();
    const auto& h = Vehicle(c, "1");
    const double t = core::ToSeconds(c.now_ms());
    if (!cut) {
      // Held beside the ego, its rear 6 m ahead of the ego's front, at the ego's speed.
      const double target = e.s_m + 6.0 + sc.vehicle_length_m;
      libsumo::Vehicle::setSpeed("1", std::max(0.0, e.speed_mps + 0.5 * (target - h.s_m)));
      if (e.speed_mps > 10.0 && std::abs(target - h.s_m) < 0.5 && e.s_m < 400.0) {
        const std::string lane = libsumo::Vehicle::getLaneID("1");
        libsumo::Vehicle::moveTo("1", EdgeOf(lane) + "_0", libsumo::Vehicle::getLanePosition("1"));
        cut = true;
        t_cut = t;
      }
    } else {
      libsumo::Vehicle::setSpeed("1", std::max(0.0, h.speed_mps - 0.3));  // -3 m/s^2
      if (h.lane == 0 && e.lane == 0 && h.present) {
        const double gap = h.s_m - sc.vehicle_length_m - e.s_m;
        if (r.cut_in_gap_m < 0.0) {
          r.cut_in_gap_m = gap;
          r.leader_after_cut_in = e.leader_id == "1";
        }
        r.min_gap_m = std::min(r.min_gap_m, gap);
        r.min_accel_mps2 = std::min(r.min_accel_mps2, e.accel_mps2);
      }
      if (t > t_cut + 15.0) break;
    }
    c.Step();
    r.collisions += c.collisions_this_step();
  }
  EXPECT_TRUE(cut) << ego_kind << ": the scripted cut-in never happened";
  return r;
}

void ExpectHandled(const CutInResult& r, const std::string& kind) {
  std::printf("%s: cut-in gap %.2f m, min gap %.2f m, min accel %.2f m/s^2, collisions %d\n",
              kind.c_str(), r.cut_in_gap_m, r.min_gap_m, r.min_accel_mps2, r.collisions);
  EXPECT_TRUE(r.follower_other_lane_ignored) << kind
                                             << ": a vehicle in the other lane was taken "
                                                "as the follower or leader";
  EXPECT_TRUE(r.leader_after_cut_in) << kind << ": the cut-in vehicle was not its leader";
  EXPECT_GT(r.cut_in_gap_m, 4.0) << kind;
  EXPECT_LT(r.cut_in_gap_m, 8.0) << kind;
  EXPECT_EQ(r.collisions, 0) << kind;
  EXPECT_GT(r.min_gap_m, 0.5) << kind << ": came within " << r.min_gap_m << " m";
  // Bounded: the controllers' braking limit (AccelLimits, -4.5), never SUMO's emergency braking.
  EXPECT_GE(r.min_accel_mps2, -4.5 - 1e-6) << kind;
  EXPECT_LT(r.min_accel_mps2, -0.5) << kind << ": never braked for the cut-in";
}

TEST(LanesHosted, AvHandlesACutInWithoutCollision) { ExpectHandled(CutIn("av"), "av"); }

TEST(LanesHosted, CavHandlesACutInWithoutCollision) { ExpectHandled(CutIn("cav"), "cav"); }

// Behind a human held at 6 m/s in lane 0: under "keep" the hosted AV stays in its lane and
// follows; under "sumo" SUMO's LC2013 takes it into lane 1 to pass.
int LaneChangesBehindSlowLeader(const std::string& policy, double* passed_s) {
  const core::Scenario sc = TwoLanes("av", policy);
  sim::Corridor c(sc, {ecovil::testing::FreshTestDir("lanes_policy_" + policy), false, false});
  (void)AttachBehaviours(c, sc);
  c.Step();  // the string departs in the first step
  libsumo::Vehicle::setLaneChangeMode("1", 0);
  libsumo::Vehicle::setMaxSpeed("1", 6.0);
  int changes = 0;
  int lane = 0;
  *passed_s = -1.0;
  while (core::ToSeconds(c.now_ms()) < 40.0) {
    c.Step();
    const auto& e = c.ego();
    if (!e.present) continue;
    if (e.lane != lane) ++changes;
    lane = e.lane;
    if (*passed_s < 0.0 && e.s_m > Vehicle(c, "1").s_m) *passed_s = core::ToSeconds(c.now_ms());
    EXPECT_EQ(c.collisions_this_step(), 0);
  }
  return changes;
}

TEST(LanesHosted, KeepPolicyStaysInLaneSumoPolicyOvertakes) {
  double passed_keep = 0.0, passed_sumo = 0.0;
  const int keep = LaneChangesBehindSlowLeader("keep", &passed_keep);
  const int sumo = LaneChangesBehindSlowLeader("sumo", &passed_sumo);
  std::printf("keep: %d lane changes, passed at %.1f s; sumo: %d, passed at %.1f s\n", keep,
              passed_keep, sumo, passed_sumo);
  EXPECT_EQ(keep, 0);
  EXPECT_LT(passed_keep, 0.0) << "under keep the AV passed its leader";
  EXPECT_GE(sumo, 1);
  EXPECT_GT(passed_sumo, 0.0) << "under sumo the AV never passed the slow leader";
}

}  // namespace
}  // namespace ecovil::experiment
