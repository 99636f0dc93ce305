// The DDS tests' domain ids (dds_test_util.h): a per-checkout base, ECOVIL_DDS_DOMAIN_BASE to
// choose it, ids within Cyclone's range and the test governance's.

#include <gtest/gtest.h>

#include <cstdlib>
#include <set>
#include <stdexcept>
#include <string>

#include "dds_test_util.h"

namespace ecovil::bridge::testing {
namespace {

TEST(TestDomain, TheEnvironmentChoosesTheBase) {
  EXPECT_EQ(TestDomainBaseFor("0", "/src/a"), 0);
  EXPECT_EQ(TestDomainBaseFor("17", "/src/a"), 17);
  EXPECT_EQ(TestDomainBaseFor("191", "/src/a"), kMaxTestDomainBase);
  // The largest base keeps every slot within the governance's 0 .. 230 (Cyclone: 0 .. 232).
  EXPECT_EQ(kMaxTestDomainBase + kTestDomainSlots - 1, 230);
}

TEST(TestDomain, ABadBaseIsAnErrorNamingTheVariable) {
  for (const char* bad : {"", "abc", "-1", "192", "12x", "1e2", " 5"}) {
    try {
      (void)TestDomainBaseFor(bad, "/src/a");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("ECOVIL_DDS_DOMAIN_BASE: '" + std::string(bad) + "'"),
                std::string::npos)
          << e.what();
    }
  }
}

TEST(TestDomain, WithoutTheVariableTheBaseDependsOnTheCheckout) {
  std::set<int> bases;
  for (const char* dir : {"/work/main", "/work/other", "/home/a/ecovil", "/home/b/ecovil", "/tmp/x",
                          "/tmp/y", "/srv/ci/ecovil", "/opt/ecovil"}) {
    const int base = TestDomainBaseFor(nullptr, dir);
    EXPECT_TRUE(base == 40 || base == 80 || base == 120 || base == 160) << dir << ": " << base;
    EXPECT_EQ(base, TestDomainBaseFor(nullptr, dir)) << "not deterministic";
    bases.insert(base);
  }
  EXPECT_GE(bases.size(), 2u) << "every checkout gets the same domains";
  // 40 .. 199: clear of hand-started sessions below and the fixed ids 213, 214, 219 above.
  EXPECT_LE(160 + kTestDomainSlots - 1, 199);
}

TEST(TestDomain, SlotsOfTheSuitesFitAndTheBaseIsApplied) {
  EXPECT_LT(kVilDomains + 12, kTestDomainSlots);  // tests/vil uses kVilDomains + 0 .. 12
  EXPECT_LT(kBridgeDomains + 10, kStandinDomains);
  EXPECT_LT(kStandinDomains + 6, kRos2Domains);
  EXPECT_LT(kRos2Domains + 1, kBenchDomains);
  EXPECT_LT(kBenchDomains + 1, kVilDomains);
  ::setenv("ECOVIL_DDS_DOMAIN_BASE", "100", 1);  // before the first TestDomain of this process
  EXPECT_EQ(TestDomain(0), 100);
  EXPECT_EQ(TestDomain(kVilDomains + 3), 127);
  EXPECT_THROW((void)TestDomain(kTestDomainSlots), std::invalid_argument);
  EXPECT_THROW((void)TestDomain(-1), std::invalid_argument);
}

}  // namespace
}  // namespace ecovil::bridge::testing
