#include "core/check.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>

namespace ecovil::core {
namespace {

using ::testing::HasSubstr;

struct Inner {
  double tol = 1.0;
  bool IsValid(std::string* why) const { return tol >= 0.0 || Invalid(why, "tol", "must be >= 0"); }
};

struct Outer {
  int depth = 1;
  Inner inner;
  bool IsValid(std::string* why) const {
    if (depth < 1) return Invalid(why, "depth", "must be >= 1");
    return NestedValid(inner, "inner", why);
  }
};

int Demanding(int x) {
  ECOVIL_DEMAND(x > 0);
  return x;
}

TEST(EcovilDemand, PassesWhenTheInvariantHolds) { EXPECT_EQ(Demanding(3), 3); }

TEST(EcovilDemandDeathTest, AbortsNamingTheConditionAndTheLine) {
  ::testing::FLAGS_gtest_death_test_style = "threadsafe";
  EXPECT_DEATH((void)Demanding(0), "check_test.cpp:[0-9]+: ECOVIL_DEMAND\\(x > 0\\) failed");
}

TEST(EcovilThrowUnless, ThrowsInvalidArgumentNamingTheCondition) {
  EXPECT_NO_THROW(ECOVIL_THROW_UNLESS(1 + 1 == 2));
  try {
    ECOVIL_THROW_UNLESS(1 + 1 == 3);
    ADD_FAILURE() << "did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("check_test.cpp:"));
    EXPECT_THAT(std::string(e.what()), HasSubstr("'1 + 1 == 3'"));
  }
}

TEST(IsValid, NamesTheFieldOfANestedStruct) {
  Outer o;
  EXPECT_TRUE(o.IsValid(nullptr));
  o.inner.tol = -1.0;
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why, "inner.tol: must be >= 0");
  EXPECT_FALSE(o.IsValid(nullptr));  // why is optional
}

TEST(RequireValid, ThrowsAConfigErrorWithSourceKeyAndProblem) {
  Outer o;
  EXPECT_NO_THROW(RequireValid(o, "OuterOptions"));
  o.depth = 0;
  try {
    RequireValid(o, "OuterOptions");
    ADD_FAILURE() << "did not throw";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "OuterOptions");
    EXPECT_EQ(e.key(), "depth");
    EXPECT_EQ(e.problem(), "must be >= 1");
    EXPECT_EQ(std::string(e.what()), "OuterOptions: depth: must be >= 1");
  }
  // A configuration error is the caller's: catchable as std::invalid_argument.
  EXPECT_THROW(RequireValid(o, "OuterOptions"), std::invalid_argument);
}

}  // namespace
}  // namespace ecovil::core
