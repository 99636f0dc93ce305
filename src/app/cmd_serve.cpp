// `ecovil serve <scenario.yaml> --rate 10|20 --domain N --ego-controller
// none|av|cav|cav-q|cav-fuel`: the real-time vehicle-in-the-loop server (VIL.md). Runs until every
// vehicle arrived, --duration-s, or SIGINT / SIGTERM; then writes the run outputs and prints the
// session summary.

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include "app/cli_checks.h"
#include "app/command.h"
#include "bridge/security.h"
#include "core/scenario.h"
#include "vil/server.h"

namespace ecovil::app {
namespace {

std::atomic<bool> g_serve_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "the signal handler needs a lock-free flag");

extern "C" void OnServeSignal(int) { g_serve_stop.store(true); }

int CmdServe(int argc, char** argv) {
  CLI::App cli{"Run the real-time vehicle-in-the-loop server: SUMO corridor + DDS topics for one car."};
  vil::ServerOptions o;
  std::string ego = "none";
  bool no_plot = false;
  cli.add_option("scenario", o.scenario_file, "scenario YAML (e.g. scenarios/peachtree.yaml)")->required();
  cli.add_option("--rate", o.rate_hz, "tick rate [Hz] = 1 / SUMO step")->check(CLI::IsMember({10, 20}))
      ->capture_default_str();
  cli.add_option("--domain", o.domain_id,
                 "DDS domain id (0 .. 230, the range a DDS Security governance can cover)")
      ->check(CLI::Range(0, bridge::kMaxDomainId))
      ->capture_default_str();
  cli.add_flag("--ros2-names", o.ros2_names,
               "ROS 2 names: topics rt/ecovil/<name>, types ecovil_msgs::msg::dds_::<Type>_ "
               "(ros2/ecovil_msgs), plain CDR");
  cli.add_option("--ego-controller", ego,
                 "none: the car drives itself; av / cav / cav-q / cav-fuel: the server runs that "
                 "controller and publishes the "
                 "ego reference (hv is not supported: W99 cannot drive an injected vehicle)")
      ->capture_default_str();
  cli.add_option("--duration-s", o.duration_s,
                 "stop after this long (0: until all vehicles arrived; at most 86400)")
      ->check(Finite())
      ->check(CLI::Range(0.0, core::kMaxDuration_s));
  cli.add_option("--out", o.out_dir, "run directory (default: the scenario's output.dir)")
      ->check(OutputDir());
  cli.add_option("--rt-priority", o.rt_priority, "run the tick loop under SCHED_FIFO at this priority (0: off)")
      ->check(CLI::Range(0, 99))
      ->capture_default_str();
  double ahead_ms = 0.0;
  cli.add_option("--extrapolate-ahead-ms", ahead_ms,
                 "extrapolate the ego pose to the tick deadline + this (< 0: one step)")
      ->check(Finite())
      ->check(CLI::Range(-1e4, 1e4))
      ->capture_default_str();
  cli.add_option("--security", o.security_dir,
                 "DDS Security identity directory (tools/vil-security.sh init DIR, then DIR/server); without it "
                 "the server runs PLAIN DDS (development only, announced)");
  double spin_us = 0.0;
  cli.add_option("--spin-us", spin_us,
                 "spin instead of sleeping this long before each tick deadline")
      ->check(Finite())
      ->check(CLI::Range(0.0, 5000.0))
      ->capture_default_str();
  cli.add_flag("--defer-run-outputs", o.defer_run_outputs,
               "write only the recording live; `ecovil replay` writes FCD, tripinfo, trajectories, summary");
  bool publish_inline = false;
  cli.add_flag("--publish-inline", publish_inline, "DDS writes in the tick thread (default: a publisher thread)");
  bool no_status = false;
  cli.add_flag("--no-status-line", no_status, "no 1 Hz status line");
  cli.add_flag("--no-plot", no_plot, "skip the plots (timespace.png, run_panels.png / .svg)");
  cli.add_flag("--quiet", o.quiet, "print only errors");
  cli.add_option("--ego-writer", o.ego_writer_pin,
                 "only the DDS participant with this GUID prefix (24 hex digits, as the status "
                 "line's 'bound' prints it) may drive the ego");
  std::string ego_subject;
  cli.add_option("--ego-subject", ego_subject,
                 "with --security: only the car with this certificate subject (NAME, CN=NAME or "
                 "C=DE,O=ecovil,CN=NAME, "
                 "tools/vil-security.sh add-car DIR NAME) may drive the ego");
  cli.add_flag("--confirm-ego", o.confirm_ego,
               "bind the ego only after the operator types 'confirm' on stdin (the writer at the "
               "start pose is printed; commands: confirm, confirm PREFIX, release, status)");
  cli.add_flag("--operator-commands", o.read_commands,
               "read the operator's commands from stdin without --confirm-ego (release, status, "
               "confirm PREFIX)");
  cli.add_flag(
      "--gui", o.gui.enabled,
      "watch the session live in sumo-gui (needs a display; docs/watching-and-reopening.md)");
  cli.add_option("--gui-screenshot", o.gui.screenshot_file,
                 "with --gui: save a screenshot of the view (PNG)");
  cli.add_option("--gui-screenshot-at", o.gui.screenshot_s,
                 "simulation time of that screenshot [s] (default 60)")
      ->check(Finite())
      ->check(CLI::Range(0.0, 1e6));
  try {
    cli.parse(argc, argv);
    o.ego_controller = vil::ParseEgoControllerMode(ego);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "ecovil serve: error: %s\n", e.what());
    return kBadInputExitCode;
  }
  if (!o.security_dir.empty()) {
    const std::string problem = bridge::SecurityNamingProblem(
        o.ros2_names ? bridge::TopicNaming::kRos2 : bridge::TopicNaming::kEcovil);
    if (!problem.empty()) {
      std::fprintf(stderr, "ecovil serve: error: %s\n", problem.c_str());
      return kBadInputExitCode;
    }
  }
  if (bridge::GuidPrefix pin{};
      !o.ego_writer_pin.empty() && !bridge::ParseGuidPrefix(o.ego_writer_pin, &pin)) {
    std::fprintf(stderr,
                 "ecovil serve: error: --ego-writer: '%s' is not a DDS GUID prefix (24 hex digits, "
                 "e.g. 0110a2b3:c4d5e6f7:01000000)\n",
                 o.ego_writer_pin.c_str());
    return kBadInputExitCode;
  }
  if (!ego_subject.empty()) {
    if (o.security_dir.empty()) {
      std::fprintf(stderr,
                   "ecovil serve: error: --ego-subject needs --security DIR/server: a certificate "
                   "subject exists only under DDS Security\n");
      return kBadInputExitCode;
    }
    try {
      o.ego_subject = bridge::CarNameOfSubject(ego_subject);
    } catch (const std::invalid_argument& e) {
      std::fprintf(stderr, "ecovil serve: error: %s\n", e.what());
      return kBadInputExitCode;
    }
  }
  if (!o.gui.screenshot_file.empty() && !o.gui.enabled) {
    std::fprintf(stderr, "ecovil serve: error: --gui-screenshot needs --gui\n");
    return 2;
  }
  o.gui.delay_ms = 0;  // the tick loop paces the steps in real time already
  o.plot = !no_plot;
  o.status_line = !no_status;
  o.publish_thread = !publish_inline;
  o.spin_ns = static_cast<std::int64_t>(spin_us * 1e3);
  o.extrapolate_ahead_ns = ahead_ms < 0.0 ? -1 : static_cast<std::int64_t>(ahead_ms * 1e6);
  for (int i = 0; i < argc; ++i) o.command_line.emplace_back(argv[i]);

  struct sigaction sa {};
  sa.sa_handler = &OnServeSignal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;  // no SA_RESTART: clock_nanosleep returns EINTR and the loop sees the flag
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  int rc = 0;
  try {
    const vil::ServerSummary s = vil::RunServer(o, g_serve_stop);
    if (!o.quiet) std::fputs(vil::FormatServerSummary(s).c_str(), stdout);
  } catch (const std::exception& e) {
    rc = ErrorExit("serve", e);
  }
  if (o.gui.enabled) {
    // As `ecovil run --gui`: SUMO 1.15's static destructors abort at exit after libsumo's GUI
    // mode, and RunServer has closed every output (recording, session.json, SUMO's files).
    std::fflush(nullptr);
    std::_Exit(rc);
  }
  return rc;
}

const CommandRegistrar kRegistrar{"serve", "real-time vehicle-in-the-loop server (SUMO + DDS), records the session",
                                  &CmdServe};

}  // namespace
}  // namespace ecovil::app
