// The session recording (src/vil/recording.h): exact round trip of every field (hexadecimal
// floats, NaN), a tail cut at any byte still opens with only whole ticks, and the per-tick writes
// and the latency statistics make no heap allocation.

#include "vil/recording.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <vector>

#include "core/file_io.h"
#include "test_dirs.h"
#include "testing/alloc_counter.h"
#include "testing/text.h"
#include "vil/latency_stats.h"
#include "vil/server.h"

namespace ecovil::vil {
namespace {

bridge::EgoSample MakeSample(int i) {
  bridge::EgoSample s;
  s.arrival_ns = 1'700'000'000'000'000'000LL + i * 100'000'000LL + 17;
  s.source_stamp_ns = s.arrival_ns - 123'456;
  s.publication_handle = 0xFFFF'FFFF'0000'0001ULL + static_cast<unsigned>(i);
  s.state.vehicle_id = "ego";
  s.state.publisher_id = 0xDEAD'BEEF'1234'5678ULL;
  s.state.sequence_number = static_cast<std::uint32_t>(i);
  s.state.stamp_ns = s.arrival_ns - 2'000'000;
  s.state.x_m = -86.888111963593 + 0.1 * i / 3.0;  // not representable in short decimal
  s.state.y_m = 94.505375505322 - 1e-300 * i;
  s.state.heading_deg = 120.0 + std::sqrt(2.0) * i;
  s.state.speed_mps = i == 3 ? std::numeric_limits<double>::quiet_NaN() : 1.0 / 7.0 * i;
  s.state.accel_mps2 = -0.1 * i;
  s.state.has_route_position = i % 2 == 0;
  s.state.route_position_m = 1e6 / 3.0;
  return s;
}

void ExpectSameSample(const bridge::EgoSample& a, const bridge::EgoSample& b) {
  EXPECT_EQ(a.arrival_ns, b.arrival_ns);
  EXPECT_EQ(a.source_stamp_ns, b.source_stamp_ns);
  EXPECT_EQ(a.publication_handle, b.publication_handle);
  EXPECT_EQ(a.state.vehicle_id.view(), b.state.vehicle_id.view());
  EXPECT_EQ(a.state.publisher_id, b.state.publisher_id);
  EXPECT_EQ(a.state.sequence_number, b.state.sequence_number);
  EXPECT_EQ(a.state.stamp_ns, b.state.stamp_ns);
  EXPECT_EQ(a.state.x_m, b.state.x_m);
  EXPECT_EQ(a.state.y_m, b.state.y_m);
  EXPECT_EQ(a.state.heading_deg, b.state.heading_deg);
  if (std::isnan(a.state.speed_mps)) {
    EXPECT_TRUE(std::isnan(b.state.speed_mps));
  } else {
    EXPECT_EQ(a.state.speed_mps, b.state.speed_mps);
  }
  EXPECT_EQ(a.state.accel_mps2, b.state.accel_mps2);
  EXPECT_EQ(a.state.has_route_position, b.state.has_route_position);
  EXPECT_EQ(a.state.route_position_m, b.state.route_position_m);
}

// Ticks 0..n-1, tick k carrying k % 3 samples; returns the file's text.
std::string WriteSession(const std::string& path, int n, bool clean_end) {
  {
    RecordingWriter w(path, R"({"rate_hz":10,"note":"test"})", 5);
    int next = 0;
    for (int k = 0; k < n; ++k) {
      std::vector<bridge::EgoSample> s;
      for (int j = 0; j < k % 3; ++j) s.push_back(MakeSample(next++));
      w.WriteInputs(static_cast<std::uint64_t>(k), 1000 + k, 2000 + k, s);
      TickOutputRecord o;
      o.tick = static_cast<std::uint64_t>(k);
      o.sim_time_ms = 100 * (k + 1);
      o.ego_s_m = 67.5 + k / 3.0;
      o.ref_accel_mps2 = -1.0 / 3.0;
      o.surroundings = static_cast<std::uint32_t>(k % 7);
      w.WriteOutputs(o);
    }
    if (clean_end) w.WriteEnd(R"({"ticks":)" + std::to_string(n) + "}");
  }
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(Recording, EveryFieldReadsBackBitForBit) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_roundtrip");
  std::filesystem::create_directories(dir);
  WriteSession(dir + "/r.vilrec", 12, true);
  const Recording r = ReadRecording(dir + "/r.vilrec");
  EXPECT_EQ(r.header_json, R"({"rate_hz":10,"note":"test"})");
  EXPECT_TRUE(r.clean_end);
  EXPECT_EQ(r.end_json, R"({"ticks":12})");
  EXPECT_EQ(r.bytes_ignored, 0u);
  ASSERT_EQ(r.ticks.size(), 12u);
  int next = 0;
  for (int k = 0; k < 12; ++k) {
    const auto& t = r.ticks[k];
    EXPECT_EQ(t.tick, static_cast<std::uint64_t>(k));
    EXPECT_EQ(t.now_ns, 1000 + k);
    EXPECT_EQ(t.tick_time_ns, 2000 + k);
    ASSERT_EQ(t.samples.size(), static_cast<std::size_t>(k % 3));
    for (const auto& s : t.samples) ExpectSameSample(MakeSample(next++), s);
    ASSERT_TRUE(t.has_output);
    EXPECT_EQ(t.output.ego_s_m, 67.5 + k / 3.0);
    EXPECT_EQ(t.output.ref_accel_mps2, -1.0 / 3.0);
    EXPECT_EQ(t.output.surroundings, static_cast<std::uint32_t>(k % 7));
  }
  std::filesystem::remove_all(dir);
}

// Issue 20: on a road with several lanes the O line carries the ego's lane and every published
// vehicle's lane, read back exactly; a one-lane session's line has no such tail (its files are as
// before), and a tail that does not fit its vehicle count is damage.
TEST(Recording, LanesOfAMultiLaneSessionReadBackAndAOneLaneLineHasNone) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_lanes");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/l.vilrec";
  {
    RecordingWriter w(path, "{}", 1);
    for (int k = 0; k < 4; ++k) {
      w.WriteInputs(static_cast<std::uint64_t>(k), k, k, {});
      TickOutputRecord o;
      o.tick = static_cast<std::uint64_t>(k);
      o.surroundings = static_cast<std::uint32_t>(k == 2 ? 0 : bridge::kMaxSurroundingVehicles);
      o.has_lanes = k != 3;  // tick 3: as a one-lane session writes it
      o.ego_lane = k % 2;
      for (std::size_t i = 0; o.has_lanes && i < o.surroundings; ++i)
        o.surrounding_lanes[i] = static_cast<std::uint8_t>(i == 5 ? kMaxRecordedLane : (i + k) % 4);
      w.WriteOutputs(o);
    }
  }
  const std::string text = ecovil::testing::ReadText(path);
  EXPECT_THAT(text, ::testing::HasSubstr(" 64 0 0 0,1,2,3,0,255,2,"));  // tick 0's tail
  EXPECT_THAT(text, ::testing::HasSubstr(" 0 0 0 -\n"));                // tick 2: none in range
  const std::size_t o3 = text.find("\nO 3 ") + 1;
  EXPECT_EQ(std::count(text.begin() + static_cast<long>(o3), text.end(), ' '), 12)
      << "12 fields, no tail";
  const Recording r = ReadRecording(path);
  ASSERT_EQ(r.ticks.size(), 4u);
  for (int k = 0; k < 4; ++k) {
    const TickOutputRecord& o = r.ticks[k].output;
    EXPECT_EQ(o.has_lanes, k != 3) << k;
    EXPECT_EQ(o.ego_lane, k == 3 ? 0 : k % 2) << k;
    for (std::size_t i = 0; i < o.surrounding_lanes.size(); ++i) {
      const int want =
          k == 3 || k == 2 ? 0 : (i == 5 ? kMaxRecordedLane : static_cast<int>((i + k) % 4));
      ASSERT_EQ(o.surrounding_lanes[i], want) << k << " " << i;
    }
  }
  // The CSV export's ego_lane column: the lane on a multi-lane tick, empty on a one-lane one.
  std::filesystem::create_directories(dir + "/csv");
  (void)ExportRecordingCsv(r, dir + "/csv");
  std::istringstream csv(ecovil::testing::ReadText(dir + "/csv/ticks.csv"));
  std::string row;
  ASSERT_TRUE(std::getline(csv, row));
  EXPECT_EQ(row, kTicksCsvHeader);
  for (int k = 0; k < 4; ++k) {
    ASSERT_TRUE(std::getline(csv, row)) << k;
    const std::string last = row.substr(row.rfind(',') + 1);
    EXPECT_EQ(last, k == 3 ? "" : std::to_string(k % 2)) << row;
    EXPECT_EQ(std::count(row.begin(), row.end(), ','), 16) << row;
  }
  // Damage: fewer or more lanes than vehicles, a negative or too large lane, junk.
  const std::string o0 = text.substr(
      text.find("\nO 0 ") + 1, text.find('\n', text.find("\nO 0 ") + 1) - text.find("\nO 0 "));
  const std::string head = text.substr(0, text.find("\nO 0 ") + 1);
  const std::string lanes_tail = o0.substr(o0.find(" 64 0 0 ") + 8);
  const std::string prefix = o0.substr(0, o0.find(" 64 0 0 ") + 8);
  const std::vector<std::string> bad = {
      prefix + lanes_tail.substr(0, lanes_tail.rfind(',')) + "\n",    // 63 lanes
      prefix + lanes_tail.substr(0, lanes_tail.size() - 1) + ",1\n",  // 65 lanes
      prefix + "1,,2\n",
      prefix + lanes_tail.substr(0, lanes_tail.size() - 1) + " 7\n",  // a field after the lanes
      o0.substr(0, o0.find(" 64 0 0 ") + 6) + "-1 " + lanes_tail,     // ego lane -1
      o0.substr(0, o0.find(" 64 0 0 ") + 6) + "256 " + lanes_tail,
      prefix.substr(0, prefix.size() - 1) + "\n",  // ego lane without lanes
  };
  for (const std::string& line : bad) {
    std::ofstream(dir + "/d.vilrec", std::ios::binary | std::ios::trunc)
        << head << line << "T 1 1 1 0\n";
    EXPECT_THROW((void)ReadRecording(dir + "/d.vilrec"), RecordingError) << line;
  }
  std::filesystem::remove_all(dir);
}

TEST(Recording, ACutAtAnyByteOpensWithOnlyWholeTicks) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_cut");
  std::filesystem::create_directories(dir);
  const std::string full = WriteSession(dir + "/full.vilrec", 9, false);
  const Recording ref = ReadRecording(dir + "/full.vilrec");
  ASSERT_EQ(ref.ticks.size(), 9u);
  const std::size_t header_end = full.find('\n', full.find("\nH ") + 1) + 1;
  std::size_t prev_ticks = 0;
  for (std::size_t cut = header_end; cut <= full.size(); ++cut) {
    {
      std::ofstream out(dir + "/cut.vilrec", std::ios::binary | std::ios::trunc);
      out.write(full.data(), static_cast<std::streamsize>(cut));
    }
    const Recording r = ReadRecording(dir + "/cut.vilrec");
    ASSERT_LE(r.ticks.size(), ref.ticks.size()) << cut;
    ASSERT_GE(r.ticks.size(), prev_ticks) << "a longer file never has fewer ticks";
    prev_ticks = r.ticks.size();
    for (std::size_t k = 0; k < r.ticks.size(); ++k) {
      // Every returned tick has all its samples.
      ASSERT_EQ(r.ticks[k].samples.size(), ref.ticks[k].samples.size()) << "cut " << cut << " tick " << k;
    }
  }
  EXPECT_EQ(prev_ticks, 9u);
  std::filesystem::remove_all(dir);
}

TEST(Recording, PerTickWritesAndLatencyStatsDoNotAllocate) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_alloc");
  std::filesystem::create_directories(dir);
  RecordingWriter w(dir + "/a.vilrec", "{}", 3);
  std::array<bridge::EgoSample, 4> samples{MakeSample(0), MakeSample(1), MakeSample(2), MakeSample(4)};
  LatencyStats stats;
  TickOutputRecord o;
  o.has_lanes = true;  // a multi-lane session's O line, the longest one
  o.surroundings = bridge::kMaxSurroundingVehicles;
  o.surrounding_lanes.fill(static_cast<std::uint8_t>(kMaxRecordedLane));
  const long before = ecovil::testing::AllocationCount();
  for (int k = 0; k < 50; ++k) {
    w.WriteInputs(static_cast<std::uint64_t>(k), k, k, samples);
    o.tick = static_cast<std::uint64_t>(k);
    w.WriteOutputs(o);  // flushes every third tick
    stats.Add(k * 1000);
    (void)stats.Percentile(0.99);
  }
  EXPECT_EQ(ecovil::testing::AllocationCount(), before);
  EXPECT_TRUE(w.ok());
  std::filesystem::remove_all(dir);
}

// Issue 10: damage inside a recording is an error naming the line, never a silent "cut short".
TEST(Recording, AGarbageLineInTheMiddleIsAnErrorNotACut) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_garbage");
  std::filesystem::create_directories(dir);
  const std::string full = WriteSession(dir + "/full.vilrec", 9, true);
  const auto write = [&](const std::string& text) {
    std::ofstream(dir + "/d.vilrec", std::ios::binary | std::ios::trunc) << text;
    return dir + "/d.vilrec";
  };
  const std::size_t mid = full.find("\nT 4 ") + 1;
  const std::vector<std::pair<std::string, std::string>> damaged = {
      {full.substr(0, mid) + "garbage line\n" + full.substr(mid), "line 14: unexpected record"},
      {full.substr(0, mid) + "\n" + full.substr(mid), "empty line"},
      {full.substr(0, mid) + "T 4 1 2 x\n" + full.substr(mid), "malformed tick record"},
      {full.substr(0, mid) + "O 99 1 1 1 1 0x1p+0 0x1p+0 0x1p+0 0x1p+0 0x1p+0 1 1\n" + full.substr(mid),
       "output record for another tick"},
      {full + "T 10 1 2 0\n", "data after the end record"},
      {full + "junk", "data after the end record"},
  };
  for (const auto& [text, why] : damaged) {
    try {
      (void)ReadRecording(write(text));
      ADD_FAILURE() << "no error for: " << why;
    } catch (const RecordingError& e) {
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}

TEST(Recording, NotARecordingIsAnError) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_bad");
  std::filesystem::create_directories(dir);
  std::ofstream(dir + "/x.txt") << "hello\n";
  EXPECT_THROW((void)ReadRecording(dir + "/x.txt"), RecordingError);
  EXPECT_THROW((void)ReadRecording(dir + "/missing"), RecordingError);
  EXPECT_THROW((void)ReadRecording(dir), RecordingError);  // a directory
  std::filesystem::remove_all(dir);
}

// Issue 24 item 16: a lost output record, a lost tick group and a damaged header are damage at a
// line, not a "complete" replay or raw JSON library text.
TEST(Recording, ALostOutputRecordOrTickGroupOrABadHeaderIsDamageAtALine) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_lost");
  std::filesystem::create_directories(dir);
  const std::string full = WriteSession(dir + "/full.vilrec", 9, true);
  const auto write = [&](const std::string& text) {
    std::ofstream(dir + "/d.vilrec", std::ios::binary | std::ios::trunc) << text;
    return dir + "/d.vilrec";
  };
  const auto line_of = [&](const std::string& text, std::size_t at) {
    return 1 +
           static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(at), '\n'));
  };
  const auto erase_line = [](std::string text, std::size_t at) {
    return text.erase(at, text.find('\n', at) + 1 - at);
  };
  // Tick 4's output record deleted.
  const std::size_t o4 = full.find("\nO 4 ") + 1;
  const std::string no_o4 = erase_line(full, o4);
  // Tick 5's group (T 5, its samples, O 5) deleted.
  const std::size_t t5 = full.find("\nT 5 ") + 1, t6 = full.find("\nT 6 ") + 1;
  const std::string no_t5 = full.substr(0, t5) + full.substr(t6);
  // The first tick's group deleted.
  const std::size_t t0 = full.find("\nT 0 ") + 1, t1 = full.find("\nT 1 ") + 1;
  const std::string no_t0 = full.substr(0, t0) + full.substr(t1);
  // The last output record deleted before the end record.
  const std::size_t o8 = full.find("\nO 8 ") + 1;
  const std::string no_o8 = erase_line(full, o8);
  const std::size_t h = full.find("\nH ") + 1;
  const std::string bad_header =
      full.substr(0, h) + "H {\"rate_hz\": 10,\n" + full.substr(full.find('\n', h) + 1);
  const std::string array_header =
      full.substr(0, h) + "H [1]\n" + full.substr(full.find('\n', h) + 1);
  const std::vector<std::pair<std::string, std::string>> damaged = {
      {no_o4, "line " + std::to_string(line_of(no_o4, o4)) + ": tick 4 has no output record (O)"},
      {no_t5, "line " + std::to_string(line_of(no_t5, t5)) +
                  ": tick 6 where tick 5 was expected: ticks 5..5 are missing"},
      {no_t0, "line 3: tick 1 where tick 0 was expected"},
      {no_o8, "tick 8 has no output record (O)"},
      {bad_header, "d.vilrec: line 2: the header (H) is not valid JSON"},
      {array_header, "d.vilrec: line 2: the header (H) is not a JSON object"},
  };
  for (const auto& [text, why] : damaged) {
    try {
      (void)ReadRecording(write(text));
      ADD_FAILURE() << "no error for: " << why;
    } catch (const RecordingError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr(why));
    }
  }
  // A cut inside tick 8 (after its samples, before its O) is a cut, not damage.
  const Recording cut = ReadRecording(write(full.substr(0, o8)));
  ASSERT_EQ(cut.ticks.size(), 9u);
  EXPECT_FALSE(cut.ticks.back().has_output);
  EXPECT_FALSE(cut.clean_end);
  std::filesystem::remove_all(dir);
}

// Issue 24 item 10: on a filling disk the writer stops at its first failed write with the file cut
// back to whole ticks, so it replays; when space comes back (another program freed some) nothing
// more is appended, so there is never a hole; Close names the recording and the OS error.
TEST(Recording, AFullDiskStopsTheRecordingAtAWholeTickPrefix) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_full");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/session.vilrec";
  const std::string reference = WriteSession(dir + "/ref.vilrec", 40, true);
  const std::size_t t17 = reference.find("\nT 17 ") + 1;
  for (const std::size_t limit : {t17 - 1, t17, t17 + 20, t17 + 200}) {
    RecordingWriter w(path, R"({"rate_hz":10,"note":"test"})", 5);
    w.InjectDiskFullForTest(limit, 3);  // three writes fail, then space is back
    std::vector<bridge::EgoSample> s;
    int next = 0;
    std::uint64_t stopped_at = 0;
    for (int k = 0; k < 40; ++k) {
      s.clear();
      for (int j = 0; j < k % 3; ++j) s.push_back(MakeSample(next++));
      w.WriteInputs(static_cast<std::uint64_t>(k), 1000 + k, 2000 + k, s);
      TickOutputRecord o;
      o.tick = static_cast<std::uint64_t>(k);
      o.sim_time_ms = 100 * (k + 1);
      o.ego_s_m = 67.5 + k / 3.0;
      o.ref_accel_mps2 = -1.0 / 3.0;
      o.surroundings = static_cast<std::uint32_t>(k % 7);
      w.WriteOutputs(o);
      if (!w.ok() && stopped_at == 0) stopped_at = static_cast<std::uint64_t>(k) + 1;
    }
    w.WriteEnd("{}");
    ASSERT_FALSE(w.ok()) << limit;
    EXPECT_EQ(w.error(), ENOSPC);
    try {
      w.Close();
      ADD_FAILURE() << "Close must fail";
    } catch (const core::IoError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr(path + ": write"));
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr("No space left on device"));
      EXPECT_THAT(std::string(e.what()),
                  ::testing::HasSubstr("ticks 0.." + std::to_string(w.ticks_kept() - 1)));
    }
    const Recording r = ReadRecording(path);
    EXPECT_EQ(r.bytes_ignored, 0u) << limit;
    EXPECT_FALSE(r.clean_end);
    ASSERT_EQ(r.ticks.size(), w.ticks_kept()) << limit;
    EXPECT_GE(r.ticks.size(), 10u);  // at least the ticks flushed before the limit
    EXPECT_LE(r.ticks.size(), 17u);  // the limit is inside tick 17's group or before it
    for (std::size_t k = 0; k < r.ticks.size(); ++k) {
      EXPECT_EQ(r.ticks[k].tick, k);
      EXPECT_TRUE(r.ticks[k].has_output);
    }
    // The file is byte for byte the reference's prefix.
    std::ifstream in(path, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    EXPECT_EQ(ss.str(), reference.substr(0, ss.str().size()));
    EXPECT_LE(ss.str().size(), limit);
  }
  std::filesystem::remove_all(dir);
}

// The same with a real file size limit (RLIMIT_FSIZE, SIGXFSZ ignored: EFBIG, the error path of a
// full disk), in a child process.
TEST(Recording, AFileSizeLimitStopsTheRecordingAtAWholeTickPrefix) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_fsize");
  std::filesystem::create_directories(dir);
  const std::string path = dir + "/session.vilrec";
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{3000, 3000};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(90);
    RecordingWriter w(path, "{}", 2);
    std::array<bridge::EgoSample, 2> samples{MakeSample(0), MakeSample(1)};
    for (int k = 0; k < 100; ++k) {
      w.WriteInputs(static_cast<std::uint64_t>(k), k, k, samples);
      TickOutputRecord o;
      o.tick = static_cast<std::uint64_t>(k);
      w.WriteOutputs(o);
    }
    if (w.ok()) ::_exit(91);
    try {
      w.Close();
    } catch (const core::IoError&) {
      ::_exit(w.error() == EFBIG ? 0 : 92);
    }
    ::_exit(93);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  const Recording r = ReadRecording(path);
  EXPECT_EQ(r.bytes_ignored, 0u);
  ASSERT_GT(r.ticks.size(), 2u);
  for (std::size_t k = 0; k < r.ticks.size(); ++k) {
    EXPECT_EQ(r.ticks[k].tick, k);
    EXPECT_TRUE(r.ticks[k].has_output);
    EXPECT_EQ(r.ticks[k].samples.size(), 2u);
  }
  std::filesystem::remove_all(dir);
}

// Issue 24 item 11: a FIFO, a device and a folder are refused at once (never read or waited on).
TEST(Recording, AFifoOrADeviceIsRefusedWithoutReading) {
  const std::string dir = ecovil::testing::FreshTestDir("vil_rec_fifo");
  std::filesystem::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir + "/fifo.vilrec").c_str(), 0600), 0);
  for (const std::string& p : {dir + "/fifo.vilrec", std::string("/dev/zero"), dir}) {
    try {
      (void)ReadRecording(p);
      ADD_FAILURE() << p;
    } catch (const RecordingError& e) {
      EXPECT_THAT(std::string(e.what()), ::testing::HasSubstr(p + ": not a regular file"));
    }
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ecovil::vil

namespace ecovil::vil {
namespace {

// Issue 24 item 10: the free-space verdict before a session (vil/server.h's stated minimum).
TEST(ServerFreeSpace, RefusesBelowTheMinimumAndWarnsBelowTheLowMark) {
  bool refuse = true;
  EXPECT_EQ(FreeSpaceProblem("runs/x", kLowFreeBytes, &refuse), "");
  EXPECT_FALSE(refuse);
  const std::string warn = FreeSpaceProblem("runs/x", kLowFreeBytes - 1, &refuse);
  EXPECT_FALSE(refuse);
  EXPECT_THAT(warn, ::testing::HasSubstr("runs/x: only 1023 MiB free"));
  const std::string error = FreeSpaceProblem("runs/x", kMinFreeBytes - 1, &refuse);
  EXPECT_TRUE(refuse);
  EXPECT_THAT(error,
              ::testing::HasSubstr("runs/x: only 63 MiB free (a session needs at least 64 MiB)"));
}

}  // namespace
}  // namespace ecovil::vil
