// Every field check of the planner's IsValid rejects its bad value and names the field.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "core/config_error.h"
#include "planner/planner.h"
#include "planner/timing_solver.h"

namespace ecovil::planner {
namespace {

struct BadPlannerField {
  std::string field;  // the key IsValid must name
  std::function<void(PlannerOptions&)> spoil;
};

class PlannerOptionsIsValid : public ::testing::TestWithParam<BadPlannerField> {};

TEST(PlannerOptionsIsValidDefaults, AreValid) {
  EXPECT_TRUE(PlannerOptions{}.IsValid());
  EXPECT_TRUE(Tuning{}.IsValid());
  EXPECT_TRUE(TimingOptions{}.IsValid());
  for (const Tuning& t :
       {kTuningUpstream, kTuningUpstreamDownstream, kTuningNoTraffic, kTuningLowSpeedNoTraffic})
    EXPECT_TRUE(t.IsValid());
}

TEST_P(PlannerOptionsIsValid, RejectsTheFieldAndNamesIt) {
  PlannerOptions o;
  GetParam().spoil(o);
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why.substr(0, GetParam().field.size() + 2), GetParam().field + ": ") << why;
  try {
    Planner p(o);
    ADD_FAILURE() << "the constructor accepted " << GetParam().field;
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.file(), "PlannerOptions");
    EXPECT_EQ(e.key(), GetParam().field);
  }
}

const double kNan = std::nan("");

INSTANTIATE_TEST_SUITE_P(
    EachField, PlannerOptionsIsValid,
    ::testing::Values(
        BadPlannerField{"v2i_range_m", [](PlannerOptions& o) { o.v2i_range_m = -1.0; }},
        BadPlannerField{"speed_limit_mps", [](PlannerOptions& o) { o.speed_limit_mps = 0.0; }},
        BadPlannerField{"r_des", [](PlannerOptions& o) { o.r_des = 1.5; }},
        BadPlannerField{"dt_des_s", [](PlannerOptions& o) { o.dt_des_s = kNan; }},
        BadPlannerField{"dt_fea_s", [](PlannerOptions& o) { o.dt_fea_s = -1.0; }},
        BadPlannerField{"dt_grn0_s", [](PlannerOptions& o) { o.dt_grn0_s = -1.0; }},
        BadPlannerField{"dt_grnf_s", [](PlannerOptions& o) { o.dt_grnf_s = kNan; }},
        BadPlannerField{"virtual_point_m", [](PlannerOptions& o) { o.virtual_point_m = 0.0; }},
        BadPlannerField{"stop_time_factor", [](PlannerOptions& o) { o.stop_time_factor = 0.5; }},
        BadPlannerField{"stop_comfort_decel_mps2",
                        [](PlannerOptions& o) { o.stop_comfort_decel_mps2 = 0.0; }},
        BadPlannerField{"cf_horizon_s", [](PlannerOptions& o) { o.cf_horizon_s = 0.0; }},
        BadPlannerField{"time_gap_s", [](PlannerOptions& o) { o.time_gap_s = -0.1; }},
        BadPlannerField{"standstill_gap_m", [](PlannerOptions& o) { o.standstill_gap_m = -1.0; }},
        BadPlannerField{"accel_min_mps2", [](PlannerOptions& o) { o.accel_min_mps2 = 0.0; }},
        BadPlannerField{"accel_max_mps2", [](PlannerOptions& o) { o.accel_max_mps2 = 0.0; }},
        BadPlannerField{"step_s", [](PlannerOptions& o) { o.step_s = 0.0; }},
        BadPlannerField{"fallback_decel_mps2",
                        [](PlannerOptions& o) { o.fallback_decel_mps2 = -2.0; }},
        BadPlannerField{"min_segment_time_s",
                        [](PlannerOptions& o) { o.min_segment_time_s = 0.0; }},
        BadPlannerField{"speed_limits",
                        [](PlannerOptions& o) { o.speed_limits.num_zones = kMaxSpeedZones + 1; }},
        BadPlannerField{"speed_limits.zones[0]",
                        [](PlannerOptions& o) {
                          o.speed_limits.num_zones = 1;
                          o.speed_limits.zones[0] = {0.0, 0.0};
                        }},
        BadPlannerField{"timing.max_iterations",
                        [](PlannerOptions& o) { o.timing.max_iterations = 0; }},
        BadPlannerField{"timing.bounded_max_iterations",
                        [](PlannerOptions& o) { o.timing.bounded_max_iterations = 0; }},
        BadPlannerField{"timing.inner_max_iterations",
                        [](PlannerOptions& o) { o.timing.inner_max_iterations = 0; }},
        BadPlannerField{"timing.step_tol_s", [](PlannerOptions& o) { o.timing.step_tol_s = -1.0; }},
        BadPlannerField{"timing.multiplier_tol",
                        [](PlannerOptions& o) { o.timing.multiplier_tol = kNan; }},
        BadPlannerField{"timing.decrease_tol",
                        [](PlannerOptions& o) { o.timing.decrease_tol = -1.0; }},
        BadPlannerField{"timing.speed_tol_mps",
                        [](PlannerOptions& o) { o.timing.speed_tol_mps = -1.0; }},
        BadPlannerField{"timing.bounded_stall_rel",
                        [](PlannerOptions& o) { o.timing.bounded_stall_rel = kNan; }},
        BadPlannerField{"timing.inner_step_tol_mps",
                        [](PlannerOptions& o) { o.timing.inner_step_tol_mps = -1.0; }}),
    [](const ::testing::TestParamInfo<BadPlannerField>& param_info) {
      std::string name;
      for (char c : param_info.param.field)
        name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
      return name;
    });

TEST(TuningIsValid, RejectsEachFieldAndSetTuningKeepsTheOldOne) {
  Planner p{PlannerOptions{}};
  std::string why;
  EXPECT_FALSE((Tuning{0.0, 5.0, 20.0}.IsValid(&why)));
  EXPECT_EQ(why.substr(0, 7), "r_des: ");
  EXPECT_FALSE((Tuning{0.9, -1.0, 20.0}.IsValid(&why)));
  EXPECT_EQ(why.substr(0, 10), "dt_des_s: ");
  EXPECT_FALSE((Tuning{0.9, 5.0, std::nan("")}.IsValid(&why)));
  EXPECT_EQ(why.substr(0, 10), "dt_fea_s: ");
  EXPECT_FALSE(p.SetTuning({0.9, 5.0, -1.0}));
  EXPECT_DOUBLE_EQ(p.tuning().dt_fea_s, PlannerOptions{}.dt_fea_s);
}

}  // namespace
}  // namespace ecovil::planner
