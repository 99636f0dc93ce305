// Per-car identities end to end (issue 21, part C): tools/vil-security.sh add-car DIR NAME and
// `ecovil serve --security DIR/server --ego-subject alpha` (the ego state read in the DDS
// partition car_alpha only, BridgeOptions::ego_partition), stand-in cars as separate processes,
// DDS Security on loopback.
//
//   ServeForSubjectAlpha...  car beta (its own identity, up first at the start pose), the generic
//                            DIR/car, and beta's identity claiming car_alpha with an access-control
//                            plugin that skips the check of its own writers (permissive_ac.c: the
//                            server's access control refuses it) are never matched nor bound;
//                            beta's identity claiming car_alpha with the builtin library is a clear
//                            error; car alpha is bound and drives, >= 95 % of its samples accepted
//                            once bound, no jump, no collision
//   TwoCopiesOfAlpha...      two stand-ins with alpha's identity files: neither is bound, one ALARM
//                            names both participants; first against a VilBridge in the test
//                            process that holds the cars at the start pose (the other copy is
//                            bound once one leaves), then against `ecovil serve`
//
// Both fail before part C: the stand-in had no --car, every identity published the ego state in
// the default partition, serve had no --ego-subject and the first claimant was bound at once.

#include <dds/dds.h>
#include <gtest/gtest.h>
#include <signal.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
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
using testing::Child;

void Shell(const std::string& cmd, const std::string& log) {
  ASSERT_EQ(std::system((cmd + " > " + log + " 2>&1").c_str()), 0) << testing::ReadAll(log);
}

// DIR: init, then cars alpha and beta.
void MakeIdentities(const std::string& dir, const std::vector<std::string>& cars) {
  const std::string tool = "bash " + std::string(ECOVIL_SOURCE_DIR) + "/tools/vil-security.sh";
  Shell(tool + " init " + dir, dir + ".init.log");
  for (const auto& c : cars) Shell(tool + " add-car " + dir + " " + c, dir + "." + c + ".log");
}

// The server's side: a VilBridge for car alpha, ticking at 10 Hz in its own thread.
class Server {
 public:
  struct Taken {
    bridge::EgoSample sample;
    std::uint64_t bound_writer;
  };

  Server(int domain, const std::string& security_dir) {
    bridge::BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(domain);
    o.security_dir = security_dir;
    o.ego_partition = bridge::CarPartition("alpha");
    // The stand-in's default track: (0, 0), at rest.
    o.ego_arming = bridge::BridgeOptions::ArmingPose{0.0, 0.0, 5.0, 3.0};
    o.on_event = [this](const std::string& m) {
      std::lock_guard<std::mutex> lock(mu_);
      events_.push_back(m);
      std::fprintf(stderr, "server event: %s\n", m.c_str());
    };
    bridge_ = std::make_unique<bridge::VilBridge>(o);
    thread_ = std::thread([this] { Run(); });
  }
  ~Server() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  bridge::VilBridge& bridge() { return *bridge_; }
  std::vector<std::string> Events() {
    std::lock_guard<std::mutex> lock(mu_);
    return events_;
  }
  std::vector<Taken> TakenSamples() {
    std::lock_guard<std::mutex> lock(mu_);
    return taken_;
  }
  // The GUID prefixes of the ego reader's matched writers right now.
  std::vector<std::string> MatchedParticipants() const {
    std::vector<std::string> out;
    dds_instance_handle_t hs[16];
    const dds_return_t n = dds_get_matched_publications(bridge_->ego_reader_handle(), hs, 16);
    for (dds_return_t i = 0; i < n && i < 16; ++i) {
      dds_builtintopic_endpoint_t* ep =
          dds_get_matched_publication_data(bridge_->ego_reader_handle(), hs[i]);
      if (ep == nullptr) continue;
      bridge::GuidPrefix p{};
      std::memcpy(p.data(), ep->key.v, p.size());
      out.push_back(bridge::GuidPrefixText(p));
      dds_builtintopic_free_endpoint(ep);
    }
    return out;
  }

 private:
  void Run() {
    std::array<bridge::EgoSample, 8> buf;
    bridge::EgoReference ref;
    ref.vehicle_id = bridge::FixedId("ego");
    bridge::SessionStatus status;
    status.session_id = bridge::FixedId("identity-test");
    status.ego_id = bridge::FixedId("ego");
    bridge::Surroundings sur;
    sur.ego_id = bridge::FixedId("ego");
    for (std::uint64_t tick = 0; !stop_; ++tick) {
      const std::int64_t now = bridge::NowNs();
      const std::size_t n = bridge_->TakeEgoSamples(buf, now);
      const std::uint64_t bound = bridge_->EgoWriterCounters().bound_writer;
      {
        std::lock_guard<std::mutex> lock(mu_);
        for (std::size_t i = 0; i < n; ++i) taken_.push_back({buf[i], bound});
      }
      for (std::size_t i = 0; i < n; ++i) bridge_->NoteAcceptedEgoWriter(buf[i].publication_handle);
      // Hold the car until it is bound, then 5 m/s.
      ref.tick = status.tick = sur.tick = tick;
      ref.stamp_ns = status.stamp_ns = sur.stamp_ns = now;
      ref.sim_time_ms = status.sim_time_ms = sur.sim_time_ms =
          static_cast<std::int64_t>(tick) * 100;
      ref.speed_mps = bound != 0 ? 5.0 : 0.0;
      ref.accel_mps2 = 0.0;
      (void)bridge_->PublishReference(ref);
      (void)bridge_->PublishStatus(status);
      (void)bridge_->PublishSurroundings(sur);
      std::this_thread::sleep_for(100ms);
    }
  }

  std::mutex mu_;
  std::vector<std::string> events_;
  std::vector<Taken> taken_;
  std::atomic<bool> stop_{false};
  // Destroyed before the event log its listeners write to; the thread is joined before (Stop).
  std::unique_ptr<bridge::VilBridge> bridge_;
  std::thread thread_;
};

Child Car(int domain, const std::string& name, const std::string& identity, double duration_s,
          const std::string& out, std::vector<std::string> extra = {}) {
  std::vector<std::string> a = {ECOVIL_STANDIN_EXE,
                                "--domain-id",
                                std::to_string(domain),
                                "--rate-hz",
                                "10",
                                "--duration-s",
                                std::to_string(duration_s),
                                "--security",
                                identity,
                                "--csv",
                                out + ".csv"};
  if (!name.empty()) {
    a.push_back("--car");
    a.push_back(name);
  }
  a.insert(a.end(), extra.begin(), extra.end());
  return testing::Spawn(a, out + ".out");
}

// A car whose own access-control plugin lets it create any writer (permissive_ac.c): the
// security plugin directory of the child holds the builtin authentication and cryptography
// plugins and the permissive access control.
Child CarWithPermissiveLibrary(int domain, const std::string& name, const std::string& identity,
                               double duration_s, const std::string& out, const std::string& dir) {
  const std::string real = bridge::SecurityPluginDir();
  const std::string libs = dir + "/permissive_libs";
  std::filesystem::create_directories(libs);
  for (const char* f : {"libdds_security_auth.so", "libdds_security_crypto.so"})
    std::filesystem::create_symlink(real + "/" + f, libs + "/" + f);
  std::filesystem::create_symlink(VIL_PERMISSIVE_AC_LIB, libs + "/libdds_security_ac.so");
  ::setenv("ECOVIL_DDS_SECURITY_LIB_DIR", libs.c_str(), 1);
  ::setenv("ECOVIL_REAL_DDS_AC", (real + "/libdds_security_ac.so").c_str(), 1);
  Child c = Car(domain, name, identity, duration_s, out);
  ::unsetenv("ECOVIL_DDS_SECURITY_LIB_DIR");
  ::unsetenv("ECOVIL_REAL_DDS_AC");
  return c;
}

std::size_t CsvRowsBetween(const std::string& path, std::int64_t from_ns, std::int64_t to_ns) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header: t_ms,stamp_ns,...
  std::size_t n = 0;
  while (std::getline(in, line)) {
    const auto c0 = line.find(',');
    if (c0 == std::string::npos) continue;
    const std::int64_t stamp = std::stoll(line.substr(c0 + 1));
    n += stamp >= from_ns && stamp <= to_ns ? 1 : 0;
  }
  return n;
}

std::size_t CountWith(const std::vector<std::string>& events, const std::string& text) {
  std::size_t n = 0;
  for (const auto& e : events) n += e.find(text) != std::string::npos ? 1 : 0;
  return n;
}

// ---- the same with `ecovil serve --security DIR/server --ego-subject alpha` (part D's flag) ----

const std::string kScenario = std::string(ECOVIL_SOURCE_DIR) + "/scenarios/vil-short.yaml";

Child Serve(int domain, double duration_s, const std::string& dir, const std::string& sec) {
  return testing::Spawn(
      {ECOVIL_EXE, "serve", kScenario, "--rate", "10", "--domain", std::to_string(domain),
       "--ego-controller", "cav", "--duration-s", std::to_string(duration_s), "--out",
       dir + "/serve", "--no-plot", "--security", sec + "/server", "--ego-subject", "alpha"},
      dir + "/serve.out");
}

// A stand-in at the scenario's start pose.
Child CarAtStart(int domain, const std::string& name, const std::string& identity,
                 double duration_s, const std::string& out) {
  return Car(domain, name, identity, duration_s, out,
             testing::StandinStartArgs(core::LoadScenario(kScenario)));
}

std::vector<nlohmann::json> EventsOfKind(const nlohmann::json& summary, const std::string& kind) {
  std::vector<nlohmann::json> out;
  for (const auto& e : summary["ego_events"]) {
    if (e["kind"].get<std::string>() == kind) out.push_back(e);
  }
  return out;
}

TEST(VilCarIdentity, ServeForSubjectAlphaBindsCarAlphaAndNeverBetaNorTheGenericCar) {
  if (bridge::SecurityPluginDir().empty())
    GTEST_SKIP() << "Cyclone DDS Security plugins not installed";
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(19);
  const std::string dir = ecovil::testing::FreshTestDir("vil_car_identity_serve");
  std::filesystem::create_directories(dir);
  const std::string sec = dir + "/sec";
  MakeIdentities(sec, {"alpha", "beta"});

  const Child server = Serve(domain, 24, dir, sec);
  ASSERT_GT(server.pid, 0);
  std::this_thread::sleep_for(1500ms);
  // Up first, at the start pose: car beta, the generic car, beta's identity with a library that
  // does not check its own writers claiming car_alpha.
  const Child beta = CarAtStart(domain, "beta", sec + "/cars/beta", 20, dir + "/beta");
  const Child generic = CarAtStart(domain, "", sec + "/car", 20, dir + "/generic");
  const Child rogue =
      CarWithPermissiveLibrary(domain, "alpha", sec + "/cars/beta", 20, dir + "/rogue", dir);
  ASSERT_TRUE(beta.pid > 0 && generic.pid > 0 && rogue.pid > 0);
  // Beta's identity claiming car_alpha with the builtin library: refused at once, a clear error.
  const Child beta_as_alpha =
      CarAtStart(domain, "alpha", sec + "/cars/beta", 5, dir + "/beta_as_alpha");
  EXPECT_EQ(testing::WaitExit(beta_as_alpha, 15000), 1);
  const std::string refused = testing::ReadAll(beta_as_alpha.output_path);
  EXPECT_NE(refused.find("do not allow publishing the ego state in the DDS partition 'car_alpha'"),
            std::string::npos)
      << refused;
  EXPECT_NE(refused.find(sec + "/cars/beta"), std::string::npos) << refused;
  std::this_thread::sleep_for(4s);
  const Child alpha = CarAtStart(domain, "alpha", sec + "/cars/alpha", 15, dir + "/alpha");
  ASSERT_GT(alpha.pid, 0);
  EXPECT_EQ(testing::WaitExit(alpha, 25000), 0) << testing::ReadAll(alpha.output_path);
  for (const Child* c : {&beta, &generic, &rogue}) EXPECT_EQ(testing::WaitExit(*c, 20000), 0);
  EXPECT_EQ(testing::WaitExit(server, 30000), 0) << testing::ReadAll(server.output_path);
  const std::string log = testing::ReadAll(server.output_path);
  std::printf("%s\n", log.c_str());
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));

  EXPECT_EQ(summary["collisions"].get<int>(), 0);
  EXPECT_EQ(summary["ego_subject"].get<std::string>().find("alpha") != std::string::npos, true)
      << summary["ego_subject"];
  // Bound once (only car alpha's writer can be matched in car_alpha, see the faults below).
  const std::vector<nlohmann::json> bound = EventsOfKind(summary, "bound");
  ASSERT_EQ(bound.size(), 1u) << summary["ego_events"].dump(1);
  EXPECT_NE(bound[0]["text"].get<std::string>().find("CN=alpha"), std::string::npos)
      << bound[0]["text"];
  const auto& f = summary["faults"];
  EXPECT_EQ(f["rejected_foreign_writer"].get<int>(), 0) << "no other writer ever reached the ego";
  EXPECT_EQ(f["rejected_position_jump"].get<int>(), 0) << "no ego jump";
  EXPECT_EQ(f["writer_hand_overs"].get<int>(), 0);
  EXPECT_EQ(summary["ego_claimants"].get<int>(), 0);
  // >= 95 % of car alpha's samples accepted once bound (one sample of window edge allowed).
  const std::int64_t bound_ns = bound[0]["stamp_ns"].get<std::int64_t>();
  const std::size_t published =
      CsvRowsBetween(dir + "/alpha.csv", bound_ns, std::numeric_limits<std::int64_t>::max());
  const double accepted = f["samples_accepted"].get<double>();
  ASSERT_GT(published, 80u);
  EXPECT_GE(accepted, 0.95 * static_cast<double>(published) - 1.0) << "published " << published;
  std::printf("serve --ego-subject alpha: %.0f of car alpha's %zu samples accepted once bound\n",
              accepted, published);
}

// Two copies of alpha against a server in the test process that holds the cars at the start pose
// (reference 0 m/s until bound): neither bound, one ALARM naming both; once one leaves the other is
// bound.
void TwoCopiesAgainstTheBridge(int domain) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_car_identity_copies");
  std::filesystem::create_directories(dir);
  const std::string sec = dir + "/sec";
  MakeIdentities(sec, {"alpha"});

  // Both copies up before the server, at the start pose: the server's handshakes with them run
  // side by side and their first samples arrive within the claim window (1 s).
  const Child a1 = Car(domain, "alpha", sec + "/cars/alpha", 14, dir + "/alpha1");
  const Child a2 = Car(domain, "alpha", sec + "/cars/alpha", 30, dir + "/alpha2");
  ASSERT_TRUE(a1.pid > 0 && a2.pid > 0);
  std::this_thread::sleep_for(2s);
  Server server(domain, sec + "/server");
  ASSERT_TRUE(
      bridge::testing::WaitUntil([&] { return server.bridge().EgoWriters().current == 2; }, 10000));
  std::this_thread::sleep_for(4s);
  const std::vector<std::string> claimants = server.MatchedParticipants();
  ASSERT_EQ(claimants.size(), 2u);
  EXPECT_EQ(server.bridge().EgoWriterCounters().bound_writer, 0u) << "a copy was bound";
  EXPECT_TRUE(server.TakenSamples().empty());
  const std::vector<std::string> events = server.Events();
  ASSERT_EQ(CountWith(events, "ALARM: two participants claim the ego state"), 1u);
  for (const auto& e : events) {
    if (e.find("two participants claim") == std::string::npos) continue;
    EXPECT_NE(e.find(claimants[0]), std::string::npos) << e;
    EXPECT_NE(e.find(claimants[1]), std::string::npos) << e;
  }
  EXPECT_EQ(server.bridge().EgoWriterCounters().two_claimants, 1u);
  bridge::GuidPrefix p{}, r{};
  EXPECT_TRUE(server.bridge().PendingEgoParticipant(&p));
  EXPECT_TRUE(server.bridge().RivalEgoParticipant(&r));

  // The first copy stops (its participant leaves): the other one is bound.
  EXPECT_EQ(testing::WaitExit(a1, 20000), 0);
  ASSERT_TRUE(bridge::testing::WaitUntil(
      [&] { return server.bridge().EgoWriterCounters().bound_writer != 0; }, 8000));
  const std::vector<std::string> left = server.MatchedParticipants();
  ASSERT_EQ(left.size(), 1u);
  EXPECT_NE(server.bridge().BoundEgoWriterText().find(left[0]), std::string::npos);
  ::kill(a2.pid, SIGTERM);
  EXPECT_EQ(testing::WaitExit(a2, 10000), 0);
  server.Stop();
  EXPECT_EQ(CountWith(server.Events(), "ALARM: two participants claim the ego state"), 1u);
}

TEST(VilCarIdentity, TwoCopiesOfAlphaAreNeitherBoundAndOneAlarmNamesBoth) {
  if (bridge::SecurityPluginDir().empty())
    GTEST_SKIP() << "Cyclone DDS Security plugins not installed";
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(11);
  // 1. Against the bridge (the cars held at the start pose): the other copy bound once one leaves.
  TwoCopiesAgainstTheBridge(domain);
  if (HasFatalFailure()) return;
  // 2. Against `ecovil serve --ego-subject alpha`.
  const std::string dir = ecovil::testing::FreshTestDir("vil_car_identity_serve_copies");
  std::filesystem::create_directories(dir);
  const std::string sec = dir + "/sec";
  MakeIdentities(sec, {"alpha"});

  // Both copies up before the server, at the start pose.
  const Child a1 = CarAtStart(domain, "alpha", sec + "/cars/alpha", 12, dir + "/alpha1");
  const Child a2 = CarAtStart(domain, "alpha", sec + "/cars/alpha", 22, dir + "/alpha2");
  ASSERT_TRUE(a1.pid > 0 && a2.pid > 0);
  std::this_thread::sleep_for(1500ms);
  const Child server = Serve(domain, 19, dir, sec);
  ASSERT_GT(server.pid, 0);
  EXPECT_EQ(testing::WaitExit(a1, 20000), 0);
  const std::int64_t a1_gone_ns = bridge::NowNs();
  EXPECT_EQ(testing::WaitExit(server, 30000), 0) << testing::ReadAll(server.output_path);
  EXPECT_EQ(testing::WaitExit(a2, 20000), 0);
  const std::string log = testing::ReadAll(server.output_path);
  std::printf("%s\n", log.c_str());
  const nlohmann::json summary =
      nlohmann::json::parse(testing::ReadAll(dir + "/serve/session.json"));

  // One alarm, naming two distinct participants (GUID prefixes: three groups of 8 hex digits).
  ASSERT_EQ(testing::Count(log, "ALARM: two participants claim the ego state"), 1u) << log;
  const auto at = log.find("ALARM: two participants claim the ego state");
  const std::string line = log.substr(at, log.find('\n', at) - at);
  const std::regex prefix("participant ([0-9a-f]{8}:[0-9a-f]{8}:[0-9a-f]{8})");
  std::vector<std::string> named;
  for (auto it = std::sregex_iterator(line.begin(), line.end(), prefix);
       it != std::sregex_iterator(); ++it)
    named.push_back((*it)[1]);
  ASSERT_GE(named.size(), 2u) << line;
  EXPECT_NE(named[0], named[1]) << line;
  // Neither bound while both were there. (Serve's unbound reference let both copies roll off the
  // start pose meanwhile, so the remaining one may not arm again: that is the arming rule.)
  const std::vector<nlohmann::json> bound = EventsOfKind(summary, "bound");
  EXPECT_TRUE(bound.empty() ||
              bound[0]["stamp_ns"].get<std::int64_t>() > a1_gone_ns - 1'000'000'000)
      << "a copy was bound while both claimed the car: " << summary["ego_events"].dump(1);
  EXPECT_EQ(summary["faults"]["samples_accepted"].get<int>() > 0, !bound.empty());
  EXPECT_EQ(summary["collisions"].get<int>(), 0);
}

}  // namespace
}  // namespace ecovil::vil
