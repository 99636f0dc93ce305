// Every field check of the bridge's IsValid rejects its bad value and names the field.

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "bridge/ego_monitor.h"
#include "bridge/ego_validator.h"
#include "bridge/qos.h"
#include "bridge/vil_bridge.h"
#include "core/config_error.h"
#include "testing/bad_field.h"

namespace ecovil::bridge {
namespace {

using ecovil::testing::BadField;
using ecovil::testing::ExpectRejected;
using ecovil::testing::kNan;
using ecovil::testing::ParamName;
using QosBad = BadField<QosOptions>;
class QosOptionsIsValid : public ::testing::TestWithParam<QosBad> {};
TEST_P(QosOptionsIsValid, RejectsTheFieldAndNamesIt) {
  ExpectRejected(GetParam());
  QosOptions o;
  GetParam().spoil(o);
  EXPECT_THROW((void)EgoStateQos(o, true), core::ConfigError);
}
INSTANTIATE_TEST_SUITE_P(
    EachField, QosOptionsIsValid,
    ::testing::Values(
        QosBad{"ego_period_ns", [](QosOptions& o) { o.ego_period_ns = 0; }},
        QosBad{"ego_deadline_periods", [](QosOptions& o) { o.ego_deadline_periods = kNan; }},
        QosBad{"ego_reader_depth", [](QosOptions& o) { o.ego_reader_depth = 0; }},
        QosBad{"reliable_max_blocking_ns", [](QosOptions& o) { o.reliable_max_blocking_ns = -1; }}),
    ParamName<QosOptions>);

using MonBad = BadField<EgoMonitorOptions>;
class EgoMonitorOptionsIsValid : public ::testing::TestWithParam<MonBad> {};
TEST_P(EgoMonitorOptionsIsValid, RejectsTheFieldAndNamesIt) {
  ExpectRejected(GetParam());
  EgoMonitorOptions o;
  GetParam().spoil(o);
  EXPECT_THROW(EgoMonitor{o}, core::ConfigError);
}
INSTANTIATE_TEST_SUITE_P(
    EachField, EgoMonitorOptionsIsValid,
    ::testing::Values(
        MonBad{"stale_after_ns", [](EgoMonitorOptions& o) { o.stale_after_ns = 0; }},
        MonBad{"max_extrapolation_ns", [](EgoMonitorOptions& o) { o.max_extrapolation_ns = -1; }},
        MonBad{"validator.min_speed_mps",
               [](EgoMonitorOptions& o) { o.validator.min_speed_mps = kNan; }},
        MonBad{"validator.max_speed_mps",
               [](EgoMonitorOptions& o) { o.validator.max_speed_mps = o.validator.min_speed_mps; }},
        MonBad{"validator.max_abs_accel_mps2",
               [](EgoMonitorOptions& o) { o.validator.max_abs_accel_mps2 = 0.0; }},
        MonBad{"validator.jump_margin_m",
               [](EgoMonitorOptions& o) { o.validator.jump_margin_m = -1.0; }},
        MonBad{"validator.speed_jump_margin_mps",
               [](EgoMonitorOptions& o) { o.validator.speed_jump_margin_mps = kNan; }},
        MonBad{"validator.continuity_window_ns",
               [](EgoMonitorOptions& o) { o.validator.continuity_window_ns = 0; }},
        MonBad{"validator.owner_silence_ns",
               [](EgoMonitorOptions& o) { o.validator.owner_silence_ns = 0; }},
        MonBad{"validator.max_distance_to_road_m",
               [](EgoMonitorOptions& o) { o.validator.max_distance_to_road_m = -1.0; }}),
    ParamName<EgoMonitorOptions>);

// The ego partition and claim window (issue 21): refused before any DDS entity exists, naming
// the field.
TEST(BridgeOptions, AWildcardPartitionOrANegativeClaimWindowIsRefusedNamingIt) {
  const auto expect_refused = [](const BridgeOptions& o, const std::string& field) {
    try {
      VilBridge b(o);
      ADD_FAILURE() << "accepted " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  BridgeOptions o;
  o.ego_partition = "car_*";
  expect_refused(o, "ego_partition 'car_*'");
  o.ego_partition = std::string(129, 'a');
  expect_refused(o, "ego_partition");
  o.ego_partition = "car_alpha";
  o.ego_claim_window_ns = -1;
  expect_refused(o, "ego_claim_window_ns");
}

}  // namespace
}  // namespace ecovil::bridge
