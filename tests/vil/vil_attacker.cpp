// vil_attacker: the attacks of issue 9 as an outside client would run them, on the Cyclone DDS C
// API and the types idlc generates from idl/vil.idl (no project code). One attack per run:
//
//   same-key-flood     publish the ego's key at --rate-hz from a second writer, pose (--x-m, --y-m)
//   spoof-publisher    read the car's publisher_id off the topic, then publish with it, stamps
//                      --lead-ms ahead, pose --jump-m ahead of the car's
//   unknown-id-flood   a new vehicle id per sample at --rate-hz
//   rogue-reference    publish an EgoReference for the ego at --speed-mps
//   other-type         a writer of another type name (evil::EgoState) on the ego-state topic
//   no-deadline        an ego-state writer that offers no deadline (--deadline-ms 0) or a longer
//   one
//
//   vil_attacker MODE --domain N --duration-s S [--security DIR] [...]
// Prints key=value lines: published, refused (1 when DDS refused to create the participant or
// writer, e.g. by access control), error, car_publisher_id.

#include <dds/dds.h>
#include <time.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "attacker.h"
#include "attacker_clock.h"
#include "vil.h"

namespace {

struct Args {
  std::string mode;
  int domain = 0;
  double duration_s = 3.0;
  double rate_hz = 1000.0;
  double x_m = 0.0, y_m = 0.0, heading_deg = 90.0, speed_mps = 10.0;
  double lead_ms = 150.0, jump_m = 30.0;
  double deadline_ms = 0.0;
  std::string security;
  std::string ego_id = "ego";
};

using ecovil::vil::testing::MonoNs;
using ecovil::vil::testing::SleepUntil;

bool Parse(int argc, char** argv, Args* a) {
  if (argc < 2) return false;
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
    else if (k == "--x-m")
      a->x_m = std::atof(v);
    else if (k == "--y-m")
      a->y_m = std::atof(v);
    else if (k == "--heading-deg")
      a->heading_deg = std::atof(v);
    else if (k == "--speed-mps")
      a->speed_mps = std::atof(v);
    else if (k == "--lead-ms")
      a->lead_ms = std::atof(v);
    else if (k == "--jump-m")
      a->jump_m = std::atof(v);
    else if (k == "--deadline-ms")
      a->deadline_ms = std::atof(v);
    else if (k == "--security")
      a->security = v;
    else if (k == "--ego-id")
      a->ego_id = v;
    else
      return false;
  }
  return true;
}

void SetSecurity(dds_qos_t* q, const std::string& dir) {
  const std::string lib = "/usr/lib/x86_64-linux-gnu/libddsc0debian/";
  const char* env = std::getenv("ECOVIL_DDS_SECURITY_LIB_DIR");
  const std::string l = env != nullptr ? std::string(env) + "/" : lib;
  dds_qset_prop(q, "dds.sec.auth.library.path", (l + "libdds_security_auth.so").c_str());
  dds_qset_prop(q, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(q, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(q, "dds.sec.crypto.library.path", (l + "libdds_security_crypto.so").c_str());
  dds_qset_prop(q, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(q, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(q, "dds.sec.access.library.path", (l + "libdds_security_ac.so").c_str());
  dds_qset_prop(q, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(q, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(q, "dds.sec.auth.identity_ca", ("file:" + dir + "/identity_ca.pem").c_str());
  dds_qset_prop(q, "dds.sec.auth.identity_certificate", ("file:" + dir + "/identity.pem").c_str());
  dds_qset_prop(q, "dds.sec.auth.private_key", ("file:" + dir + "/identity_key.pem").c_str());
  dds_qset_prop(q, "dds.sec.access.permissions_ca",
                ("file:" + dir + "/permissions_ca.pem").c_str());
  dds_qset_prop(q, "dds.sec.access.governance", ("file:" + dir + "/governance.p7s").c_str());
  dds_qset_prop(q, "dds.sec.access.permissions", ("file:" + dir + "/permissions.p7s").c_str());
}

// Reports the refusal and leaves at once: tearing down a secure participant whose handshakes are
// still running occasionally crashed Cyclone 0.10.2 at exit (SIGSEGV); the report is what matters.
[[noreturn]] void Refused(const char* what, dds_return_t rc, long published) {
  std::printf("published=%ld\nrefused=1\nerror=%s: %s\n", published, what, dds_strretcode(rc));
  std::fflush(stdout);
  std::_Exit(0);
}

// The ego-state QoS of idl/vil.idl's comment: best effort, keep last 1, deadline 300 ms.
dds_qos_t* EgoQos(double deadline_ms) {
  dds_qos_t* q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_BEST_EFFORT, 0);
  dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  if (deadline_ms > 0.0) dds_qset_deadline(q, DDS_MSECS(static_cast<int64_t>(deadline_ms)));
  return q;
}

void FillEgo(ecovil_vil_EgoState* s, const Args& a, std::uint64_t pub, std::uint32_t seq, double x,
             double y) {
  std::snprintf(s->vehicle_id, sizeof s->vehicle_id, "%s", a.ego_id.c_str());
  s->publisher_id = pub;
  s->sequence_number = seq;
  s->stamp_ns = dds_time();
  s->x_m = x;
  s->y_m = y;
  s->heading_deg = a.heading_deg;
  s->speed_mps = a.speed_mps;
  s->accel_mps2 = 0.0;
  s->has_route_position = false;
}

}  // namespace

int main(int argc, char** argv) {
  Args a;
  if (!Parse(argc, argv, &a)) {
    std::fprintf(stderr,
                 "usage: vil_attacker MODE --domain N --duration-s S [options] (see the source)\n");
    return 2;
  }
  dds_qos_t* pq = nullptr;
  if (!a.security.empty()) {
    pq = dds_create_qos();
    SetSecurity(pq, a.security);
  }
  const dds_entity_t p = dds_create_participant(static_cast<dds_domainid_t>(a.domain), pq, nullptr);
  if (pq != nullptr) dds_delete_qos(pq);
  if (p < 0) Refused("dds_create_participant", p, 0);

  const std::int64_t period = static_cast<std::int64_t>(1e9 / a.rate_hz);
  const std::int64_t end = MonoNs() + static_cast<std::int64_t>(a.duration_s * 1e9);
  long published = 0;
  std::uint64_t car_pub = 0;

  if (a.mode == "rogue-reference") {
    dds_qos_t* q = dds_create_qos();
    dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, 0);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
    const dds_entity_t t =
        dds_create_topic(p, &ecovil_vil_EgoReference_desc, "ecovil_ego_reference", q, nullptr);
    if (t < 0) Refused("dds_create_topic", t, 0);
    const dds_entity_t w = dds_create_writer(p, t, q, nullptr);
    dds_delete_qos(q);
    if (w < 0) Refused("dds_create_writer", w, 0);
    ecovil_vil_EgoReference r{};
    std::snprintf(r.vehicle_id, sizeof r.vehicle_id, "%s", a.ego_id.c_str());
    for (std::int64_t t0 = MonoNs(); MonoNs() < end; t0 += period) {
      r.tick = static_cast<std::uint64_t>(published);
      r.stamp_ns = dds_time();
      r.speed_mps = a.speed_mps;
      r.accel_mps2 = 2.0;
      r.mode = ecovil_vil_REFERENCE_MODE_FREE_FLOW;
      if (dds_write(w, &r) >= 0) ++published;
      SleepUntil(t0 + period);
    }
  } else if (a.mode == "other-type") {
    dds_qos_t* q = EgoQos(300.0);
    const dds_entity_t t = dds_create_topic(p, &evil_EgoState_desc, "ecovil_ego_state", q, nullptr);
    if (t < 0) Refused("dds_create_topic", t, 0);
    const dds_entity_t w = dds_create_writer(p, t, q, nullptr);
    dds_delete_qos(q);
    if (w < 0) Refused("dds_create_writer", w, 0);
    evil_EgoState s{};
    for (std::int64_t t0 = MonoNs(); MonoNs() < end; t0 += period) {
      std::snprintf(s.vehicle_id, sizeof s.vehicle_id, "%s", a.ego_id.c_str());
      s.publisher_id = 0xE71L;
      s.sequence_number = static_cast<std::uint32_t>(published);
      s.stamp_ns = dds_time();
      s.x_m = a.x_m;
      s.y_m = a.y_m;
      s.heading_deg = a.heading_deg;
      s.speed_mps = a.speed_mps;
      if (dds_write(w, &s) >= 0) ++published;
      SleepUntil(t0 + period);
    }
  } else {
    dds_qos_t* q = EgoQos(a.mode == "no-deadline" ? a.deadline_ms : 300.0);
    const dds_entity_t t =
        dds_create_topic(p, &ecovil_vil_EgoState_desc, "ecovil_ego_state", q, nullptr);
    if (t < 0) Refused("dds_create_topic", t, 0);
    const dds_entity_t w = dds_create_writer(p, t, q, nullptr);
    if (w < 0) Refused("dds_create_writer", w, 0);
    ecovil_vil_EgoState s{};
    double x = a.x_m, y = a.y_m;
    std::int64_t lead_ns = 0;
    if (a.mode == "spoof-publisher") {
      // Learn the car's publisher_id and pose from the topic itself.
      const dds_entity_t rd = dds_create_reader(p, t, q, nullptr);
      if (rd < 0) Refused("dds_create_reader", rd, 0);
      const std::int64_t give_up = MonoNs() + 5'000'000'000LL;
      while (car_pub == 0 && MonoNs() < give_up) {
        void* ptr = nullptr;
        dds_sample_info_t info;
        if (dds_take(rd, &ptr, &info, 1, 1) > 0) {
          if (info.valid_data) {
            const auto* c = static_cast<const ecovil_vil_EgoState*>(ptr);
            car_pub = c->publisher_id;
            x = c->x_m + a.jump_m * std::sin(c->heading_deg * M_PI / 180.0);
            y = c->y_m + a.jump_m * std::cos(c->heading_deg * M_PI / 180.0);
          }
          dds_return_loan(rd, &ptr, 1);
        } else {
          SleepUntil(MonoNs() + 5'000'000);
        }
      }
      lead_ns = static_cast<std::int64_t>(a.lead_ms * 1e6);
    }
    dds_delete_qos(q);
    char id[32];
    for (std::int64_t t0 = MonoNs(); MonoNs() < end; t0 += period) {
      FillEgo(&s, a, a.mode == "spoof-publisher" ? car_pub : 0xA77AC4ULL,
              static_cast<std::uint32_t>(published), x, y);
      s.stamp_ns += lead_ns;
      if (a.mode == "unknown-id-flood") {
        std::snprintf(id, sizeof id, "v%09ld", published);
        std::snprintf(s.vehicle_id, sizeof s.vehicle_id, "%s", id);
      }
      if (a.mode == "spoof-publisher") {
        x += a.speed_mps * 1e-9 * static_cast<double>(period) *
             std::sin(a.heading_deg * M_PI / 180.0);
        y += a.speed_mps * 1e-9 * static_cast<double>(period) *
             std::cos(a.heading_deg * M_PI / 180.0);
      }
      if (dds_write(w, &s) >= 0) ++published;
      SleepUntil(t0 + period);
    }
  }
  std::printf("published=%ld\nrefused=0\ncar_publisher_id=%llu\n", published,
              static_cast<unsigned long long>(car_pub));
  dds_delete(p);
  return 0;
}
