#include "vil/recording.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdarg>
#include <cstdlib>
#include <cstring>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string_view>

#include "core/config_error.h"
#include "core/file_io.h"

namespace ecovil::vil {

namespace {

constexpr const char* kMagic = "ecovil-vil-recording 1";

// Cursor over one line's space-separated fields.
class Fields {
 public:
  explicit Fields(const char* p) : p_(p) {}
  bool Int(std::int64_t* v) {
    Skip();
    char* end = nullptr;
    errno = 0;
    *v = std::strtoll(p_, &end, 10);
    return Advance(end);
  }
  bool UInt(std::uint64_t* v) {
    Skip();
    char* end = nullptr;
    errno = 0;
    *v = std::strtoull(p_, &end, 10);
    return Advance(end);
  }
  bool Double(double* v) {
    Skip();
    char* end = nullptr;
    *v = std::strtod(p_, &end);  // reads the %a hexadecimal floats exactly, and nan / inf
    return Advance(end);
  }
  // Nothing but the line's end after the last field.
  bool End() {
    Skip();
    return *p_ == '\0';
  }
  // The next space-separated token (may be empty at the line's end).
  std::string_view Token() {
    Skip();
    const char* begin = p_;
    while (*p_ != '\0' && *p_ != ' ') ++p_;
    return {begin, static_cast<std::size_t>(p_ - begin)};
  }
  bool Id(std::string* s) {
    std::uint64_t n = 0;
    Skip();
    char* end = nullptr;
    n = std::strtoull(p_, &end, 10);
    if (end == p_ || *end != ':') return false;
    p_ = end + 1;
    if (std::strlen(p_) < n) return false;
    s->assign(p_, n);
    p_ += n;
    return true;
  }

 private:
  void Skip() {
    while (*p_ == ' ') ++p_;
  }
  bool Advance(char* end) {
    if (end == p_ || errno == ERANGE) return false;
    p_ = end;
    return true;
  }
  const char* p_;
};

bool ParseSample(const std::string& line, bridge::EgoSample* s) {
  Fields f(line.c_str() + 1);
  std::int64_t arrival = 0, source = 0, stamp = 0, has_route = 0;
  std::uint64_t handle = 0, publisher = 0, seq = 0;
  bridge::EgoState& e = s->state;
  std::string id;
  const bool ok = f.Int(&arrival) && f.Int(&source) && f.UInt(&handle) && f.UInt(&publisher) && f.UInt(&seq) &&
                  f.Int(&stamp) && f.Double(&e.x_m) && f.Double(&e.y_m) && f.Double(&e.heading_deg) &&
                  f.Double(&e.speed_mps) && f.Double(&e.accel_mps2) && f.Int(&has_route) &&
                  f.Double(&e.route_position_m) && f.Id(&id) && f.End();
  if (!ok || seq > 0xFFFFFFFFull || id.size() > kMaxVehicleIdBytes) return false;
  s->arrival_ns = arrival;
  s->source_stamp_ns = source;
  s->publication_handle = handle;
  e.publisher_id = publisher;
  e.sequence_number = static_cast<std::uint32_t>(seq);
  e.stamp_ns = stamp;
  e.has_route_position = has_route != 0;
  e.vehicle_id.Assign(id);
  return true;
}

// The O line's optional tail: <ego_lane> <lanes>, exactly n lanes ("-" when n = 0), each 0..255.
bool ParseLanes(Fields& f, std::uint64_t n, TickOutputRecord* o) {
  std::int64_t ego_lane = 0;
  if (!f.Int(&ego_lane) || ego_lane < 0 || ego_lane > kMaxRecordedLane) return false;
  if (n > o->surrounding_lanes.size()) return false;
  const std::string_view lanes = f.Token();
  if (!f.End()) return false;
  o->has_lanes = true;
  o->ego_lane = static_cast<int>(ego_lane);
  if (n == 0) return lanes == "-";
  std::size_t pos = 0;  // start of the next entry; lanes.size() + 1 after the last one
  for (std::size_t i = 0; i < n; ++i) {
    if (pos > lanes.size()) return false;  // fewer entries than vehicles
    const std::size_t comma = std::min(lanes.find(',', pos), lanes.size());
    const std::string_view one = lanes.substr(pos, comma - pos);
    if (one.empty() || one.size() > 3 ||
        one.find_first_not_of("0123456789") != std::string_view::npos)
      return false;
    int v = 0;
    for (const char c : one) v = 10 * v + (c - '0');
    if (v > kMaxRecordedLane) return false;
    o->surrounding_lanes[i] = static_cast<std::uint8_t>(v);
    pos = comma + 1;
  }
  return pos == lanes.size() + 1;  // no entries left over
}

bool ParseOutput(const std::string& line, TickOutputRecord* o) {
  Fields f(line.c_str() + 1);
  std::int64_t sim = 0, action = 0, health = 0, present = 0, ns = 0, nspat = 0;
  const bool ok = f.UInt(&o->tick) && f.Int(&sim) && f.Int(&action) && f.Int(&health) &&
                  f.Int(&present) && f.Double(&o->ego_s_m) && f.Double(&o->ego_speed_mps) &&
                  f.Double(&o->ego_accel_mps2) && f.Double(&o->ref_accel_mps2) &&
                  f.Double(&o->ref_speed_mps) && f.Int(&ns) && f.Int(&nspat);
  if (!ok || ns < 0 || ns > 0xFFFFFFFFll || nspat < 0 || nspat > 0xFFFFFFFFll) return false;
  if (!f.End() && !ParseLanes(f, static_cast<std::uint64_t>(ns), o)) return false;
  if (action < INT32_MIN || action > INT32_MAX || health < INT32_MIN || health > INT32_MAX) return false;
  o->sim_time_ms = sim;
  o->ego_action = static_cast<int>(action);
  o->ego_health = static_cast<int>(health);
  o->ego_present = present != 0;
  o->surroundings = static_cast<std::uint32_t>(ns);
  o->spat = static_cast<std::uint32_t>(nspat);
  return true;
}

}  // namespace

RecordingWriter::RecordingWriter(const std::string& path, const std::string& header_json,
                                 int flush_every_ticks)
    : path_(path),
      buffer_(kBufferBytes),
      flush_every_ticks_(flush_every_ticks < 1 ? 1 : flush_every_ticks) {
  if (header_json.find('\n') != std::string::npos) throw std::invalid_argument("recording header must be one line");
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw core::IoError(path, "create", errno);
  const std::string head = std::string(kMagic) + "\nH " + header_json + "\n";
  std::size_t done = 0;
  while (done < head.size()) {
    const ssize_t n = ::write(fd_, head.data() + done, head.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd_);
      fd_ = -1;
      ::unlink(path.c_str());
      throw core::IoError(path, "write the header", err);
    }
    done += static_cast<std::size_t>(n);
  }
  file_bytes_ = last_whole_ = head.size();
}

RecordingWriter::~RecordingWriter() {
  if (fd_ >= 0) {
    (void)WriteOut();
    ::close(fd_);
  }
}

void RecordingWriter::InjectDiskFullForTest(std::uint64_t bytes, int failed_writes) {
  inject_at_ = bytes;
  inject_failures_ = failed_writes;
}

void RecordingWriter::Append(const char* format, ...) {
  if (!ok_) return;
  if (buffer_.size() - used_ < kMaxLineBytes && !WriteOut()) return;
  va_list args;
  va_start(args, format);
  const int n = std::vsnprintf(buffer_.data() + used_, buffer_.size() - used_, format, args);
  va_end(args);
  if (n < 0 || static_cast<std::size_t>(n) >= buffer_.size() - used_) {
    Stop(EOVERFLOW, file_bytes_);  // a line longer than kMaxLineBytes: cannot happen
    return;
  }
  used_ += static_cast<std::size_t>(n);
}

// A whole tick is in the buffer: remember where it ends.
void RecordingWriter::EndGroup() {
  if (!ok_) return;
  ++ticks_written_;
  pending_[n_pending_++] = {file_bytes_ + used_, ticks_written_};
  if (n_pending_ == kMaxPendingGroups) (void)WriteOut();
}

bool RecordingWriter::WriteOut() {
  if (!ok_ || fd_ < 0) return false;
  std::size_t done = 0;
  while (done < used_) {
    std::size_t want = used_ - done;
    ssize_t n = 0;
    if (file_bytes_ + done + want > inject_at_ && inject_failures_ != 0) {  // the test seam
      want = file_bytes_ + done >= inject_at_
                 ? 0
                 : static_cast<std::size_t>(inject_at_ - file_bytes_ - done);
      if (want == 0) {
        if (inject_failures_ > 0) --inject_failures_;
        errno = ENOSPC;
        n = -1;
      }
    }
    if (n == 0) n = ::write(fd_, buffer_.data() + done, want);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      Stop(n < 0 ? errno : EIO, file_bytes_ + done);
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  file_bytes_ += used_;
  used_ = 0;
  if (n_pending_ > 0) {
    last_whole_ = pending_[n_pending_ - 1].offset;
    ticks_kept_ = pending_[n_pending_ - 1].ticks;
  }
  n_pending_ = 0;
  return true;
}

// The first failed write: cut the file back to the last whole tick that reached it and record
// nothing more.
void RecordingWriter::Stop(int err, std::uint64_t on_disk) {
  if (!ok_) return;
  ok_ = false;
  errno_ = err != 0 ? err : EIO;
  std::uint64_t cut = last_whole_;  // the end of the last whole tick written out before
  for (std::size_t i = 0; i < n_pending_; ++i) {
    if (pending_[i].offset > on_disk) break;
    cut = pending_[i].offset;
    ticks_kept_ = pending_[i].ticks;
  }
  (void)::ftruncate(fd_, static_cast<off_t>(cut));  // shrinking needs no space
  file_bytes_ = cut;
  used_ = 0;
  n_pending_ = 0;
}

void RecordingWriter::WriteInputs(std::uint64_t tick, std::int64_t now_ns, std::int64_t tick_time_ns,
                                  std::span<const bridge::EgoSample> samples) {
  if (!ok_) return;
  Append("T %" PRIu64 " %" PRId64 " %" PRId64 " %zu\n", tick, now_ns, tick_time_ns, samples.size());
  for (const auto& s : samples) {
    const auto& e = s.state;
    const auto id = e.vehicle_id.view();
    Append("S %" PRId64 " %" PRId64 " %" PRIu64 " %" PRIu64 " %" PRIu32 " %" PRId64
           " %a %a %a %a %a %d %a %zu:%.*s\n",
           s.arrival_ns, s.source_stamp_ns, s.publication_handle, e.publisher_id, e.sequence_number,
           e.stamp_ns, e.x_m, e.y_m, e.heading_deg, e.speed_mps, e.accel_mps2,
           e.has_route_position ? 1 : 0, e.route_position_m, id.size(), static_cast<int>(id.size()),
           id.data());
  }
}

void RecordingWriter::WriteOutputs(const TickOutputRecord& o) {
  if (!ok_) return;
  // Multi-lane sessions: the lanes' tail, formatted on the stack (no heap in the tick).
  char lanes[8 + 4 * bridge::kMaxSurroundingVehicles] = "";
  if (o.has_lanes) {
    const std::size_t n = std::min<std::size_t>(o.surroundings, o.surrounding_lanes.size());
    int used =
        std::snprintf(lanes, sizeof lanes, " %d ", std::clamp(o.ego_lane, 0, kMaxRecordedLane));
    if (n == 0) lanes[used++] = '-';
    for (std::size_t i = 0; i < n; ++i)
      used += std::snprintf(lanes + used, sizeof lanes - static_cast<std::size_t>(used),
                            i == 0 ? "%u" : ",%u", static_cast<unsigned>(o.surrounding_lanes[i]));
    lanes[used] = '\0';
  }
  Append("O %" PRIu64 " %" PRId64 " %d %d %d %a %a %a %a %a %u %u%s\n", o.tick, o.sim_time_ms,
         o.ego_action, o.ego_health, o.ego_present ? 1 : 0, o.ego_s_m, o.ego_speed_mps,
         o.ego_accel_mps2, o.ref_accel_mps2, o.ref_speed_mps, o.surroundings, o.spat, lanes);
  EndGroup();
  if (++since_flush_ >= flush_every_ticks_) Flush();
}

void RecordingWriter::WriteEnd(const std::string& summary_json) {
  if (!ok_) return;
  // Written whole or not at all: the end record is the recording's mark of a clean shutdown.
  if (!WriteOut()) return;
  const std::string z = "Z " + summary_json + "\n";
  if (z.size() > buffer_.size()) {
    Stop(EOVERFLOW, file_bytes_);
    return;
  }
  std::memcpy(buffer_.data(), z.data(), z.size());
  used_ = z.size();
  Flush();
}

void RecordingWriter::Flush() {
  since_flush_ = 0;
  (void)WriteOut();
}

void RecordingWriter::Close() {
  if (fd_ < 0) return;
  Flush();
  if (::fsync(fd_) != 0 && ok_) Stop(errno, file_bytes_);  // the prefix is synced after a stop too
  if (::close(fd_) != 0 && ok_) {
    ok_ = false;
    errno_ = errno;
  }
  fd_ = -1;
  if (!ok_) {
    throw core::IoError(
        path_,
        "write (recording stopped after " + std::to_string(ticks_kept_) +
            " whole ticks; the file holds ticks 0.." +
            (ticks_kept_ > 0 ? std::to_string(ticks_kept_ - 1) : std::string("(none)")) +
            ", which `ecovil replay` replays)",
        errno_);
  }
}

Recording ReadRecording(const std::string& path) {
  std::string text;
  try {
    text = core::ReadInputFile(path, kMaxRecordingBytes, "recording");
  } catch (const core::ConfigError& e) {  // missing, a FIFO, a device, a folder, too large
    throw RecordingError(e.what());
  }
  return ParseRecording(text, path);
}

Recording ParseRecording(const std::string& text, const std::string& name) {
  Recording r;
  std::size_t pos = 0;
  std::size_t line_no = 0;
  auto next_line = [&](std::string* line) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) return false;  // incomplete last line
    line->assign(text, pos, nl - pos);
    pos = nl + 1;
    ++line_no;
    return true;
  };
  // A complete line that does not fit is damage, not a cut: only the tail may be incomplete.
  auto damaged = [&](const std::string& why) {
    throw RecordingError(name + ": line " + std::to_string(line_no) + ": " + why);
  };
  std::string line;
  if (!next_line(&line) || line != kMagic) throw RecordingError(name + " is not an ecovil VIL recording");
  if (!next_line(&line) || line.rfind("H ", 0) != 0) throw RecordingError(name + ": recording header missing");
  r.header_json = line.substr(2);
  {
    const auto h = nlohmann::json::parse(r.header_json, nullptr, /*allow_exceptions=*/false);
    if (h.is_discarded()) damaged("the header (H) is not valid JSON");
    if (!h.is_object()) damaged("the header (H) is not a JSON object");
  }
  std::size_t good = pos;  // end of the last complete record group
  RecordedTick* open_tick = nullptr;
  std::size_t samples_left = 0;
  while (next_line(&line)) {
    if (r.clean_end) damaged("data after the end record (Z)");
    if (line.empty()) damaged("empty line");
    if (line.find('\0') != std::string::npos) damaged("NUL byte");
    // Every tick but a cut last one has its output record: a T (or Z) while the open tick has
    // none means its O line is gone.
    if ((line[0] == 'T' || line[0] == 'Z') && samples_left == 0 && open_tick != nullptr &&
        !open_tick->has_output) {
      damaged("tick " + std::to_string(open_tick->tick) +
              " has no output record (O): expected it before this line");
    }
    if (line[0] == 'T' && samples_left == 0) {
      RecordedTick t;
      std::int64_t n = 0;
      Fields f(line.c_str() + 1);
      if (!(f.UInt(&t.tick) && f.Int(&t.now_ns) && f.Int(&t.tick_time_ns) && f.Int(&n) && f.End())) {
        damaged("malformed tick record (T)");
      }
      if (n < 0 || n > static_cast<std::int64_t>(kMaxSamplesPerTick)) damaged("sample count out of range");
      if (!r.ticks.empty() && t.tick <= r.ticks.back().tick) damaged("tick numbers do not increase");
      // The server records every tick from 0: a gap is a lost tick group, not a cut.
      const std::uint64_t expected = r.ticks.empty() ? 0 : r.ticks.back().tick + 1;
      if (t.tick != expected) {
        damaged("tick " + std::to_string(t.tick) + " where tick " + std::to_string(expected) +
                " was expected: ticks " + std::to_string(expected) + ".." +
                std::to_string(t.tick - 1) + " are missing");
      }
      r.ticks.push_back(std::move(t));
      open_tick = &r.ticks.back();
      samples_left = static_cast<std::size_t>(n);
      open_tick->samples.reserve(samples_left);
    } else if (line[0] == 'S' && samples_left > 0 && open_tick != nullptr) {
      bridge::EgoSample smp;
      if (!ParseSample(line, &smp)) damaged("malformed sample record (S)");
      open_tick->samples.push_back(smp);
      --samples_left;
    } else if (line[0] == 'O' && samples_left == 0 && open_tick != nullptr) {
      TickOutputRecord o;
      if (!ParseOutput(line, &o)) damaged("malformed output record (O)");
      if (o.tick != open_tick->tick) damaged("output record for another tick");
      if (open_tick->has_output) damaged("second output record for one tick");
      open_tick->output = o;
      open_tick->has_output = true;
    } else if (line[0] == 'Z' && samples_left == 0 && line.rfind("Z ", 0) == 0) {
      r.clean_end = true;
      r.end_json = line.substr(2);
    } else {
      damaged(samples_left > 0 ? "expected a sample record (S)" : "unexpected record");
    }
    if (samples_left == 0) good = pos;
  }
  if (r.clean_end && pos != text.size()) damaged("data after the end record (Z)");
  // A tick cut inside its samples is dropped: its inputs are incomplete.
  if (samples_left > 0 && !r.ticks.empty()) r.ticks.pop_back();
  r.bytes_ignored = text.size() - good;
  return r;
}

namespace {

void AppendNumber(std::string* out, double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, ",%.17g", x);
  *out += buf;
}

template <typename Int>
void AppendInt(std::string* out, Int x, bool first = false) {
  if (!first) *out += ',';
  *out += std::to_string(x);
}

// A CSV field: quoted when it holds a comma, a quote or a line break (RFC 4180).
void AppendText(std::string* out, std::string_view v) {
  *out += ',';
  if (v.find_first_of(",\"\r\n") == std::string_view::npos) {
    *out += v;
    return;
  }
  *out += '"';
  for (const char c : v) {
    if (c == '"') *out += '"';
    *out += c;
  }
  *out += '"';
}

// The names of vil::EgoAction and bridge::EgoHealth (session.h, messages.h); another value as its
// number.
std::string ActionName(int v) {
  static constexpr const char* kNames[] = {"waiting", "injected", "stopping", "gone"};
  return v >= 0 && v < 4 ? kNames[v] : std::to_string(v);
}
std::string HealthName(int v) {
  static constexpr const char* kNames[] = {"no_data", "ok", "stale", "rejected"};
  return v >= 0 && v < 4 ? kNames[v] : std::to_string(v);
}

}  // namespace

CsvExportSummary ExportRecordingCsv(const Recording& recording, const std::string& out_dir) {
  CsvExportSummary s;
  std::string samples = std::string(kEgoSamplesCsvHeader) + "\n";
  std::string ticks = std::string(kTicksCsvHeader) + "\n";
  for (const RecordedTick& t : recording.ticks) {
    for (const bridge::EgoSample& e : t.samples) {
      AppendInt(&samples, t.tick, true);
      AppendInt(&samples, t.tick_time_ns);
      AppendInt(&samples, e.arrival_ns);
      AppendInt(&samples, e.source_stamp_ns);
      AppendInt(&samples, e.publication_handle);
      AppendInt(&samples, e.state.publisher_id);
      AppendInt(&samples, e.state.sequence_number);
      AppendInt(&samples, e.state.stamp_ns);
      AppendText(&samples, e.state.vehicle_id.view());
      AppendNumber(&samples, e.state.x_m);
      AppendNumber(&samples, e.state.y_m);
      AppendNumber(&samples, e.state.heading_deg);
      AppendNumber(&samples, e.state.speed_mps);
      AppendNumber(&samples, e.state.accel_mps2);
      AppendInt(&samples, e.state.has_route_position ? 1 : 0);
      AppendNumber(&samples, e.state.route_position_m);
      samples += '\n';
      ++s.sample_rows;
    }
    AppendInt(&ticks, t.tick, true);
    AppendInt(&ticks, t.now_ns);
    AppendInt(&ticks, t.tick_time_ns);
    AppendInt(&ticks, t.samples.size());
    AppendInt(&ticks, t.has_output ? 1 : 0);
    if (t.has_output) {
      const TickOutputRecord& o = t.output;
      AppendInt(&ticks, o.sim_time_ms);
      AppendText(&ticks, ActionName(o.ego_action));
      AppendText(&ticks, HealthName(o.ego_health));
      AppendInt(&ticks, o.ego_present ? 1 : 0);
      AppendNumber(&ticks, o.ego_s_m);
      AppendNumber(&ticks, o.ego_speed_mps);
      AppendNumber(&ticks, o.ego_accel_mps2);
      AppendNumber(&ticks, o.ref_accel_mps2);
      AppendNumber(&ticks, o.ref_speed_mps);
      AppendInt(&ticks, o.surroundings);
      AppendInt(&ticks, o.spat);
      ticks += ',';  // ego_lane: SUMO's lane of the ego on a road of several lanes, else empty
      if (o.has_lanes) ticks += std::to_string(o.ego_lane);
    } else {
      ticks += ",,,,,,,,,,,,";  // a tick cut short before its outputs: empty fields
    }
    ticks += '\n';
    ++s.tick_rows;
  }
  auto write = [&](const std::string& name, std::string_view text) {
    core::WriteFileAtomic(out_dir + "/" + name, text);
    s.files.push_back(name);
  };
  write("ego_samples.csv", samples);
  write("ticks.csv", ticks);
  write("session_header.json", recording.header_json + "\n");
  if (recording.clean_end) write("session_end.json", recording.end_json + "\n");
  return s;
}

}  // namespace ecovil::vil
