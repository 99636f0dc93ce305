// SessionOptions::IsValid rejects each bad field and names it; ApplyRate raises the one
// core::ConfigError for them (the rate used to be a hand-written invalid_argument of its own).

#include <gtest/gtest.h>

#include <string>

#include "core/config_error.h"
#include "core/scenario.h"
#include "testing/bad_field.h"
#include "vil/session.h"

namespace ecovil::vil {
namespace {

using ecovil::testing::BadField;
using ecovil::testing::ExpectRejected;
using ecovil::testing::kNan;
using ecovil::testing::ParamName;
using SessionBad = BadField<SessionOptions>;

class SessionOptionsIsValid : public ::testing::TestWithParam<SessionBad> {};
TEST_P(SessionOptionsIsValid, RejectsTheFieldAndNamesIt) { ExpectRejected(GetParam()); }
INSTANTIATE_TEST_SUITE_P(
    Fields, SessionOptionsIsValid,
    ::testing::Values(
        SessionBad{"rate_hz", [](SessionOptions& o) { o.rate_hz = 15; }},
        SessionBad{"rate_hz", [](SessionOptions& o) { o.rate_hz = 0; }},
        SessionBad{"stopping_decel_mps2", [](SessionOptions& o) { o.stopping_decel_mps2 = 0.0; }},
        SessionBad{"stopping_decel_mps2", [](SessionOptions& o) { o.stopping_decel_mps2 = kNan; }},
        SessionBad{"reference_points", [](SessionOptions& o) { o.reference_points = 0; }},
        SessionBad{"reference_points", [](SessionOptions& o) { o.reference_points = 100000; }}),
    [](const auto& param_info) {
      return ParamName(param_info) + "_" + std::to_string(param_info.index);
    });

TEST(ApplyRate, ABadRateIsAConfigErrorNamingTheField) {
  SessionOptions o;
  o.rate_hz = 15;
  core::Scenario sc;
  try {
    ApplyRate(&o, &sc);
    FAIL() << "accepted 15 Hz";
  } catch (const core::ConfigError& e) {
    EXPECT_EQ(e.key(), "rate_hz");
    EXPECT_NE(std::string(e.what()).find("must be 10 or 20"), std::string::npos) << e.what();
  }
  o.rate_hz = 20;
  ApplyRate(&o, &sc);
  EXPECT_EQ(sc.step_ms, 50);
}

}  // namespace
}  // namespace ecovil::vil
