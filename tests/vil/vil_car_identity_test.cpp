// Per-car identities end to end (issue 21, part C): tools/vil-security.sh add-car DIR NAME, a
// server configured for car alpha (its ego state read in the DDS partition car_alpha only,
// BridgeOptions::ego_partition, as `ecovil serve --ego-subject alpha` sets it) and stand-in cars
// as separate processes, DDS Security on loopback. The server is a VilBridge in the test process
// (no SUMO): it takes the ego samples, publishes a reference (hold until bound, then 5 m/s),
// status and surroundings every 100 ms, and records what it took and its guard's events.
//
//   OnlyCarAlphaIsBound      car beta (its own identity, started first, at the start pose), the
//                            generic DIR/car, beta's identity claiming car_alpha (refused by its
//                            own library: a clear error) and beta's identity with an access-control
//                            plugin that skips that local check (tests/vil/permissive_ac.c: the
//                            server's side refuses it) are never matched nor bound; then car
//                            alpha is bound and drives, >= 95 % of its samples taken, no jump
//   TwoCopiesOfAlpha         two stand-ins with alpha's identity files: neither is bound, one
//                            ALARM names both participants; once one leaves the other is bound
//
// Both fail before part C: no partition (the stand-in has no --car, every identity publishes the
// ego state in the default partition) and the first claimant was bound at once.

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
#include <memory>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/security.h"
#include "bridge/vil_bridge.h"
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

TEST(VilCarIdentity, OnlyCarAlphaIsBoundAndDrivesNoOtherIdentityIsEverMatched) {
  if (bridge::SecurityPluginDir().empty())
    GTEST_SKIP() << "Cyclone DDS Security plugins not installed";
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(19);
  const std::string dir = ecovil::testing::FreshTestDir("vil_car_identity");
  std::filesystem::create_directories(dir);
  const std::string sec = dir + "/sec";
  MakeIdentities(sec, {"alpha", "beta"});

  Server server(domain, sec + "/server");
  // Up first, all at the start pose: car beta as itself, the generic car, beta's identity
  // claiming car alpha (its library refuses the writer), and the same with a library that does
  // not check its own writers (the server's access control must refuse it).
  const Child beta = Car(domain, "beta", sec + "/cars/beta", 14, dir + "/beta");
  const Child generic = Car(domain, "", sec + "/car", 14, dir + "/generic");
  const Child beta_as_alpha = Car(domain, "alpha", sec + "/cars/beta", 5, dir + "/beta_as_alpha");
  const Child rogue =
      CarWithPermissiveLibrary(domain, "alpha", sec + "/cars/beta", 14, dir + "/rogue", dir);
  ASSERT_TRUE(beta.pid > 0 && generic.pid > 0 && beta_as_alpha.pid > 0 && rogue.pid > 0);
  EXPECT_EQ(testing::WaitExit(beta_as_alpha, 15000), 1);
  const std::string refused = testing::ReadAll(beta_as_alpha.output_path);
  EXPECT_NE(refused.find("do not allow publishing the ego state in the DDS partition 'car_alpha'"),
            std::string::npos)
      << refused;
  EXPECT_NE(refused.find(sec + "/cars/beta"), std::string::npos) << refused;
  // The rogue's writer exists (its library allowed it) and publishes.
  ASSERT_TRUE(bridge::testing::WaitUntil(
      [&] {
        return testing::ReadAll(rogue.output_path).find("DDS Security ON") != std::string::npos;
      },
      10000));
  std::this_thread::sleep_for(5s);  // handshakes done; every one of them is publishing
  EXPECT_EQ(server.bridge().EgoWriters().total, 0u) << "a writer other than car alpha's matched";
  EXPECT_EQ(server.bridge().EgoWriterCounters().bound_writer, 0u);
  EXPECT_TRUE(server.TakenSamples().empty());

  // Car alpha: bound (after the claim window) and driving.
  const Child alpha = Car(domain, "alpha", sec + "/cars/alpha", 9, dir + "/alpha");
  ASSERT_GT(alpha.pid, 0);
  ASSERT_TRUE(bridge::testing::WaitUntil(
      [&] { return server.bridge().EgoWriterCounters().bound_writer != 0; }, 12000))
      << testing::ReadAll(alpha.output_path);
  EXPECT_EQ(testing::WaitExit(alpha, 20000), 0) << testing::ReadAll(alpha.output_path);
  std::this_thread::sleep_for(300ms);
  server.Stop();
  for (const Child* c : {&beta, &generic, &rogue}) EXPECT_EQ(testing::WaitExit(*c, 15000), 0);
  const std::string rogue_out = testing::ReadAll(rogue.output_path);
  const auto at = rogue_out.find("samples_published=");
  ASSERT_NE(at, std::string::npos) << rogue_out;
  EXPECT_GT(std::stol(rogue_out.substr(at + 18)), 100) << "the rogue did publish in car_alpha";

  const bridge::WriterGuardCounters g = server.bridge().EgoWriterCounters();
  EXPECT_EQ(server.bridge().EgoWriters().total, 1u) << "only car alpha's writer ever matched";
  EXPECT_EQ(g.hand_overs, 0u);
  EXPECT_EQ(g.two_claimants, 0u);
  EXPECT_EQ(g.foreign_writer, 0u);
  const std::vector<Server::Taken> taken = server.TakenSamples();
  ASSERT_GT(taken.size(), 40u);
  // Every sample taken is car alpha's, from the bound writer; the ego never jumps.
  double max_step_m = 0.0;
  for (std::size_t i = 0; i < taken.size(); ++i) {
    EXPECT_EQ(taken[i].sample.publication_handle, taken[0].sample.publication_handle);
    if (i > 0)
      max_step_m = std::max(max_step_m,
                            std::hypot(taken[i].sample.state.x_m - taken[i - 1].sample.state.x_m,
                                       taken[i].sample.state.y_m - taken[i - 1].sample.state.y_m));
  }
  EXPECT_LT(max_step_m, 1.5) << "5 m/s at 10 Hz: 0.5 m a sample";
  EXPECT_GT(taken.back().sample.state.x_m, 10.0) << "car alpha drove the server's reference";
  // >= 95 % of car alpha's samples taken once it is bound (its own CSV: what it published).
  const std::int64_t from = taken.front().sample.state.stamp_ns;
  const std::int64_t to = taken.back().sample.state.stamp_ns;
  const std::size_t published = CsvRowsBetween(dir + "/alpha.csv", from, to);
  ASSERT_GT(published, 40u);
  EXPECT_GE(static_cast<double>(taken.size()), 0.95 * static_cast<double>(published))
      << "published " << published;
  std::printf("car alpha: %zu of %zu samples taken once bound, largest step %.2f m\n", taken.size(),
              published, max_step_m);
}

TEST(VilCarIdentity, TwoCopiesOfAlphaAreNeitherBoundOneAlarmNamesBothUntilOneLeaves) {
  if (bridge::SecurityPluginDir().empty())
    GTEST_SKIP() << "Cyclone DDS Security plugins not installed";
  bridge::testing::UseLoopbackConfig();
  const int domain = bridge::testing::TestDomain(11);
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

}  // namespace
}  // namespace ecovil::vil
