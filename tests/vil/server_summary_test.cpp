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

TEST(ServerSummary, JsonNamesTheEgoSubject) {
  ServerSummary s;
  s.ego_subject = "CN=alpha";
  EXPECT_EQ(nlohmann::json::parse(ServerSummaryJson(s)).at("ego_subject"), "CN=alpha");
}

TEST(ServerSummary, JsonHoldsTheEgoEventsAndTheWritersClaimedIdentity) {
  ServerSummary s;
  s.ego_events.push_back({12.5, 42, "confirm", "operator confirmed participant P"});
  bridge::ParticipantInfo p;
  p.prefix[0] = 0x01;
  p.host = "vm";
  p.name = "ecovil_car ego";
  s.ego_writer_participant = p;
  const auto j = nlohmann::json::parse(ServerSummaryJson(s));
  ASSERT_EQ(j.at("ego_events").size(), 1u);
  EXPECT_EQ(j["ego_events"][0]["kind"], "confirm");
  EXPECT_EQ(j["ego_events"][0]["sim_time_s"].get<double>(), 12.5);
  EXPECT_EQ(j["ego_writer_participant"]["host"], "vm");
  EXPECT_EQ(j["ego_writer_participant"]["name"], "ecovil_car ego");
  EXPECT_EQ(j["ego_writer_participant"]["participant"], "01000000:00000000:00000000");
  EXPECT_TRUE(j["ego_writer_participant"]["claimed"].get<bool>());
  EXPECT_TRUE(nlohmann::json::parse(ServerSummaryJson(ServerSummary{}))["ego_writer_participant"]
                  .is_null());
  s.ego_writer = "01000000:00000000:00000000:00000602";
  const std::string text = FormatServerSummary(s);
  EXPECT_NE(text.find("ego writer 01000000:00000000:00000000:00000602: participant "
                      "01000000:00000000:00000000, name 'ecovil_car ego', host vm (claimed by the "
                      "participant)"),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("operator: 1 confirm(s), 0 release(s)"), std::string::npos) << text;
}

TEST(OperatorCommand, ParsesConfirmConfirmPrefixReleaseStatusAndBlankLines) {
  OperatorCommand c;
  EXPECT_EQ(ParseOperatorCommand("confirm", &c), "");
  EXPECT_EQ(c.kind, OperatorCommandKind::kConfirm);
  EXPECT_FALSE(c.has_prefix);
  EXPECT_EQ(ParseOperatorCommand("  confirm 0110a2b3:c4d5e6f7:01000000\r", &c), "");
  EXPECT_EQ(c.kind, OperatorCommandKind::kConfirm);
  ASSERT_TRUE(c.has_prefix);
  EXPECT_EQ(bridge::GuidPrefixText(c.prefix), "0110a2b3:c4d5e6f7:01000000");
  EXPECT_EQ(ParseOperatorCommand("release", &c), "");
  EXPECT_EQ(c.kind, OperatorCommandKind::kRelease);
  EXPECT_EQ(ParseOperatorCommand("status ", &c), "");
  EXPECT_EQ(c.kind, OperatorCommandKind::kStatus);
  EXPECT_EQ(ParseOperatorCommand(" \t", &c), "");
  EXPECT_EQ(c.kind, OperatorCommandKind::kNone);
}

TEST(OperatorCommand, AnythingElseIsAnErrorNamingTheLineAndNoCommand) {
  OperatorCommand c;
  for (const char* bad : {"confrim", "release now", "status x", "CONFIRM", "confirm a b"}) {
    const std::string e = ParseOperatorCommand(bad, &c);
    EXPECT_NE(e.find(std::string("unknown command '") + bad + "'"), std::string::npos) << e;
    EXPECT_EQ(c.kind, OperatorCommandKind::kNone) << bad;
  }
  const std::string e = ParseOperatorCommand("confirm 0110a2b3", &c);
  EXPECT_NE(e.find("'0110a2b3' is not a participant's GUID prefix"), std::string::npos) << e;
  EXPECT_EQ(c.kind, OperatorCommandKind::kNone);
  // A long line from stdin is named, bounded.
  const std::string flood = ParseOperatorCommand(std::string(5000, 'x'), &c);
  EXPECT_LT(flood.size(), 200u);
}

}  // namespace
}  // namespace ecovil::vil
