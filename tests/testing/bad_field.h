#pragma once
// Parametrised "every field check rejects its bad value and names the field" tests of the
// IsValid(std::string*) shape (core/check.h): one bad field per test case.

#include <gtest/gtest.h>

#include <cctype>
#include <cmath>
#include <functional>
#include <string>

namespace ecovil::testing {

// A field name ("timing.step_tol_s") and how to spoil it in a default-constructed Options.
template <class Options>
struct BadField {
  std::string field;
  std::function<void(Options&)> spoil;
};

// The test name of a case: the field with every non-alphanumeric character as '_'.
template <class Options>
std::string ParamName(const ::testing::TestParamInfo<BadField<Options>>& info) {
  std::string name;
  for (char c : info.param.field) name += std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return name;
}

// The default Options are valid; spoiled, IsValid fails and its message starts with "field: ".
template <class Options>
void ExpectRejected(const BadField<Options>& bad) {
  Options o;
  ASSERT_TRUE(o.IsValid());
  bad.spoil(o);
  std::string why;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_EQ(why.substr(0, bad.field.size() + 2), bad.field + ": ") << why;
}

inline const double kNan = std::nan("");

}  // namespace ecovil::testing
