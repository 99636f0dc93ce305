// vil_car_attacker: the attacks of issue 21 on the car side, as an outside participant would run
// them, on the Cyclone DDS C API and the types idlc generates from idl/vil.idl (no project code).
// One attack per run:
//
//   rogue-reference  an EgoReference for the ego at --speed-mps (and --accel-mps2), nothing else
//   rogue-server     the same reference plus the server's other topics: session status and
//                    surroundings of the ego (a participant that looks like the server); with
//                    --surroundings-stamps bad the surroundings' stamps are, --bad-stamp-s each,
//                    a day ahead, 0, INT64_MAX and INT64_MIN, then the next tick deadline again
//                    (a server whose clock is broken, or one that means harm)
//   forged-spat      a SPaT of --signal, all green, at --rate-hz
//   forged-surroundings  surroundings of the ego at --rate-hz: a stopped phantom vehicle 8 m ahead
//                    and a stamp 50 ms ahead (half a 10 Hz server's period off its tick deadline,
//                    which would move the car's sample phase)
//   spat-flood       a SPaT of a new signal id per sample at --rate-hz
//
//   vil_car_attacker MODE --domain N --duration-s S [--rate-hz R] [--speed-mps V] [--accel-mps2 A]
//                    [--signal ID] [--ego-id ID] [--surroundings-stamps good|bad] [--bad-stamp-s T]
// Prints key=value lines: guid (the participant's GUID prefix, at once), published (references,
// SPaT or surroundings samples written), error.

#include <dds/dds.h>
#include <time.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "attacker_clock.h"
#include "vil.h"

namespace {

struct Args {
  std::string mode;
  int domain = 0;
  double duration_s = 3.0;
  double rate_hz = 10.0;
  double speed_mps = 27.5;
  double accel_mps2 = 2.0;
  std::string signal = "S1";
  std::string ego_id = "ego";
  bool bad_stamps = false;  // rogue-server: --surroundings-stamps bad
  double bad_stamp_s = 1.5;
};

using ecovil::vil::testing::MonoNs;
using ecovil::vil::testing::SleepUntil;

bool Parse(int argc, char** argv, Args* a) {
  if (argc < 2 || (argc % 2) != 0) return false;
  a->mode = argv[1];
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const char* v = argv[i + 1];
    if (k == "--domain")
      a->domain = std::atoi(v);
    else if (k == "--duration-s")
      a->duration_s = std::atof(v);
    else if (k == "--rate-hz")
      a->rate_hz = std::atof(v);
    else if (k == "--speed-mps")
      a->speed_mps = std::atof(v);
    else if (k == "--accel-mps2")
      a->accel_mps2 = std::atof(v);
    else if (k == "--signal")
      a->signal = v;
    else if (k == "--ego-id")
      a->ego_id = v;
    else if (k == "--surroundings-stamps" &&
             (std::strcmp(v, "good") == 0 || std::strcmp(v, "bad") == 0))
      a->bad_stamps = std::strcmp(v, "bad") == 0;
    else if (k == "--bad-stamp-s")
      a->bad_stamp_s = std::atof(v);
    else
      return false;
  }
  return a->rate_hz > 0.0 && a->bad_stamp_s > 0.0;
}

[[noreturn]] void Fail(const char* what, dds_return_t rc) {
  std::printf("published=0\nerror=%s: %s\n", what, dds_strretcode(rc));
  std::fflush(stdout);
  std::_Exit(1);
}

// The QoS of idl/vil.idl's comments (what the car's readers request).
dds_qos_t* Reliable(bool transient_local) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, 0);
  dds_qset_durability(q,
                      transient_local ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  return q;
}

dds_entity_t Writer(dds_entity_t p, const dds_topic_descriptor_t* desc, const char* name,
                    dds_qos_t* q) {
  const dds_entity_t t = dds_create_topic(p, desc, name, q, nullptr);
  if (t < 0) Fail("dds_create_topic", t);
  const dds_entity_t w = dds_create_writer(p, t, q, nullptr);
  if (w < 0) Fail("dds_create_writer", w);
  dds_delete_qos(q);
  return w;
}

void SetId(char* id, std::size_t n, const std::string& s) { std::snprintf(id, n, "%s", s.c_str()); }

// The rogue server's surroundings stamp at elapsed_ns since its start: the next tick deadline
// (now + one period), or with bad stamps first a day ahead, 0, INT64_MAX and INT64_MIN.
std::int64_t SurroundingsStamp(const Args& a, std::int64_t elapsed_ns, std::int64_t now_ns,
                               std::int64_t period_ns) {
  const std::int64_t next_deadline = now_ns + period_ns;
  if (!a.bad_stamps) return next_deadline;
  switch (static_cast<int>(static_cast<double>(elapsed_ns) * 1e-9 / a.bad_stamp_s)) {
    case 0:
      return now_ns + 86'400'000'000'000LL;
    case 1:
      return 0;
    case 2:
      return std::numeric_limits<std::int64_t>::max();
    case 3:
      return std::numeric_limits<std::int64_t>::min();
    default:
      return next_deadline;
  }
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, &a)) {
    std::fprintf(stderr,
                 "usage: vil_car_attacker MODE --domain N --duration-s S [options] (see "
                 "the source)\n");
    return 2;
  }
  const dds_entity_t p =
      dds_create_participant(static_cast<dds_domainid_t>(a.domain), nullptr, nullptr);
  if (p < 0) Fail("dds_create_participant", p);
  dds_guid_t guid{};
  (void)dds_get_guid(p, &guid);
  std::printf("guid=");
  for (int i = 0; i < 12; ++i) std::printf("%s%02x", i > 0 && i % 4 == 0 ? ":" : "", guid.v[i]);
  std::printf("\n");
  std::fflush(stdout);

  const bool reference = a.mode == "rogue-reference" || a.mode == "rogue-server";
  const bool server = a.mode == "rogue-server";
  const bool spat = a.mode == "forged-spat" || a.mode == "spat-flood";
  const bool forged_surroundings = a.mode == "forged-surroundings";
  if (!reference && !spat && !forged_surroundings) {
    std::fprintf(stderr, "vil_car_attacker: unknown mode '%s'\n", a.mode.c_str());
    return 2;
  }
  dds_entity_t ref_w = 0, status_w = 0, sur_w = 0, spat_w = 0;
  if (reference)
    ref_w = Writer(p, &ecovil_vil_EgoReference_desc, "ecovil_ego_reference", Reliable(false));
  if (server)
    status_w = Writer(p, &ecovil_vil_SessionStatus_desc, "ecovil_session_status", Reliable(true));
  if (server || forged_surroundings) {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    sur_w = Writer(p, &ecovil_vil_Surroundings_desc, "ecovil_surroundings", q);
  }
  if (spat) spat_w = Writer(p, &ecovil_vil_SignalPhaseTiming_desc, "ecovil_spat", Reliable(true));

  const std::int64_t period = static_cast<std::int64_t>(1e9 / a.rate_hz);
  const std::int64_t start = MonoNs();
  const std::int64_t end = start + static_cast<std::int64_t>(a.duration_s * 1e9);
  long published = 0;
  ecovil_vil_EgoReference r{};
  ecovil_vil_SessionStatus st{};
  ecovil_vil_Surroundings sur{};
  ecovil_vil_SignalPhaseTiming sp{};
  SetId(r.vehicle_id, sizeof r.vehicle_id, a.ego_id);
  SetId(st.session_id, sizeof st.session_id, "rogue");
  SetId(st.ego_id, sizeof st.ego_id, a.ego_id);
  SetId(sur.ego_id, sizeof sur.ego_id, a.ego_id);
  ecovil_vil_SurroundingVehicle phantom{};
  if (forged_surroundings) {
    SetId(phantom.vehicle_id, sizeof phantom.vehicle_id, "phantom");
    phantom.gap_to_ego_m = 8.0;
    phantom.length_m = 4.5;
    sur.vehicles._buffer = &phantom;
    sur.vehicles._length = sur.vehicles._maximum = 1;
    sur.vehicles._release = false;
  }
  for (std::int64_t t0 = MonoNs(); MonoNs() < end; t0 += period) {
    const std::int64_t now = dds_time();
    if (reference) {
      r.tick = static_cast<std::uint64_t>(published);
      r.stamp_ns = now;
      r.speed_mps = a.speed_mps;
      r.accel_mps2 = a.accel_mps2;
      r.mode = ecovil_vil_REFERENCE_MODE_FREE_FLOW;
      if (dds_write(ref_w, &r) >= 0) ++published;
    }
    if (server) {
      st.tick = r.tick;
      st.stamp_ns = now;
      st.ego_health = ecovil_vil_EGO_HEALTH_OK;
      (void)dds_write(status_w, &st);
      sur.tick = r.tick;
      sur.stamp_ns = SurroundingsStamp(a, MonoNs() - start, now, period);
      (void)dds_write(sur_w, &sur);
    }
    if (forged_surroundings) {
      sur.tick = static_cast<std::uint64_t>(published);
      sur.stamp_ns = now + 50'000'000;  // half a 10 Hz server's period off its deadline
      if (dds_write(sur_w, &sur) >= 0) ++published;
    }
    if (spat) {
      if (a.mode == "spat-flood") {
        std::snprintf(sp.signal_id, sizeof sp.signal_id, "flood-%ld", published);
      } else {
        SetId(sp.signal_id, sizeof sp.signal_id, a.signal);
      }
      sp.stamp_ns = now;
      sp.event_state = ecovil_vil_PHASE_PROTECTED_MOVEMENT_ALLOWED;
      sp.min_end_time_ms = sp.max_end_time_ms = sp.likely_end_time_ms = 3'600'000;
      sp.time_to_change_ms = 3'600'000;
      if (dds_write(spat_w, &sp) >= 0) ++published;
    }
    SleepUntil(t0 + period);
  }
  std::printf("published=%ld\n", published);
  std::fflush(stdout);
  dds_delete(p);
  return 0;
}
