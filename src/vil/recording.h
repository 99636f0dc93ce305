#pragma once
// Session recording (VIL.md "Recording and replay"): a line-based text file written incrementally.
//
//   ecovil-vil-recording 1
//   H <one-line JSON: resolved config (scenario YAML text, rate, ego controller, ...)>
//   T <tick> <now_ns> <tick_time_ns> <n>          inputs of one tick, then its n samples:
//   S <arrival_ns> <source_stamp_ns> <publication_handle> <publisher_id> <sequence> <stamp_ns>
//     <x_m> <y_m> <heading_deg> <speed_mps> <accel_mps2> <has_route> <route_m> <len>:<vehicle_id>
//   O <tick> <sim_time_ms> <ego_action> <ego_health> <present> <s_m> <speed_mps> <accel_mps2>
//     <ref_accel_mps2> <ref_speed_mps> <n_surroundings> <n_spat>  outputs of that tick
//     [<ego_lane> <lanes>]   roads with several lanes only (issue 20): the ego's lane and the lane
//     index of each published surrounding vehicle in order, comma-separated ("-" for none); a
//     one-lane session's O line (and so its file) is as before
//   Z <one-line JSON: end-of-session summary>     only after a clean shutdown
//
// Doubles are written as hexadecimal floats (%a): they read back bit for bit. The writer flushes
// every flush_every_ticks ticks, so a killed process loses at most those ticks. On the first failed
// write (a full disk) it cuts the file back to the last whole tick (T, its S lines and its O) and
// records nothing more: the file stays a replayable prefix, never a recording with a hole. The
// reader accepts an incomplete tail only (a last line without its newline, a last tick without all
// its samples) and returns everything before it; any complete line that does not fit (garbage, a
// record out of sequence, data after Z) is damage and a RecordingError naming the line.

#include <array>
#include <cstdint>
#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "bridge/messages.h"

namespace ecovil::vil {

// A recording that is missing, not a recording, or damaged: bad input (an invalid_argument, as
// core::ConfigError; `ecovil replay` exits with 2).
class RecordingError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

inline constexpr std::size_t kMaxSamplesPerTick = 100000;
// A recording read by `ecovil replay` is at most this large (a day at 20 Hz with a sample per tick
// is about 1 GB).
inline constexpr std::uint64_t kMaxRecordingBytes = std::uint64_t{4} << 30;
inline constexpr std::size_t kMaxVehicleIdBytes = bridge::kMaxIdLength;

struct TickOutputRecord {
  std::uint64_t tick = 0;
  std::int64_t sim_time_ms = 0;
  int ego_action = 0;
  int ego_health = 0;
  bool ego_present = false;
  double ego_s_m = 0.0;
  double ego_speed_mps = 0.0;
  double ego_accel_mps2 = 0.0;
  double ref_accel_mps2 = 0.0;
  double ref_speed_mps = 0.0;
  std::uint32_t surroundings = 0;
  std::uint32_t spat = 0;
  // Roads with several lanes: the ego's lane (SUMO's, after the step) and the lanes of the first
  // `surroundings` published vehicles (the rest 0). false: a one-lane session (not recorded).
  bool has_lanes = false;
  int ego_lane = 0;
  std::array<std::uint8_t, bridge::kMaxSurroundingVehicles> surrounding_lanes{};
  friend bool operator==(const TickOutputRecord&, const TickOutputRecord&) = default;
};
inline constexpr int kMaxRecordedLane = 255;  // lanes are recorded as 0..255

struct RecordedTick {
  std::uint64_t tick = 0;
  std::int64_t now_ns = 0;
  std::int64_t tick_time_ns = 0;
  std::vector<bridge::EgoSample> samples;
  bool has_output = false;
  TickOutputRecord output;
};

struct Recording {
  std::string header_json;  // the H line's JSON
  std::vector<RecordedTick> ticks;
  bool clean_end = false;   // the Z line is present
  std::string end_json;
  std::size_t bytes_ignored = 0;  // an incomplete tail (e.g. after kill -9)
};

class RecordingWriter {
 public:
  // Creates the file and writes the magic and header lines (flushed). Throws core::IoError.
  RecordingWriter(const std::string& path, const std::string& header_json, int flush_every_ticks);
  ~RecordingWriter();
  RecordingWriter(const RecordingWriter&) = delete;
  RecordingWriter& operator=(const RecordingWriter&) = delete;

  // Per tick; no heap allocation (stdio buffer allocated once in the constructor).
  void WriteInputs(std::uint64_t tick, std::int64_t now_ns, std::int64_t tick_time_ns,
                   std::span<const bridge::EgoSample> samples);
  void WriteOutputs(const TickOutputRecord& out);  // flushes every flush_every_ticks
  void WriteEnd(const std::string& summary_json);  // flushes
  void Flush();
  // Flushes, fsyncs and closes; throws core::IoError naming the file, the OS error and the last
  // tick kept if any write failed.
  void Close();
  // false after the first failed write: recording stopped (the file holds ticks_kept() whole
  // ticks).
  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] int error() const { return errno_; }  // errno of the first failed write
  // Whole ticks in the file when recording stopped (valid once !ok()).
  [[nodiscard]] std::uint64_t ticks_kept() const { return ticks_kept_; }
  [[nodiscard]] const std::string& path() const { return path_; }
  // Bytes handed to the OS so far.
  [[nodiscard]] std::uint64_t bytes_written() const { return file_bytes_; }

  // Test seam: once the file holds `bytes`, writes fail with ENOSPC (the bytes up to it are
  // written, as a filling disk does), and succeed again after `failed_writes` failed calls
  // (space freed by someone else).
  void InjectDiskFullForTest(std::uint64_t bytes, int failed_writes);

 private:
  struct GroupEnd {
    std::uint64_t offset;  // end of a whole tick in the file's byte stream
    std::uint64_t ticks;   // whole ticks up to there
  };
  static constexpr std::size_t kMaxPendingGroups = 64;
  static constexpr std::size_t kBufferBytes = std::size_t{1} << 20;
  static constexpr std::size_t kMaxLineBytes =
      512 + kMaxVehicleIdBytes + 4 * bridge::kMaxSurroundingVehicles;  // the O line's lanes

  void Append(const char* format, ...) __attribute__((format(printf, 2, 3)));
  void EndGroup();
  bool WriteOut();  // the buffer to the file; false (and recording stopped) on a failure
  void Stop(int err, std::uint64_t on_disk);
  std::string path_;
  int fd_ = -1;
  std::vector<char> buffer_;
  std::size_t used_ = 0;
  std::uint64_t file_bytes_ = 0;  // bytes in the file
  std::array<GroupEnd, kMaxPendingGroups> pending_{};
  std::size_t n_pending_ = 0;
  std::uint64_t ticks_written_ = 0;  // whole ticks handed to the buffer
  std::uint64_t ticks_kept_ = 0;
  std::uint64_t last_whole_ = 0;  // file offset of the end of the last whole tick written out
  int flush_every_ticks_;
  int since_flush_ = 0;
  int errno_ = 0;  // the first failed write's error
  bool ok_ = true;
  std::uint64_t inject_at_ = ~std::uint64_t{0};
  int inject_failures_ = 0;
};

// Reads a recording; throws RecordingError when the file is missing, not a recording or damaged.
[[nodiscard]] Recording ReadRecording(const std::string& path);
// The same on the file's text; `name` is used in the errors (the fuzz target's entry point).
[[nodiscard]] Recording ParseRecording(const std::string& text, const std::string& name);

// `ecovil replay --export csv` (docs/watching-and-reopening.md "Exporting a recording"): what the
// car sent and received as the recording holds it, for plotting tools, into `out_dir`:
//   ego_samples.csv  one row per ego pose sample the car sent (S lines), with its tick and stamps
//   ticks.csv        one row per tick: its inputs' times and sample count, and the server's outputs
//                    (O line): ego action and health, SUMO's ego state, the references sent, and
//                    the counts of surroundings and SPaT entries published
//   session_header.json / session_end.json  the H and Z lines' JSON (the end only after a clean
//   end)
// Doubles are printed with 17 significant digits (they read back as the recorded value). Throws
// core::IoError naming the file that could not be written.
struct CsvExportSummary {
  std::uint64_t sample_rows = 0;
  std::uint64_t tick_rows = 0;
  std::vector<std::string> files;  // written, in this order
};
inline constexpr const char* kEgoSamplesCsvHeader =
    "tick,tick_time_ns,arrival_ns,source_stamp_ns,publication_handle,publisher_id,sequence,stamp_"
    "ns,"
    "vehicle_id,x_m,y_m,heading_deg,speed_mps,accel_mps2,has_route_position,route_position_m";
inline constexpr const char* kTicksCsvHeader =
    "tick,now_ns,tick_time_ns,samples,has_output,sim_time_ms,ego_action,ego_health,ego_present,ego_"
    "s_m,"
    "ego_speed_mps,ego_accel_mps2,ref_accel_mps2,ref_speed_mps,surroundings,spat,ego_lane";
CsvExportSummary ExportRecordingCsv(const Recording& recording, const std::string& out_dir);

}  // namespace ecovil::vil
