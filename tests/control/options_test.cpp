// Every field check of the control layer's IsValid rejects its bad value and names the field, and
// the constructors turn it into a core::ConfigError.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>

#include "control/av_mpc.h"
#include "control/cav_controller.h"
#include "control/qp_solver.h"
#include "core/config_error.h"
#include "testing/bad_field.h"

namespace ecovil::control {
namespace {

using ecovil::testing::BadField;
using ecovil::testing::ExpectRejected;
using ecovil::testing::kNan;
using ecovil::testing::ParamName;
using QpBad = BadField<QpOptions>;
class QpOptionsIsValid : public ::testing::TestWithParam<QpBad> {};
TEST_P(QpOptionsIsValid, RejectsTheFieldAndNamesIt) { ExpectRejected(GetParam()); }
INSTANTIATE_TEST_SUITE_P(
    EachField, QpOptionsIsValid,
    ::testing::Values(QpBad{"max_iterations", [](QpOptions& o) { o.max_iterations = 0; }},
                      QpBad{"feasibility_tol", [](QpOptions& o) { o.feasibility_tol = kNan; }},
                      QpBad{"dependence_tol", [](QpOptions& o) { o.dependence_tol = -1.0; }}),
    ParamName<QpOptions>);

using AvBad = BadField<AvMpcOptions>;
class AvMpcOptionsIsValid : public ::testing::TestWithParam<AvBad> {};
TEST_P(AvMpcOptionsIsValid, RejectsTheFieldAndNamesIt) {
  ExpectRejected(GetParam());
  AvMpcOptions o;
  GetParam().spoil(o);
  try {
    AvMpc mpc(o);
    ADD_FAILURE() << "the constructor accepted " << GetParam().field;
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.file(), "AvMpcOptions");
    EXPECT_EQ(e.key(), GetParam().field);
  }
}
INSTANTIATE_TEST_SUITE_P(
    EachField, AvMpcOptionsIsValid,
    ::testing::Values(
        AvBad{"horizon_steps", [](AvMpcOptions& o) { o.horizon_steps = 0; }},
        AvBad{"horizon_steps", [](AvMpcOptions& o) { o.horizon_steps = kMaxMpcHorizon + 1; }},
        AvBad{"control_step_ms", [](AvMpcOptions& o) { o.control_step_ms = 0; }},
        AvBad{"lag_time_constant_s", [](AvMpcOptions& o) { o.lag_time_constant_s = -0.1; }},
        AvBad{"accel_weight", [](AvMpcOptions& o) { o.accel_weight = 0.0; }},
        AvBad{"gap_weight", [](AvMpcOptions& o) { o.gap_weight = kNan; }},
        AvBad{"min_gap_m", [](AvMpcOptions& o) { o.min_gap_m = -1.0; }},
        AvBad{"reference_gap_m", [](AvMpcOptions& o) { o.reference_gap_m = -1.0; }},
        AvBad{"limits.min_accel_mps2", [](AvMpcOptions& o) { o.limits.min_accel_mps2 = 0.0; }},
        AvBad{"limits.max_accel_mps2", [](AvMpcOptions& o) { o.limits.max_accel_mps2 = -5.0; }},
        AvBad{"slack_position_weight", [](AvMpcOptions& o) { o.slack_position_weight = 0.0; }},
        AvBad{"slack_min_speed_weight", [](AvMpcOptions& o) { o.slack_min_speed_weight = 0.0; }},
        AvBad{"slack_max_speed_weight", [](AvMpcOptions& o) { o.slack_max_speed_weight = 0.0; }},
        AvBad{"slack_quadratic_ratio", [](AvMpcOptions& o) { o.slack_quadratic_ratio = 0.0; }},
        AvBad{"virtual_leader_headway_s",
              [](AvMpcOptions& o) { o.virtual_leader_headway_s = 0.0; }},
        AvBad{"desired_speed_ratio", [](AvMpcOptions& o) { o.desired_speed_ratio = 0.0; }},
        AvBad{"lights.lookahead_m", [](AvMpcOptions& o) { o.lights.lookahead_m = -1.0; }},
        AvBad{"lights.stop_margin_m", [](AvMpcOptions& o) { o.lights.stop_margin_m = -1.0; }},
        AvBad{"lights.close_brake_accel_mps2",
              [](AvMpcOptions& o) { o.lights.close_brake_accel_mps2 = 0.0; }},
        AvBad{"max_iterate_violation", [](AvMpcOptions& o) { o.max_iterate_violation = -1.0; }},
        AvBad{"qp.max_iterations", [](AvMpcOptions& o) { o.qp.max_iterations = 0; }},
        AvBad{"qp.feasibility_tol", [](AvMpcOptions& o) { o.qp.feasibility_tol = -1.0; }}),
    [](const ::testing::TestParamInfo<AvBad>& param_info) {
      return ParamName<AvMpcOptions>(param_info) + "_" + std::to_string(param_info.index);
    });

using CavBad = BadField<CavOptions>;
class CavOptionsIsValid : public ::testing::TestWithParam<CavBad> {};
TEST_P(CavOptionsIsValid, RejectsTheFieldAndNamesIt) {
  ExpectRejected(GetParam());
  CavOptions o;
  GetParam().spoil(o);
  EXPECT_THROW(CavController{o}, core::ConfigError);
}
INSTANTIATE_TEST_SUITE_P(
    EachField, CavOptionsIsValid,
    ::testing::Values(
        CavBad{"traffic_perception_m", [](CavOptions& o) { o.traffic_perception_m = kNan; }},
        CavBad{"tuning_upstream.r_des", [](CavOptions& o) { o.tuning_upstream.r_des = 0.0; }},
        CavBad{"tuning_both.dt_des_s", [](CavOptions& o) { o.tuning_both.dt_des_s = -1.0; }},
        CavBad{"tuning_downstream.dt_fea_s",
               [](CavOptions& o) { o.tuning_downstream.dt_fea_s = kNan; }},
        CavBad{"tuning_no_traffic.r_des", [](CavOptions& o) { o.tuning_no_traffic.r_des = 2.0; }},
        CavBad{"stop_sign_decel_mps2", [](CavOptions& o) { o.stop_sign_decel_mps2 = 0.0; }},
        CavBad{"light_decel_mps2", [](CavOptions& o) { o.light_decel_mps2 = 0.0; }},
        CavBad{"control_step_ms", [](CavOptions& o) { o.control_step_ms = 0; }},
        CavBad{"planner.v2i_range_m", [](CavOptions& o) { o.planner.v2i_range_m = -1.0; }},
        CavBad{"hold_speed_mps", [](CavOptions& o) { o.hold_speed_mps = -1.0; }},
        CavBad{"av.accel_weight", [](CavOptions& o) { o.av.accel_weight = 0.0; }}),
    ParamName<CavOptions>);

}  // namespace
}  // namespace ecovil::control
