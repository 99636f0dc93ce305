// SecurityLog's parsing of Cyclone's log lines (issue 21): the last refusal keeps its beginning
// (Cyclone 0.10 reports a header size for a message that does not carry the header), and
// refusals are counted per refusing participant, not per line.

#include <gtest/gtest.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "bridge/security.h"

namespace ecovil::bridge {
namespace {

std::uint64_t Key(const std::string& s) { return SecurityLog::RefusalKey(s.data(), s.size()); }

TEST(SecurityLog, AHeaderIsSkippedOnlyWhenTheMessageCarriesIt) {
  const std::string bare =
      "Begin handshake reply failed: Certificate not valid: error: certificate signature failure; "
      "subject: /C=DE/O=ecovil/CN=car(code: 200)";
  EXPECT_EQ(SecurityLog::HeaderSize(bare.data(), bare.size(), 36), 0u) << "keeps 'Begin ...'";
  const std::string headed = "1703412345.123456 [195]        fsm: " + bare;
  EXPECT_EQ(SecurityLog::HeaderSize(headed.data(), headed.size(), 36), 36u);
  EXPECT_EQ(headed.substr(36), bare);
  EXPECT_EQ(SecurityLog::HeaderSize(bare.data(), bare.size(), 0), 0u);
}

TEST(SecurityLog, RefusalsAreKeyedByTheRefusedParticipant) {
  // One participant's lines (two of its readers) share a key; another participant has its own.
  const std::string a1 =
      "Non secure remote reader 110cf1a:2213a2e4:8efcdfcf:301c4 is not allowed.connect_writer_with_"
      "proxy_reader (wr b9b3234e:e7d447a0:ac86e8e6:301c3) with (prd "
      "110cf1a:2213a2e4:8efcdfcf:301c4)";
  const std::string a2 = "Non secure remote writer 110cf1a:2213a2e4:8efcdfcf:502 is not allowed";
  const std::string b = "Non secure remote writer 1109999:2213a2e4:8efcdfcf:502 is not allowed";
  EXPECT_EQ(Key(a1), Key(a2));
  EXPECT_NE(Key(a1), Key(b));
  // A failed handshake names no GUID: its certificate subject is the key.
  const std::string h1 =
      "Begin handshake reply failed: Certificate not valid: error: certificate signature failure; "
      "subject: /C=DE/O=ecovil/CN=car(code: 200)";
  const std::string h2 =
      "Begin handshake request failed: Certificate not valid: error: x; subject: "
      "/C=DE/O=ecovil/CN=car(code: 201)";
  const std::string h3 = "Begin handshake reply failed: x; subject: /C=DE/O=evil/CN=car(code: 200)";
  EXPECT_EQ(Key(h1), Key(h2));
  EXPECT_NE(Key(h1), Key(h3));
  EXPECT_NE(Key(h1), Key(a1));
}

}  // namespace
}  // namespace ecovil::bridge

namespace ecovil::bridge {
namespace {

// Per-car identities (issue 21): the partition of car NAME, and --ego-subject's forms.
TEST(CarIdentity, PartitionOfACarNameAndItsValidation) {
  EXPECT_EQ(CarPartition("alpha"), "car_alpha");
  EXPECT_EQ(CarPartition("Car_7-b"), "car_Car_7-b");
  EXPECT_EQ(CarPartition(std::string(64, 'a')), "car_" + std::string(64, 'a'));
  for (const std::string bad : {"", "al pha", "alpha*", "car/x", "server", "ca", "ü"}) {
    try {
      (void)CarPartition(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("'" + bad + "'"), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW((void)CarPartition(std::string(65, 'a')), std::invalid_argument);
}

TEST(CarIdentity, EgoSubjectTakesTheNameTheCnOrTheWholeSubject) {
  EXPECT_EQ(CarNameOfSubject("alpha"), "alpha");
  EXPECT_EQ(CarNameOfSubject("CN=alpha"), "alpha");
  EXPECT_EQ(CarNameOfSubject("C=DE,O=ecovil,CN=alpha"), "alpha");
  EXPECT_EQ(CarNameOfSubject("C=DE, O=ecovil, CN=alpha"), "alpha");
  for (const std::string bad : {"CN=", "CN=al pha", "O=other,CN=alpha", "CN=server", "x=alpha"}) {
    try {
      (void)CarNameOfSubject(bad);
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("--ego-subject '" + bad + "'"), std::string::npos)
          << e.what();
    }
  }
}

}  // namespace
}  // namespace ecovil::bridge
