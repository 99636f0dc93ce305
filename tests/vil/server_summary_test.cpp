// The end-of-session outputs of `ecovil serve` (vil/server.h) name every fault counter of the
// list (bridge/messages.h): the text summary and session.json's "faults" object.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>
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

TEST(ServerSummary, JsonNamesTheEgoSubject) {
  ServerSummary s;
  s.ego_subject = "CN=alpha";
  EXPECT_EQ(nlohmann::json::parse(ServerSummaryJson(s)).at("ego_subject"), "CN=alpha");
}

TEST(EgoSubjectName, TakesCnNameOrNameAndRefusesAnythingElseNamingIt) {
  EXPECT_EQ(EgoSubjectName("CN=alpha"), "alpha");
  EXPECT_EQ(EgoSubjectName("car_7-b"), "car_7-b");
  for (const char* bad : {"", "CN=", "al pha", "CN=a,O=x", "a/b", "cn=alpha"}) {
    try {
      (void)EgoSubjectName(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(std::string("'") + bad + "'"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_THROW((void)EgoSubjectName(std::string(65, 'a')), std::invalid_argument);
}

}  // namespace
}  // namespace ecovil::vil
