// Issue 24 (items 8, 11, 12, 14, 17): bad command-line values and bad input files, from the
// command line as a user meets them. Every case is refused before anything runs (no SUMO, no DDS),
// with an error naming the option or the file, and exit code 2 (bad input) from every command.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "ecovil_exe.h"
#include "test_dirs.h"

namespace {

namespace fs = std::filesystem;
using ecovil::testing::Ecovil;
using ::testing::HasSubstr;

const std::string kScenarios = std::string(ECOVIL_SOURCE_DIR) + "/scenarios";
constexpr unsigned kTimeout_s = 60;  // every case here ends in well under a second

// The sub-commands `ecovil --help` lists.
std::vector<std::string> Commands(const std::string& dir) {
  const auto o = Ecovil({"--help"}, dir + "/help.txt");
  std::vector<std::string> out;
  std::istringstream in(o.output);
  std::string line;
  const std::regex row(R"(^  ([a-z][a-z0-9-]*) +\S.*$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, row)) out.push_back(m[1]);
  }
  return out;
}

// The floating options of a command: those its --help shows with CLI11's type FLOAT.
std::vector<std::string> FloatOptions(const std::string& command, const std::string& dir) {
  const auto o = Ecovil({command, "--help"}, dir + "/help_" + command + ".txt");
  std::vector<std::string> out;
  std::istringstream in(o.output);
  std::string line;
  const std::regex row(R"(^\s+(?:-\w,)?(--[a-z0-9-]+) FLOAT\b.*$)");
  std::smatch m;
  while (std::getline(in, line)) {
    if (std::regex_match(line, m, row)) out.push_back(m[1]);
  }
  return out;
}

// Arguments that make each command fail fast if a value were accepted: positional inputs that do
// not exist (the run would stop at loading them, not start SUMO).
std::vector<std::string> BaseArgs(const std::string& command, const std::string& dir) {
  const std::string missing = dir + "/missing.yaml";
  if (command == "replay") return {dir + "/missing.vilrec", "--out", dir + "/out_replay"};
  if (command == "sweep") return {missing, "--out", dir + "/out_sweep"};
  if (command == "plan") return {"--out", dir + "/out_plan", "--no-plot"};
  if (command == "reference") return {"--random", "1"};
  if (command == "regress") return {"--case", "no_such_case", "--out", dir + "/out_regress"};
  if (command == "net") return {missing, "--out", dir + "/out_net"};
  return {missing};
}

TEST(CliInput, EveryFloatingOptionOfEveryCommandRefusesNanAndInfWithExitCode2) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_input_nan");
  fs::create_directories(dir);
  const auto commands = Commands(dir);
  ASSERT_GE(commands.size(), 8u);
  int checked = 0;
  for (const auto& c : commands) {
    for (const auto& opt : FloatOptions(c, dir)) {
      for (const char* value : {"nan", "inf", "-inf", "NaN"}) {
        auto args = BaseArgs(c, dir);
        args.insert(args.begin(), c);
        args.push_back(opt);
        args.push_back(value);
        const auto o = Ecovil(args, dir + "/out.txt", 0, kTimeout_s);
        EXPECT_EQ(o.exit_code, 2) << "ecovil " << c << " " << opt << " " << value << "\n"
                                  << o.output;
        EXPECT_THAT(o.output, HasSubstr(opt + ": " + value + " is not a finite number"))
            << "ecovil " << c << " " << opt << " " << value;
        ++checked;
      }
    }
  }
  // plan (4), serve (4), reference (2), regress (2), run (2), pose, bench, sweep (1) at least.
  EXPECT_GE(checked, 4 * 17);
  EXPECT_FALSE(fs::exists(dir + "/out_plan/plan.csv"));
}

TEST(CliInput, ReferenceSeedIsRangeCheckedLikeRunSeed) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_input_seed");
  fs::create_directories(dir);
  for (const char* seed : {"-1", "18446744073709551616", "1e23", "2147483648", "x"}) {
    const auto o =
        Ecovil({"reference", "--random", "1", "--seed", seed}, dir + "/o.txt", 0, kTimeout_s);
    EXPECT_EQ(o.exit_code, 2) << seed << "\n" << o.output;
    EXPECT_THAT(o.output, HasSubstr("--seed")) << seed;
  }
  const auto ok = Ecovil({"reference", "--random", "1", "--seed", "2147483647", "--no-constrained"},
                         dir + "/ok.txt", 0, kTimeout_s);
  EXPECT_EQ(ok.signal, 0) << ok.output;
  EXPECT_THAT(ok.output, HasSubstr("seed 2147483647"));
}

TEST(CliInput, BadInputExitsWith2FromEveryCommand) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_input_rc");
  fs::create_directories(dir);
  const std::string missing = dir + "/missing.yaml";
  const std::vector<std::vector<std::string>> cases = {
      {"run", missing},
      {"serve", missing, "--out", dir + "/s"},
      {"pose", missing},
      {"net", missing, "--out", dir + "/n"},
      {"bench", missing},
      {"replay", dir + "/missing.vilrec", "--out", dir + "/r"},
      {"serve", kScenarios + "/vil-short.yaml", "--no-such-option"},
      {"plan", "--out", dir + "/p", "--sample-s", "100"},  // CLI11's range check (was 105)
      {"reference"},                                       // nothing to do
  };
  for (const auto& args : cases) {
    const auto o = Ecovil(args, dir + "/o.txt", 0, kTimeout_s);
    EXPECT_EQ(o.exit_code, 2) << args[0] << " " << args[1] << "\n" << o.output;
  }
  const auto help = Ecovil({"serve", "--help"}, dir + "/h.txt", 0, kTimeout_s);
  EXPECT_EQ(help.exit_code, 0);
}

TEST(CliInput, OutWithACommaIsRefusedBeforeTheFolderIsCreated) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_input_comma");
  fs::create_directories(dir);
  const std::string out = dir + "/a,b";
  const std::vector<std::vector<std::string>> cases = {
      {"serve", kScenarios + "/vil-short.yaml", "--out", out},
      {"net", kScenarios + "/synthetic.yaml", "--out", out},
      {"plan", "--out", out, "--no-plot"},
      {"replay", dir + "/x.vilrec", "--out", out},
      {"regress", "--out", out, "--case", "no_such_case"},
      {"run", kScenarios + "/synthetic.yaml", "--out", out},
      {"sweep", kScenarios + "/matrix-smoke.yaml", "--out", out},
  };
  for (const auto& args : cases) {
    const auto o = Ecovil(args, dir + "/o.txt", 0, kTimeout_s);
    EXPECT_EQ(o.exit_code, 2) << args[0] << "\n" << o.output;
    EXPECT_THAT(o.output, HasSubstr("comma")) << args[0];
    EXPECT_FALSE(fs::exists(out)) << args[0] << " created the folder before refusing it";
  }
}

// Item 11: a FIFO hung `serve` and `replay` for ever, /dev/zero read until bad_alloc; item 17: a
// symbolic link loop was "does not exist".
TEST(CliInput, ServeAndReplayRefuseFifosDevicesAndSymlinkLoopsAtOnce) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_input_files");
  fs::create_directories(dir);
  ASSERT_EQ(::mkfifo((dir + "/fifo.yaml").c_str(), 0600), 0);
  fs::create_symlink(dir + "/loop_b.yaml", dir + "/loop_a.yaml");
  fs::create_symlink(dir + "/loop_a.yaml", dir + "/loop_b.yaml");
  const std::vector<std::pair<std::string, std::string>> inputs = {
      {dir + "/fifo.yaml", "not a regular file (a FIFO)"},
      {"/dev/zero", "not a regular file (a character device)"},
      {dir + "/loop_a.yaml", "a symbolic link loop"},
      {dir, "not a regular file (a folder)"},
  };
  for (const auto& [input, why] : inputs) {
    for (const std::string command : {"serve", "replay", "run", "pose"}) {
      std::vector<std::string> args = {command, input};
      if (command == "serve" || command == "replay") {
        args.insert(args.end(), {"--out", dir + "/out_" + command, "--no-plot"});
      }
      if (command == "serve") args.insert(args.end(), {"--domain", "216", "--duration-s", "0.5"});
      const auto o = Ecovil(args, dir + "/o.txt", 0, kTimeout_s);
      EXPECT_EQ(o.signal, 0) << command << " " << input << " (hung or crashed)\n" << o.output;
      EXPECT_EQ(o.exit_code, 2) << command << " " << input << "\n" << o.output;
      EXPECT_THAT(o.output, HasSubstr(input + ": ")) << command;
      EXPECT_THAT(o.output, HasSubstr(why)) << command << " " << input;
    }
  }
}

// Item 8: the security permissions grant the ecovil_* names only.
TEST(CliInput, Ros2NamesWithSecurityIsRefused) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_input_ros2sec");
  fs::create_directories(dir);
  const auto o = Ecovil({"serve", kScenarios + "/vil-short.yaml", "--out", dir + "/s",
                         "--ros2-names", "--security", dir, "--domain", "216"},
                        dir + "/o.txt", 0, kTimeout_s);
  EXPECT_EQ(o.exit_code, 2) << o.output;
  EXPECT_THAT(o.output, HasSubstr("--ros2-names with --security"));
  EXPECT_FALSE(fs::exists(dir + "/s/session.vilrec"));
#ifdef ECOVIL_STANDIN_EXE
  ecovil::core::ProcessOptions po;
  po.log_path = dir + "/standin.txt";
  const auto car = ecovil::core::RunProcess({ECOVIL_STANDIN_EXE, "--ros2-names", "--security", dir,
                                             "--domain-id", "216", "--duration-s", "1"},
                                            po);
  EXPECT_EQ(car.exit_code, 2);
  EXPECT_THAT(ecovil::testing::Read(po.log_path), HasSubstr("--ros2-names with --security"));
  // The stand-in takes the server's domains only (it accepted any id before).
  po.log_path = dir + "/standin_domain.txt";
  const auto far =
      ecovil::core::RunProcess({ECOVIL_STANDIN_EXE, "--domain-id", "231", "--duration-s", "1"}, po);
  EXPECT_EQ(far.exit_code, 2);
  EXPECT_THAT(ecovil::testing::Read(po.log_path), HasSubstr("--domain-id"));
#endif
  // 231 and 232: Cyclone's port mapping takes them, no governance can cover them.
  for (const char* id : {"231", "232"}) {
    const auto d = Ecovil({"serve", kScenarios + "/vil-short.yaml", "--domain", id}, dir + "/d.txt",
                          0, kTimeout_s);
    EXPECT_EQ(d.exit_code, 2) << d.output;
    EXPECT_THAT(d.output, HasSubstr("--domain")) << id;
  }
}

// Item 8: the governance tools/vil-security.sh writes covers every domain `serve --domain` takes
// (0 .. 230; Cyclone 0.10 cannot parse a governance with a larger id).
TEST(CliInput, TheGovernanceCoversEveryDomainServeAccepts) {
  const std::string dir = ecovil::testing::FreshTestDir("cli_input_governance");
  fs::create_directories(dir);
  const std::string script = std::string(ECOVIL_SOURCE_DIR) + "/tools/vil-security.sh";
  ecovil::core::ProcessOptions po;
  po.log_path = dir + "/log.txt";
  const auto r = ecovil::core::RunProcess({"bash", script, "init", dir + "/sec"}, po);
  ASSERT_TRUE(r.ok()) << ecovil::testing::Read(po.log_path);
  const std::string gov = ecovil::testing::Read(dir + "/sec/governance.xml");
  EXPECT_THAT(gov, HasSubstr("<min>0</min>"));
  EXPECT_THAT(gov, HasSubstr("<max>230</max>"));
  const std::string perm = ecovil::testing::Read(dir + "/sec/server/permissions.xml");
  EXPECT_THAT(perm, HasSubstr("<max>230</max>"));
  const auto serve_help = Ecovil({"serve", "--help"}, dir + "/h.txt");
  EXPECT_THAT(serve_help.output, HasSubstr("[0 - 230]"));
  const auto bad =
      ecovil::core::RunProcess({"bash", script, "init", dir + "/sec2", "--domains", "0-231"}, po);
  EXPECT_EQ(bad.exit_code, 2);
}

}  // namespace
