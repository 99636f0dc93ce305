#include "bridge/security.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace ecovil::bridge {
namespace {

namespace fs = std::filesystem;

bool HasPlugins(const fs::path& dir) {
  std::error_code ec;
  return fs::exists(dir / "libdds_security_auth.so", ec) &&
         fs::exists(dir / "libdds_security_ac.so", ec) &&
         fs::exists(dir / "libdds_security_crypto.so", ec);
}

std::string FileUri(const fs::path& p) {
  return "file:" + fs::absolute(p).lexically_normal().string();
}

// The last refusal line, written by the log sink (Cyclone's threads), read by the tick's status
// line.
constexpr std::size_t kLastCapacity = 240;
std::atomic<std::uint64_t> g_refusals{0};
std::atomic<std::uint32_t> g_last_seq{0};  // odd while being written
char g_last[kLastCapacity] = {};

void Count(const char* text, std::size_t size) {
  g_refusals.fetch_add(1, std::memory_order_relaxed);
  const std::uint32_t s = g_last_seq.fetch_add(1, std::memory_order_acq_rel);
  if (s % 2 == 1) {  // another writer is in there: count it, keep its text
    g_last_seq.fetch_sub(1, std::memory_order_acq_rel);
    return;
  }
  std::size_t n = size;
  if (n >= kLastCapacity) n = kLastCapacity - 1;
  std::memcpy(g_last, text, n);
  while (n > 0 && (g_last[n - 1] == '\n' || g_last[n - 1] == '\r')) --n;
  g_last[n] = '\0';
  g_last_seq.fetch_add(1, std::memory_order_acq_rel);
}

// Warnings and errors: a handshake with a certificate of another CA, denied permissions.
void LogSink(void*, const dds_log_data_t* m) {
  if (m == nullptr || m->message == nullptr) return;
  (void)std::fwrite(m->message, 1, m->size, stderr);  // what Cyclone's default sink does
  if (m->size > 0 && m->message[m->size - 1] != '\n') (void)std::fputc('\n', stderr);
  if (!SecurityLog::IsRefusal(m->message)) return;
  const std::size_t skip = m->hdrsize < m->size ? m->hdrsize : 0;
  Count(m->message + skip, m->size - skip);
}

// The discovery trace: endpoints of a participant without credentials ("Non secure remote
// writer ... is not allowed").
void TraceSink(void*, const dds_log_data_t* m) {
  if (m == nullptr || m->message == nullptr) return;
  if (std::strstr(m->message, "not allowed by security") == nullptr) return;
  const char* from = std::strstr(m->message, "Non secure remote");
  if (from == nullptr) from = m->message;
  Count(from, m->size - static_cast<std::size_t>(from - m->message));
}

}  // namespace

std::string SecurityPluginDir() {
  if (const char* env = std::getenv("ECOVIL_DDS_SECURITY_LIB_DIR");
      env != nullptr && *env != '\0') {
    return HasPlugins(env) ? std::string(env) : std::string();
  }
  // Debian 12 (libddsc0debian) installs the plugins outside the loader's search path.
  for (const char* d :
       {"/usr/lib/x86_64-linux-gnu/libddsc0debian", "/usr/lib/aarch64-linux-gnu/libddsc0debian",
        "/usr/lib/x86_64-linux-gnu", "/usr/lib/aarch64-linux-gnu", "/usr/local/lib", "/usr/lib"}) {
    if (HasPlugins(d)) return d;
  }
  return {};
}

std::string SecurityNamingProblem(TopicNaming naming) {
  if (naming != TopicNaming::kRos2) return {};
  return "--ros2-names with --security: the permissions (tools/vil-security.sh) grant the "
         "ecovil_* topics only, not the ROS 2 names rt/ecovil/*; run secured sessions with the "
         "ecovil names, or ROS 2 names without --security";
}

Qos SecureParticipantQos(const std::string& identity_dir) {
  const fs::path dir(identity_dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw std::invalid_argument(
        "--security: '" + identity_dir +
        "' is not a directory (make one with tools/vil-security.sh init DIR, then use "
        "DIR/server or DIR/car)");
  }
  for (const char* f : kSecurityFiles) {
    if (!fs::is_regular_file(dir / f, ec)) {
      throw std::invalid_argument("--security: " + (dir / f).string() +
                                  " is missing (tools/vil-security.sh init makes it)");
    }
  }
  const std::string lib = SecurityPluginDir();
  if (lib.empty()) {
    throw std::invalid_argument(
        "--security: Cyclone DDS Security plugins (libdds_security_auth/ac/crypto.so) not found; "
        "on Debian they "
        "are in the libddsc0debian package (/usr/lib/<arch>/libddsc0debian), or set "
        "ECOVIL_DDS_SECURITY_LIB_DIR");
  }
  Qos q;
  dds_qos_t* p = q.get();
  dds_qset_prop(p, "dds.sec.auth.library.path", (lib + "/libdds_security_auth.so").c_str());
  dds_qset_prop(p, "dds.sec.auth.library.init", "init_authentication");
  dds_qset_prop(p, "dds.sec.auth.library.finalize", "finalize_authentication");
  dds_qset_prop(p, "dds.sec.crypto.library.path", (lib + "/libdds_security_crypto.so").c_str());
  dds_qset_prop(p, "dds.sec.crypto.library.init", "init_crypto");
  dds_qset_prop(p, "dds.sec.crypto.library.finalize", "finalize_crypto");
  dds_qset_prop(p, "dds.sec.access.library.path", (lib + "/libdds_security_ac.so").c_str());
  dds_qset_prop(p, "dds.sec.access.library.init", "init_access_control");
  dds_qset_prop(p, "dds.sec.access.library.finalize", "finalize_access_control");
  dds_qset_prop(p, "dds.sec.auth.identity_ca", FileUri(dir / "identity_ca.pem").c_str());
  dds_qset_prop(p, "dds.sec.auth.identity_certificate", FileUri(dir / "identity.pem").c_str());
  dds_qset_prop(p, "dds.sec.auth.private_key", FileUri(dir / "identity_key.pem").c_str());
  dds_qset_prop(p, "dds.sec.access.permissions_ca", FileUri(dir / "permissions_ca.pem").c_str());
  dds_qset_prop(p, "dds.sec.access.governance", FileUri(dir / "governance.p7s").c_str());
  dds_qset_prop(p, "dds.sec.access.permissions", FileUri(dir / "permissions.p7s").c_str());
  return q;
}

bool SecurityLog::IsRefusal(const char* message) {
  // Cyclone 0.10's wording of failed handshakes and denied access (ddsi_handshake.c,
  // ddsi_security_omg.c, access_control.c).
  static const char* const kNeedles[] = {"handshake",         "Handshake",      "not allowed",
                                         "Not allowed",       "NOT_ALLOWED",    "access denied",
                                         "Access denied",     "ermission",      "ertificate",
                                         "not authenticated", "unauthenticated"};
  for (const char* n : kNeedles) {
    if (std::strstr(message, n) != nullptr) return true;
  }
  return false;
}

void SecurityLog::Install() {
  // Cyclone reports a participant without credentials only in its discovery trace: turn that
  // category on (appended to the user's configuration; the trace goes to the sink, its file to
  // /dev/null). Discovery tracing costs only at discovery time, not per sample.
  const char* uri = std::getenv("CYCLONEDDS_URI");
  std::string u = uri != nullptr ? uri : "";
  if (!u.empty()) u += ",";
  u += "<Tracing><Category>discovery</Category><OutputFile>/dev/null</OutputFile></Tracing>";
  ::setenv("CYCLONEDDS_URI", u.c_str(), 1);
  dds_set_log_sink(&LogSink, nullptr);
  dds_set_trace_sink(&TraceSink, nullptr);
}

std::uint64_t SecurityLog::refusals() { return g_refusals.load(std::memory_order_relaxed); }

std::string SecurityLog::last() {
  char buf[kLastCapacity];
  for (int attempt = 0; attempt < 4; ++attempt) {
    const std::uint32_t s0 = g_last_seq.load(std::memory_order_acquire);
    if (s0 % 2 == 1) continue;
    std::memcpy(buf, g_last, kLastCapacity);
    if (g_last_seq.load(std::memory_order_acquire) == s0) {
      buf[kLastCapacity - 1] = '\0';
      return buf;
    }
  }
  return {};
}

}  // namespace ecovil::bridge
