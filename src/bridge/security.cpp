#include "bridge/security.h"

#include <array>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string_view>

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

// The refusing sources seen so far (RefusalKey), so that security_refusals counts participants,
// not log lines (one refused participant writes dozens). Beyond kMaxSources every new source
// still counts (it is not remembered).
constexpr std::size_t kMaxSources = 64;
std::array<std::atomic<std::uint64_t>, kMaxSources> g_sources{};

bool NewSource(std::uint64_t key) {
  for (auto& slot : g_sources) {
    std::uint64_t v = slot.load(std::memory_order_acquire);
    if (v == key) return false;
    if (v == 0) {
      if (slot.compare_exchange_strong(v, key, std::memory_order_acq_rel)) return true;
      if (v == key) return false;
    }
  }
  return true;
}

void Count(const char* text, std::size_t size) {
  if (NewSource(SecurityLog::RefusalKey(text, size)))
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
  const std::size_t skip = SecurityLog::HeaderSize(m->message, m->size, m->hdrsize);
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

namespace {
bool IsCarName(std::string_view n) {
  if (n.empty() || n.size() > 64 || n == "server" || n == "ca") return false;
  for (const char c : n) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}
}  // namespace

std::string CarPartition(std::string_view car_name) {
  if (!IsCarName(car_name))
    throw std::invalid_argument("car name '" + std::string(car_name) +
                                "': not a car name (1..64 of A-Z a-z 0-9 _ -, not server or ca; "
                                "tools/vil-security.sh add-car)");
  return "car_" + std::string(car_name);
}

std::string CarNameOfSubject(std::string_view subject) {
  std::string_view n = subject;
  if (const std::size_t at = n.rfind("CN="); at != std::string_view::npos) {
    // "CN=NAME" alone, or the subject of vil-security.sh: "C=DE,O=ecovil,CN=NAME".
    const std::string_view head = n.substr(0, at);
    std::string_view h = head;
    while (!h.empty() && h.back() == ' ') h.remove_suffix(1);
    const bool whole = h.empty() || h == "C=DE,O=ecovil," || h == "C=DE, O=ecovil,";
    if (!whole)
      throw std::invalid_argument("--ego-subject '" + std::string(subject) +
                                  "': expected NAME, CN=NAME or C=DE,O=ecovil,CN=NAME (the "
                                  "subject of tools/vil-security.sh add-car DIR NAME)");
    n = n.substr(at + 3);
  }
  if (!IsCarName(n))
    throw std::invalid_argument("--ego-subject '" + std::string(subject) + "': '" + std::string(n) +
                                "' is not a car name (1..64 of A-Z a-z 0-9 _ -, not server or "
                                "ca; tools/vil-security.sh add-car)");
  return std::string(n);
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

std::size_t SecurityLog::HeaderSize(const char* message, std::size_t size, std::size_t hdrsize) {
  // Cyclone 0.10 hands the sink the message without its "<time> [<domain>] <thread>: " header
  // but still reports the header's size: skipping it cut the first ~36 characters. Skip only a
  // header that is there (it starts with the time stamp's digits and holds " [").
  if (hdrsize == 0 || hdrsize >= size || message[0] < '0' || message[0] > '9') return 0;
  const std::string_view head(message, hdrsize);
  return head.find(" [") != std::string_view::npos ? hdrsize : 0;
}

std::uint64_t SecurityLog::RefusalKey(const char* text, std::size_t size) {
  // The refused participant: the first GUID prefix in the line (Cyclone prints GUIDs as four
  // ':'-separated hex groups without leading zeros), else the certificate subject of a failed
  // handshake, else the line itself.
  const std::string_view line(text, size);
  std::string_view key = line;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (i > 0 && std::isxdigit(static_cast<unsigned char>(line[i - 1]))) continue;
    std::size_t j = i;
    int groups = 0;
    while (groups < 3) {
      const std::size_t g0 = j;
      while (j < line.size() && j - g0 < 8 && std::isxdigit(static_cast<unsigned char>(line[j])))
        ++j;
      if (j == g0) break;
      ++groups;
      if (groups < 3) {
        if (j >= line.size() || line[j] != ':') break;
        ++j;
      }
    }
    if (groups == 3 && j < line.size() && line[j] == ':') {
      key = line.substr(i, j - i);
      break;
    }
  }
  if (key.size() == line.size()) {
    if (const std::size_t at = line.find("subject: "); at != std::string_view::npos) {
      key = line.substr(at);
      key = key.substr(0, key.find('('));
    }
  }
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (const char c : key) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ULL;
  return h == 0 ? 1 : h;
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
