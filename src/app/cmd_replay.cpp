// `ecovil replay <recording> --out DIR`: re-runs a recorded VIL session from its recorded inputs,
// without DDS or real time, writes the same run outputs and checks every tick against the
// recording.

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "app/cli_checks.h"
#include "app/command.h"
#include "vil/recording.h"
#include "vil/replay.h"

namespace ecovil::app {
namespace {

int CmdReplay(int argc, char** argv) {
  CLI::App cli{
      "Replay a recorded vehicle-in-the-loop session (ecovil serve) and reproduce its outputs."};
  vil::ReplayOptions o;
  bool no_plot = false;
  std::string export_format;
  cli.add_option("recording", o.recording_path,
                 "the session's recording (<run dir>/session.vilrec)")
      ->required();
  cli.add_option("--out", o.out_dir, "output directory")->required()->check(OutputDir());
  cli.add_flag("--no-plot", no_plot, "skip the plots (timespace.png, run_panels.png / .svg)");
  cli.add_option("--export", export_format,
                 "write what the car sent and received as CSV into --out instead of replaying "
                 "(ego_samples.csv, ticks.csv; docs/watching-and-reopening.md)")
      ->check(CLI::IsMember({"csv"}));
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return ParseExit(cli, e);
  }
  o.plot = !no_plot;
  if (!export_format.empty()) {
    try {
      const vil::Recording rec = vil::ReadRecording(o.recording_path);
      std::filesystem::create_directories(o.out_dir);
      const vil::CsvExportSummary s = vil::ExportRecordingCsv(rec, o.out_dir);
      std::printf("ecovil replay: exported %llu ticks and %llu ego samples%s to %s (",
                  static_cast<unsigned long long>(s.tick_rows),
                  static_cast<unsigned long long>(s.sample_rows),
                  rec.clean_end ? "" : " (recording cut short)", o.out_dir.c_str());
      for (std::size_t i = 0; i < s.files.size(); ++i)
        std::printf("%s%s", i ? ", " : "", s.files[i].c_str());
      std::printf(")\n");
      return 0;
    } catch (const std::exception& e) {
      return ErrorExit("replay", e);
    }
  }
  for (int i = 0; i < argc; ++i) o.command_line.emplace_back(argv[i]);
  try {
    const vil::ReplaySummary s = vil::Replay(o);
    std::printf(
        "ecovil replay: %llu ticks replayed, %llu compared, %llu mismatching%s; recording %s%s\n",
        static_cast<unsigned long long>(s.ticks), static_cast<unsigned long long>(s.ticks_compared),
        static_cast<unsigned long long>(s.mismatches),
        s.mismatches ? (" (first at tick " + std::to_string(s.first_mismatch_tick) + ")").c_str()
                     : "",
        s.recording_complete ? "complete" : "cut short (session did not end cleanly)",
        s.bytes_ignored
            ? (", " + std::to_string(s.bytes_ignored) + " bytes of incomplete tail ignored").c_str()
            : "");
    std::printf("outputs in %s\n", o.out_dir.c_str());
    return s.mismatches == 0 ? 0 : 4;
  } catch (const std::exception& e) {
    return ErrorExit("replay", e);
  }
}

const CommandRegistrar kRegistrar{
    "replay", "replay a recorded VIL session without DDS or real time", &CmdReplay};

}  // namespace
}  // namespace ecovil::app
