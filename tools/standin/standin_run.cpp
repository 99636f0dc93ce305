#include "standin/standin_run.h"

#include <time.h>
#include <unistd.h>

#include <cmath>
#include <deque>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "bridge/security.h"
#include "bridge/vil_bridge.h"

namespace ecovil::standin {
namespace {

constexpr std::int64_t kNsPerMs = 1'000'000;

// Distinct per program start (and per simulated restart): the server tells publishers apart by it.
std::uint64_t NewPublisherId() {
  std::random_device rd;
  const std::uint64_t r = (static_cast<std::uint64_t>(rd()) << 32) ^ rd();
  return r ^ (static_cast<std::uint64_t>(::getpid()) << 48) ^
         static_cast<std::uint64_t>(bridge::NowNs());
}

std::unique_ptr<bridge::CarBridge> MakeBridge(const StandinOptions& o) {
  bridge::BridgeOptions b;
  b.domain_id = o.domain_id < 0 ? DDS_DOMAIN_DEFAULT : static_cast<dds_domainid_t>(o.domain_id);
  if (o.ros2_names) b.naming = bridge::TopicNaming::kRos2;
  b.ego_id = o.ego_id;
  b.qos.ego_period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.rate_hz));
  b.qos.ego_deadline_periods = o.deadline_periods;
  b.security_dir = o.security_dir;
  b.server_writer_pin = o.server_writer;
  if (!o.car.empty()) b.ego_partition = bridge::CarPartition(o.car);
  // Incompatible QoS (e.g. this rate against the server's) and refused reference writers: at once.
  b.on_event = [](const std::string& m) {
    std::fprintf(stderr, "ecovil_standin: %s\n", m.c_str());
    std::fflush(stderr);
  };
  try {
    return std::make_unique<bridge::CarBridge>(b);
  } catch (const bridge::DdsError& e) {
    // The identity's permissions refuse the ego-state writer in this partition (issue 21: car
    // NAME of add-car may publish in car_NAME only, init's DIR/car in the default partition).
    if (e.code() != DDS_RETCODE_NOT_ALLOWED_BY_SECURITY ||
        std::string_view(e.what()).find("dds_create_writer") == std::string_view::npos)
      throw;
    const std::string where = b.ego_partition.empty()
                                  ? "the default partition"
                                  : "the DDS partition '" + b.ego_partition + "'";
    throw std::runtime_error(
        "the permissions of the identity " + o.security_dir +
        " do not allow publishing the ego state in " + where +
        (o.car.empty()
             ? " (an identity of tools/vil-security.sh add-car DIR NAME publishes only "
               "in car_NAME: add --car NAME)"
             : " (--car " + o.car + " needs the identity of tools/vil-security.sh add-car DIR " +
                   o.car + ": --security DIR/cars/" + o.car + ")") +
        ": " + e.what());
  }
}

std::int64_t MonotonicNs() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1'000'000'000 + ts.tv_nsec;
}

void SleepUntil(std::int64_t t_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(t_ns / 1'000'000'000);
  ts.tv_nsec = static_cast<long>(t_ns % 1'000'000'000);
  // EINTR (a signal) returns early on purpose: the loop then looks at the stop flag.
  (void)clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
}

// Closes the CSV file.
struct FileCloser {
  void operator()(std::FILE* f) const {
    if (f != nullptr) std::fclose(f);
  }
};

struct Pending {
  bridge::EgoState state;
  core::SimTimeMs publish_at_ms;
};

}  // namespace

RunSummary RunStandin(const StandinOptions& o, const std::atomic<bool>& stop) {
  Validate(o);
  RunSummary sum;
  StandinCar car(o);
  FaultSchedule faults(o);
  std::mt19937_64 jitter_rng(o.seed ^ 0x9E3779B97F4A7C15ull);
  std::uniform_real_distribution<double> jitter(-o.jitter_ms, o.jitter_ms);

  std::fprintf(stderr, o.security_dir.empty()
                           ? "ecovil_standin: PLAIN DDS (no security): development on loopback only\n"
                           : "ecovil_standin: DDS Security ON (identity %s)\n",
               o.security_dir.c_str());
  if (!o.car.empty())
    std::fprintf(stderr, "ecovil_standin: car %s: the ego state in the DDS partition %s\n",
                 o.car.c_str(), bridge::CarPartition(o.car).c_str());
  std::unique_ptr<bridge::CarBridge> link = MakeBridge(o);
  std::uint64_t publisher_id = NewPublisherId();
  std::uint32_t sequence = 0;
  core::SimTimeMs restart_until_ms = -1;  // silent (no participant) until then
  std::deque<Pending> queue;
  std::unique_ptr<std::FILE, FileCloser> csv;
  const bool cruise = o.controller == ControllerKind::kCruise;
  if (!o.csv_path.empty()) {
    csv.reset(std::fopen(o.csv_path.c_str(), "w"));
    if (!csv) throw std::runtime_error("--csv: cannot write '" + o.csv_path + "'");
    std::fprintf(
        csv.get(),
        "t_ms,stamp_ns,publisher_id,sequence_number,x_m,y_m,heading_deg,speed_mps,accel_mps2,"
        "route_position_m,ref_speed_mps,ref_accel_mps2,true_position_m,true_speed_mps\n");
  }

  const std::int64_t period_ns = static_cast<std::int64_t>(std::llround(1e9 / o.rate_hz));
  const std::int64_t step_ns = o.model_step_ms * kNsPerMs;
  const core::SimTimeMs end_ms = o.duration_s > 0.0 ? core::FromSeconds(o.duration_s)
                                                    : std::numeric_limits<core::SimTimeMs>::max();
  const std::int64_t start_ns = MonotonicNs();
  std::int64_t next_measure_ns = 0;  // car time of the next measurement
  core::SimTimeMs t_ms = 0;
  bridge::EgoReference ref;
  bridge::Surroundings sur;
  bridge::SessionStatus status;
  // Every signal's SPaT is drained each step (the reader keeps at most kCarMaxSpatSignals).
  std::vector<bridge::SignalTiming> spat(bridge::kCarMaxSpatSignals);
  bool warned_stamp = false;

  while (!stop.load() && t_ms < end_ms) {
    // References: the newest one since the previous step.
    if (link && link->TakeReference(&ref)) car.OnReference(ref, t_ms);
    // Every server topic is drained each step, so no reader holds stale data.
    if (link) {
      if (link->TakeStatus(&status)) ++sum.status_received;
      sum.spat_received += link->TakeSpat(spat);
    }
    if (link && link->TakeSurroundings(&sur)) {
      ++sum.surroundings_received;
      if (o.phase_lead_ms > 0.0) {
        // Phase alignment: sur.stamp_ns is the server's next tick deadline (wall clock). Measure
        // so that the sample is published phase_lead_ms (+ the simulated latency) before it; a
        // stamp more than 1 s from now is not a deadline (refused, counted, warned once).
        PhaseClock clock;
        clock.now_wall_ns = bridge::NowNs();
        clock.now_loop_ns = MonotonicNs() - start_ns;
        clock.step_ns = step_ns;
        clock.period_ns = period_ns;
        const auto lead_ns = static_cast<std::int64_t>((o.phase_lead_ms + o.latency_ms) * 1e6);
        if (const auto target = PhaseTarget(sur.stamp_ns, lead_ns, clock)) {
          next_measure_ns = *target;
        } else {
          ++sum.phase_stamps_refused;
          if (!warned_stamp) {
            std::fprintf(stderr,
                         "ecovil_standin: WARNING: surroundings stamp %lld ns is more than 1 s "
                         "from now (%lld ns): not a tick deadline, the sample phase is kept "
                         "(counted in phase_stamps_refused)\n",
                         static_cast<long long>(sur.stamp_ns),
                         static_cast<long long>(clock.now_wall_ns));
            std::fflush(stderr);
            warned_stamp = true;
          }
        }
      }
    }

    // Restart: drop the participant (the server sees the writer vanish), come back with a new id.
    if (faults.TakeRestart(t_ms)) {
      link.reset();
      queue.clear();
      restart_until_ms = t_ms + core::FromSeconds(o.restart_gap_s);
      ++sum.restarts;
    }
    if (!link && t_ms >= restart_until_ms) {
      link = MakeBridge(o);
      publisher_id = NewPublisherId();
      sequence = 0;
    }

    // Measure at the publishing rate.
    const std::int64_t t_ns = t_ms * kNsPerMs;
    if (t_ns >= next_measure_ns) {
      next_measure_ns = (o.phase_lead_ms > 0.0 ? t_ns : next_measure_ns) + period_ns;
      if (!link || faults.InDropout(t_ms)) {
        ++sum.samples_dropped;
      } else {
        bridge::EgoState s = car.Measure();
        s.publisher_id = publisher_id;
        s.sequence_number = sequence++;
        s.stamp_ns = bridge::NowNs();
        if (faults.TakeNan(t_ms)) {
          s.speed_mps = std::numeric_limits<double>::quiet_NaN();
          ++sum.nan_injected;
        }
        if (const double jump_m = faults.TakeJump(t_ms); jump_m != 0.0) {
          double x0 = 0.0, y0 = 0.0, x1 = 0.0, y1 = 0.0;
          car.TrackToMap(0.0, &x0, &y0);
          car.TrackToMap(jump_m, &x1, &y1);
          s.x_m += x1 - x0;
          s.y_m += y1 - y0;
          s.route_position_m += jump_m;
          ++sum.jumps_injected;
        }
        const double delay_ms =
            std::max(0.0, o.latency_ms + (o.jitter_ms > 0.0 ? jitter(jitter_rng) : 0.0));
        queue.push_back({s, t_ms + static_cast<core::SimTimeMs>(std::llround(delay_ms))});
      }
    }

    // Publish what is due (jitter may reorder samples: realistic, the server must cope).
    for (auto it = queue.begin(); it != queue.end();) {
      if (it->publish_at_ms <= t_ms) {
        if (link && link->PublishEgoState(it->state)) {
          ++sum.samples_published;
          if (csv) {
            const bridge::EgoState& e = it->state;
            std::fprintf(csv.get(),
                         "%lld,%lld,%llu,%u,%.4f,%.4f,%.2f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f,%.4f\n",
                         static_cast<long long>(t_ms), static_cast<long long>(e.stamp_ns),
                         static_cast<unsigned long long>(e.publisher_id), e.sequence_number, e.x_m,
                         e.y_m, e.heading_deg, e.speed_mps, e.accel_mps2, e.route_position_m,
                         cruise ? o.cruise_speed_mps : car.reference_speed_mps(),
                         cruise ? 0.0 : car.reference_accel_mps2(), car.state().position_m,
                         car.state().speed_mps);
          }
        }
        it = queue.erase(it);
      } else {
        ++it;
      }
    }

    (void)car.Step(t_ms, o.model_step_ms);
    t_ms += o.model_step_ms;
    const std::int64_t deadline_ns = start_ns + t_ms * kNsPerMs;  // absolute: no drift
    if (MonotonicNs() > deadline_ns + step_ns) ++sum.overruns;
    SleepUntil(deadline_ns);
  }

  sum.stopped_by_signal = stop.load();
  sum.references_received = car.references_received();
  if (link) {
    const bridge::WriterGuardCounters g = link->ReferenceWriterCounters();
    sum.references_from_other_writers = g.foreign_writer + g.unverified_writer;
    const bridge::WriterGuardCounters sp = link->SpatWriterCounters();
    const bridge::WriterGuardCounters su = link->SurroundingsWriterCounters();
    const bridge::WriterGuardCounters st = link->StatusWriterCounters();
    sum.spat_refused = sp.refused();
    sum.surroundings_refused = su.refused();
    sum.status_refused = st.refused();
    sum.claimants = g.claimants + sp.claimants + su.claimants + st.claimants;
    sum.server_writer = link->BoundServerText();
  }
  sum.final_position_m = car.state().position_m;
  sum.final_speed_mps = car.state().speed_mps;
  sum.elapsed_s = static_cast<double>(MonotonicNs() - start_ns) * 1e-9;
  return sum;
}

void PrintSummary(const RunSummary& s, std::FILE* out) {
  std::fprintf(out, "samples_published=%llu\n",
               static_cast<unsigned long long>(s.samples_published));
  std::fprintf(out, "samples_dropped=%llu\n", static_cast<unsigned long long>(s.samples_dropped));
  std::fprintf(out, "references_received=%llu\n",
               static_cast<unsigned long long>(s.references_received));
  std::fprintf(out, "references_from_other_writers=%llu\n",
               static_cast<unsigned long long>(s.references_from_other_writers));
  const auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  std::fprintf(out, "spat_refused=%llu\n", u(s.spat_refused));
  std::fprintf(out, "surroundings_refused=%llu\n", u(s.surroundings_refused));
  std::fprintf(out, "status_refused=%llu\n", u(s.status_refused));
  std::fprintf(out, "claimants=%llu\n", u(s.claimants));
  std::fprintf(out, "spat_received=%llu\n", u(s.spat_received));
  std::fprintf(out, "surroundings_received=%llu\n", u(s.surroundings_received));
  std::fprintf(out, "status_received=%llu\n", u(s.status_received));
  std::fprintf(out, "phase_stamps_refused=%llu\n", u(s.phase_stamps_refused));
  std::fprintf(out, "server_writer=%s\n",
               s.server_writer.empty() ? "none" : s.server_writer.c_str());
  std::fprintf(out, "restarts=%llu\n", static_cast<unsigned long long>(s.restarts));
  std::fprintf(out, "nan_injected=%llu\n", static_cast<unsigned long long>(s.nan_injected));
  std::fprintf(out, "jumps_injected=%llu\n", static_cast<unsigned long long>(s.jumps_injected));
  std::fprintf(out, "overruns=%llu\n", static_cast<unsigned long long>(s.overruns));
  std::fprintf(out, "final_position_m=%.3f\n", s.final_position_m);
  std::fprintf(out, "final_speed_mps=%.3f\n", s.final_speed_mps);
  std::fprintf(out, "elapsed_s=%.3f\n", s.elapsed_s);
  std::fprintf(out, "stopped_by_signal=%d\n", s.stopped_by_signal ? 1 : 0);
  std::fflush(out);
}

}  // namespace ecovil::standin
