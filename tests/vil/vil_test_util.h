#pragma once
// Helpers of the VIL end-to-end tests: child processes (ecovil serve, ecovil_standin), the car's
// track start computed from the scenario's transform, and a status / reference monitor over DDS.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bridge/dds_test_util.h"
#include "bridge/vil_bridge.h"
#include "core/scenario.h"
#include "testing/process.h"
#include "testing/text.h"
#include "vil/frame.h"

namespace ecovil::vil::testing {

using ecovil::testing::Child;
using ecovil::testing::Spawn;
using ecovil::testing::WaitExit;
inline constexpr auto ReadAll = &ecovil::testing::ReadText;

// Occurrences of what in text (log lines of a kind).
inline std::size_t Count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = text.find(what); p != std::string::npos; p = text.find(what, p + 1)) ++n;
  return n;
}

// Standin options that start the car where the scenario's ego departs (front bumper at
// start_signal - 5 - N * queue_spacing on the lane centre, heading east), in its track frame.
inline std::vector<std::string> StandinStartArgs(const core::Scenario& sc) {
  // Imported networks: the route frame (x = distance along the route), string on the first edge.
  const double x = sc.QueueHeadM() - 5.0 - sc.virtual_vehicles * sc.queue_spacing_m;
  const Pose track = NetworkToTrack({x, kLaneCentreY_m, 90.0}, TrackTransform::FromScenario(sc.vil));
  auto num = [](double v) {
    std::ostringstream o;
    o.precision(17);
    o << v;
    return o.str();
  };
  return {"--origin-x-m", num(track.x_m), "--origin-y-m", num(track.y_m), "--heading-deg", num(track.heading_deg)};
}

// One row of the stand-in's --csv output (its columns: tools/standin): the sample's stamp, the
// reference speed the car was following and its true speed.
struct CarRow {
  std::int64_t stamp_ns;
  double ref_speed_mps;
  double true_speed_mps;
};

inline std::vector<CarRow> ReadCarCsv(const std::string& path) {
  std::vector<CarRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string cell; std::getline(ss, cell, ',');) f.push_back(cell);
    if (f.size() < 14) continue;
    rows.push_back({std::stoll(f[1]), std::stod(f[10]), std::stod(f[13])});
  }
  return rows;
}

// Everything the car side saw of the session status and reference.
struct Observed {
  std::vector<bridge::SessionStatus> status;
  std::vector<bridge::EgoReference> references;
  std::vector<bridge::Surroundings> surroundings;  // kept only when the monitor is asked to
};

// Listens on the car's topics (a CarBridge that never publishes an ego state) until stopped.
class SessionMonitor {
 public:
  // security_dir: a DDS Security identity (DIR/car) for a secure session; empty: plain.
  // keep_surroundings: Observed::surroundings holds every Surroundings received (else drained).
  explicit SessionMonitor(int domain_id, std::string security_dir = "",
                          bool keep_surroundings = false)
      : security_dir_(std::move(security_dir)),
        keep_surroundings_(keep_surroundings),
        thread_([this, domain_id] { Run(domain_id); }) {}
  ~SessionMonitor() { Stop(); }
  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }
  Observed Take() {
    std::lock_guard<std::mutex> lock(mu_);
    return observed_;
  }

 private:
  void Run(int domain_id) {
    bridge::BridgeOptions o;
    o.domain_id = static_cast<dds_domainid_t>(domain_id);
    o.security_dir = security_dir_;
    bridge::CarBridge car(o);
    bridge::SessionStatus st;
    bridge::EgoReference ref;
    while (!stop_) {
      (void)car.WaitForData(20'000'000);
      std::lock_guard<std::mutex> lock(mu_);
      while (car.TakeStatus(&st)) observed_.status.push_back(st);
      while (car.TakeReference(&ref)) observed_.references.push_back(ref);
      bridge::Surroundings sur;
      while (car.TakeSurroundings(&sur)) {
        if (keep_surroundings_) observed_.surroundings.push_back(sur);
      }
    }
  }
  std::string security_dir_;
  bool keep_surroundings_ = false;
  std::atomic<bool> stop_{false};
  std::mutex mu_;
  Observed observed_;
  std::thread thread_;
};

}  // namespace ecovil::vil::testing
