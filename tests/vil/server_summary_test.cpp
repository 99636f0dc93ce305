// The end-of-session outputs of `ecovil serve` (vil/server.h) name every fault counter of the
// list (bridge/messages.h): the text summary and session.json's "faults" object.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "vil/server.h"

namespace ecovil::vil {
namespace {

ServerSummary WithDistinctCounters(std::vector<std::pair<std::string, std::uint64_t>>* expected) {
  ServerSummary s;
  std::uint64_t v = 1000;
#define ECOVIL_SET_COUNTER(C, name) \
  s.faults.name = ++v;              \
  expected->emplace_back(#name, s.faults.name);
  ECOVIL_FAULT_COUNTERS_FIELDS(ECOVIL_SET_COUNTER, )
#undef ECOVIL_SET_COUNTER
  return s;
}

TEST(ServerSummary, TextNamesEveryFaultCounterWithItsValue) {
  std::vector<std::pair<std::string, std::uint64_t>> expected;
  const std::string text = FormatServerSummary(WithDistinctCounters(&expected));
  ASSERT_EQ(expected.size(), static_cast<std::size_t>(bridge::kFaultCounterCount));
  for (const auto& [name, value] : expected) {
    EXPECT_NE(text.find(name + " " + std::to_string(value)), std::string::npos) << name << "\n"
                                                                                << text;
  }
}

TEST(ServerSummary, JsonHoldsEveryFaultCounterInListOrder) {
  std::vector<std::pair<std::string, std::uint64_t>> expected;
  const auto j = nlohmann::ordered_json::parse(ServerSummaryJson(WithDistinctCounters(&expected)));
  const auto& faults = j.at("faults");
  ASSERT_EQ(faults.size(), expected.size());
  std::size_t i = 0;
  for (const auto& [name, value] : faults.items()) {
    EXPECT_EQ(name, expected[i].first);
    EXPECT_EQ(value.get<std::uint64_t>(), expected[i].second) << name;
    ++i;
  }
}

}  // namespace
}  // namespace ecovil::vil
