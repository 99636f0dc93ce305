// ecovil_standin: the stand-in car. Speaks the car's side of the VIL topics over DDS.
//   ecovil_standin --duration-s 30 --rate-hz 20 --latency-ms 20 --jitter-ms 5 --dropout 10:2

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <vector>

#include "bridge/security.h"
#include "standin/standin_run.h"

namespace {

std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void OnSignal(int) { g_stop.store(true); }

void InstallSignalHandlers() {
  struct sigaction sa {};
  sa.sa_handler = &OnSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: the loop's sleep is interrupted and sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ecovil::standin;
  StandinOptions o;
  std::vector<std::string> dropouts, jumps;
  std::string controller = "reference";
  std::string lane_schedule;

  CLI::App app{"ecovil stand-in car: simulates the ego vehicle and speaks the VIL DDS topics"};
  // Up to the domains the server (`serve --domain`) and the security governance accept.
  app.add_option("--domain-id", o.domain_id, "DDS domain id, -1 .. 230 (-1: Cyclone's default)")
      ->check(CLI::Range(-1, ecovil::bridge::kMaxDomainId));
  app.add_flag("--ros2-names", o.ros2_names, "ROS 2 topic / type names (as `ecovil serve --ros2-names`)");
  app.add_option("--ego-id", o.ego_id, "vehicle id published in the ego state")
      ->capture_default_str();
  app.add_option("--rate-hz", o.rate_hz, "ego-state publishing rate")->capture_default_str();
  app.add_option("--deadline-periods", o.deadline_periods,
                 "offered deadline in periods, 0 = none (must match the server)")
      ->capture_default_str();
  app.add_option("--model-step-ms", o.model_step_ms, "vehicle-model step and loop period")
      ->capture_default_str();
  app.add_option("--duration-s", o.duration_s, "run time; 0 = until SIGINT/SIGTERM")
      ->capture_default_str();
  app.add_option("--initial-position-m", o.initial_position_m, "start position along the track");
  app.add_option("--initial-speed-mps", o.initial_speed_mps, "start speed");
  app.add_option("--origin-x-m", o.origin_x_m, "track origin x in the map frame");
  app.add_option("--origin-y-m", o.origin_y_m, "track origin y in the map frame");
  app.add_option("--heading-deg", o.heading_deg, "track heading, navigational (90 = +x)")
      ->capture_default_str();
  app.add_option("--lane-schedule", lane_schedule,
                 "T1:L1,T2:L2,...  at T s (car time) move over 3 s to lane L (0 = rightmost, up to "
                 "3); the car drives (L + 0.5) x --lane-width left of the track line, lane 0 "
                 "before the first change; without it: no lateral offset");
  app.add_option("--lane-width", o.lane_width_m,
                 "lane width in m, 2 .. 6 (the scenario's "
                 "vil.lane_width_m)")
      ->capture_default_str();
  app.add_option("--latency-ms", o.latency_ms, "delay from measurement to publication");
  app.add_option("--jitter-ms", o.jitter_ms, "uniform +- jitter on the latency");
  app.add_option("--phase-lead-ms", o.phase_lead_ms,
                 "publish each sample this long before the server's tick deadline (learnt from the "
                 "surroundings' stamp); 0 = free-running")
      ->capture_default_str();
  app.add_option("--noise-position-m", o.noise_position_m, "position noise standard deviation");
  app.add_option("--noise-speed-mps", o.noise_speed_mps, "speed noise standard deviation");
  app.add_option("--noise-accel-mps2", o.noise_accel_mps2, "acceleration noise standard deviation");
  app.add_option("--seed", o.seed, "seed of noise and jitter")->capture_default_str();
  app.add_option("--dropout", dropouts, "A:B  stop publishing from t=A s for B s (repeatable)");
  app.add_option("--restart-at-s", o.restarts_at_s, "simulate a restart at t (repeatable)");
  app.add_option("--restart-gap-s", o.restart_gap_s, "silence during a restart")
      ->capture_default_str();
  app.add_option("--nan-at-s", o.nan_at_s, "publish one sample with NaN speed at t (repeatable)");
  app.add_option("--jump-at", jumps,
                 "T:M  shift one sample at t=T by M metres along the track (repeatable)");
  app.add_option("--controller", controller,
                 "reference (track the server) or cruise (own controller)")
      ->check(CLI::IsMember({"reference", "cruise"}))
      ->capture_default_str();
  app.add_option("--cruise-speed-mps", o.cruise_speed_mps, "target speed of the cruise controller")
      ->capture_default_str();
  app.add_option("--speed-gain-1ps", o.speed_gain_1ps,
                 "speed feedback gain k of u = a_ref + k (v_ref - v)")
      ->capture_default_str();
  app.add_option("--reference-timeout-s", o.reference_timeout_s,
                 "brake when the reference is older")
      ->capture_default_str();
  app.add_option("--lost-reference-decel-mps2", o.lost_reference_decel_mps2,
                 "braking without a reference")
      ->capture_default_str();

  app.add_option("--security", o.security_dir,
                 "DDS Security identity directory (tools/vil-security.sh init DIR, then DIR/car)");
  app.add_option("--car", o.car,
                 "car NAME of tools/vil-security.sh add-car DIR NAME: publish the ego state in the "
                 "DDS partition car_NAME (with --security DIR/cars/NAME; the server reads it with "
                 "`ecovil serve --ego-subject NAME`)");
  app.add_option("--server-writer", o.server_writer,
                 "GUID prefix (24 hex digits) of the server's participant, as `ecovil serve` "
                 "prints it: only its writers are followed (default: the first plausible reference "
                 "writer whose participant also writes status and surroundings)");
  app.add_option("--csv", o.csv_path, "write one row per published sample to this CSV file");

  try {
    app.parse(argc, argv);
    for (const auto& d : dropouts) o.dropouts.push_back(ParseDropout(d));
    for (const auto& j : jumps) o.jumps.push_back(ParseJump(j));
    if (app.count("--lane-schedule") > 0) o.lane_schedule = ParseLaneSchedule(lane_schedule);
    o.controller = controller == "cruise" ? ControllerKind::kCruise : ControllerKind::kReference;
    Validate(o);
    if (o.ros2_names && !o.security_dir.empty()) {  // as `ecovil serve` (bridge/security.h)
      throw std::invalid_argument(
          ecovil::bridge::SecurityNamingProblem(ecovil::bridge::TopicNaming::kRos2));
    }
  } catch (const CLI::ParseError& e) {
    // Prints the error (or the help); a bad argument exits 2, as every ecovil command does.
    return app.exit(e) == 0 ? 0 : 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ecovil_standin: error: %s\n", e.what());
    return 2;
  }

  InstallSignalHandlers();
  try {
    const RunSummary summary = RunStandin(o, g_stop);
    PrintSummary(summary, stdout);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ecovil_standin: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
