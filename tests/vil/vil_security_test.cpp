// DDS Security end to end (issue 9): tools/vil-security.sh makes the CA, governance, permissions
// and the identities server and car; `ecovil serve --security DIR/server` and
// `ecovil_standin --security DIR/car` run a session. Refused, each as a separate process
// (vil_attacker): a participant without credentials (it can neither read the car's samples nor
// get one in), a participant with a certificate of another CA, and the car's own identity trying
// to write the reference (its permissions deny it). The refusals show in the server's status
// (security_refusals) and log, and no attacker sample ever reaches the ego's reader.

#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "bridge/security.h"
#include "bridge/vil_bridge.h"
#include "core/scenario.h"
#include "test_dirs.h"
#include "vil_test_util.h"

namespace ecovil::vil {
namespace {

using namespace std::chrono_literals;
using bridge::EgoHealth;

const std::string kScenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml";

void InitSecurity(const std::string& dir) {
  const std::string cmd = "bash " + std::string(ECOVIL_SOURCE_DIR) +
                          "/tools/vil-security.sh init " + dir + " > " + dir + ".log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << testing::ReadAll(dir + ".log");
  for (const char* f : bridge::kSecurityFiles) {
    ASSERT_TRUE(std::filesystem::exists(dir + "/server/" + f)) << f;
    ASSERT_TRUE(std::filesystem::exists(dir + "/car/" + f)) << f;
  }
  ASSERT_FALSE(std::filesystem::exists(dir + "/car/ca_key.pem")) << "the CA key stays off the car";
}

const bridge::SessionStatus* StatusAt(const std::vector<bridge::SessionStatus>& st,
                                      std::int64_t t) {
  const bridge::SessionStatus* best = nullptr;
  for (const auto& s : st) {
    if (s.stamp_ns <= t) best = &s;
  }
  return best;
}

TEST(VilSecurity, OnlyTheCarWithItsIdentityDrivesAndEveryStrangerIsRefusedVisibly) {
  if (bridge::SecurityPluginDir().empty())
    GTEST_SKIP() << "Cyclone DDS Security plugins not installed";
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(bridge::testing::kVilDomains + 11);
  const std::string d = std::to_string(domain);
  const std::string dir = ecovil::testing::FreshTestDir("vil_security");
  std::filesystem::create_directories(dir);
  InitSecurity(dir + "/sec");
  InitSecurity(dir + "/other");  // another project: another CA
  const core::Scenario sc = core::LoadScenario(kScenario);

  testing::SessionMonitor monitor(domain, dir + "/sec/car");
  const auto server =
      testing::Spawn({ECOVIL_EXE, "serve", kScenario, "--rate", "10", "--domain", d,
                      "--ego-controller", "cav", "--duration-s", "17", "--out", dir + "/serve",
                      "--no-plot", "--security", dir + "/sec/server"},
                     dir + "/serve.out");
  ASSERT_GT(server.pid, 0);
  std::this_thread::sleep_for(1500ms);
  std::vector<std::string> car_args = {
      ECOVIL_STANDIN_EXE, "--domain-id",   d, "--rate-hz", "10", "--duration-s", "14",
      "--security",       dir + "/sec/car"};
  for (const auto& a : testing::StandinStartArgs(sc)) car_args.push_back(a);
  const auto car = testing::Spawn(car_args, dir + "/car.out");
  ASSERT_GT(car.pid, 0);
  std::this_thread::sleep_for(4s);  // handshakes done, the car bound and driving

  auto attack = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args = {VIL_ATTACKER_EXE, name, "--domain", d};
    args.insert(args.end(), extra.begin(), extra.end());
    const auto p =
        testing::Spawn(args, dir + "/attack_" + std::to_string(extra.size()) + name + ".out");
    EXPECT_EQ(testing::WaitExit(p, 15000), 0) << name;
    return testing::ReadAll(p.output_path);
  };
  // 1. No credentials: tries to read the car's publisher_id for 5 s, then writes with it.
  const std::int64_t t_plain = bridge::NowNs();
  const std::string plain = attack("spoof-publisher", {"--rate-hz", "100", "--duration-s", "1"});
  const std::int64_t t_plain_end = bridge::NowNs();
  // security_refusals counts refused participants, not log lines (issue 21): the next attacker's
  // refusal must not fall into the window of this one's.
  std::this_thread::sleep_for(1s);
  // 2. A certificate of another CA.
  const std::string other = attack("same-key-flood", {"--rate-hz", "100", "--duration-s", "2",
                                                      "--security", dir + "/other/car"});
  const std::int64_t t_other_end = bridge::NowNs();
  // 3. The car's identity writing the reference.
  const std::string car_ref =
      attack("rogue-reference", {"--rate-hz", "50", "--duration-s", "1", "--speed-mps", "25",
                                 "--security", dir + "/sec/car"});

  EXPECT_EQ(testing::WaitExit(car, 20000), 0) << testing::ReadAll(car.output_path);
  EXPECT_EQ(testing::WaitExit(server, 20000), 0) << testing::ReadAll(server.output_path);
  monitor.Stop();
  const testing::Observed seen = monitor.Take();
  const std::string log = testing::ReadAll(server.output_path);
  std::printf("%s\n%s\n%s\n%s\n%s", log.c_str(), testing::ReadAll(car.output_path).c_str(),
              plain.c_str(), other.c_str(), car_ref.c_str());

  EXPECT_NE(log.find("DDS Security ON"), std::string::npos);
  EXPECT_NE(log.find("[secure] t "), std::string::npos);
  // The car works: the secure monitor sees the session, the ego ok, nearly all samples accepted.
  ASSERT_GT(seen.status.size(), 100u);
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));
  EXPECT_TRUE(summary["security"].get<bool>());
  EXPECT_EQ(summary["collisions"].get<int>(), 0);
  EXPECT_GE(summary["faults"]["samples_accepted"].get<int>(), 110)
      << "14 s at 10 Hz, minus the handshake";
  const bridge::SessionStatus* mid = StatusAt(seen.status, t_other_end);
  ASSERT_NE(mid, nullptr);
  EXPECT_EQ(mid->ego_health, EgoHealth::kOk);
  // No attacker sample reached the ego's reader at all (security stopped them before the filter).
  EXPECT_EQ(summary["faults"]["rejected_foreign_writer"].get<int>(), 0);
  EXPECT_EQ(summary["faults"]["rejected_unknown_vehicle"].get<int>(), 0);
  // 1. Without credentials: nothing read, the refusal counted while it was there.
  EXPECT_NE(plain.find("car_publisher_id=0\n"), std::string::npos) << "it read the car's samples";
  const bridge::SessionStatus* before = StatusAt(seen.status, t_plain);
  const bridge::SessionStatus* after_plain = StatusAt(seen.status, t_plain_end + 500'000'000);
  ASSERT_TRUE(before != nullptr && after_plain != nullptr);
  EXPECT_GT(after_plain->faults.security_refusals, before->faults.security_refusals);
  // 2. Another CA: the handshake is refused, in the log and the status.
  const bridge::SessionStatus* after_other = StatusAt(seen.status, t_other_end + 500'000'000);
  ASSERT_NE(after_other, nullptr);
  EXPECT_GT(after_other->faults.security_refusals, after_plain->faults.security_refusals);
  EXPECT_NE(log.find("andshake"), std::string::npos);
  // 3. The car may not write the reference: its writer is refused by access control.
  EXPECT_NE(car_ref.find("refused=1"), std::string::npos) << car_ref;
  EXPECT_NE(car_ref.find("Not Allowed By Security"), std::string::npos) << car_ref;
  EXPECT_NE(log.find("security refusals"), std::string::npos);
}

TEST(VilSecurity, MissingIdentityFilesAreAClearError) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_security_bad");
  std::filesystem::create_directories(dir + "/empty");
  const auto p = testing::Spawn(
      {ECOVIL_EXE, "serve", kScenario, "--domain",
       std::to_string(bridge::testing::TestDomain(bridge::testing::kVilDomains + 12)),
       "--duration-s", "1", "--out", dir + "/serve", "--security", dir + "/empty"},
      dir + "/serve.out");
  EXPECT_NE(testing::WaitExit(p, 30000), 0);
  const std::string out = testing::ReadAll(p.output_path);
  EXPECT_NE(out.find("identity_ca.pem is missing"), std::string::npos) << out;
}

}  // namespace
}  // namespace ecovil::vil
