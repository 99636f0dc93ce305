// Outputs are complete or absent (core/file_io.h): a write that fails (here: the file size limit,
// RLIMIT_FSIZE, the same error path as a full disk) throws with the path and the OS error and
// leaves neither the file nor its temporary behind. Child processes get no shell (core/process.h).

#include "core/file_io.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "core/config_error.h"
#include "core/process.h"
#include "test_dirs.h"

namespace ecovil::core {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Runs fn in a child process whose files may not grow beyond limit_bytes (SIGXFSZ ignored, so a
// write fails with EFBIG instead of killing the process); the child's message goes to msg_path.
// Returns the child's exit code.
template <typename Fn>
int WithFileSizeLimit(rlim_t limit_bytes, Fn fn) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{limit_bytes, limit_bytes};
    if (::setrlimit(RLIMIT_FSIZE, &lim) != 0) ::_exit(90);
    ::_exit(fn());
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 100 + WTERMSIG(status);
}

TEST(WriteFileAtomic, WritesTheWholeTextAndLeavesNoTemporary) {
  const std::string dir = ecovil::testing::FreshTestDir("file_io_ok");
  fs::create_directories(dir);
  WriteFileAtomic(dir + "/a.json", "{\"x\": 1}\n");
  EXPECT_EQ(Read(dir + "/a.json"), "{\"x\": 1}\n");
  EXPECT_FALSE(fs::exists(dir + "/a.json.tmp"));
  WriteFileAtomic(dir + "/a.json", "2\n");  // replaces
  EXPECT_EQ(Read(dir + "/a.json"), "2\n");
}

TEST(WriteFileAtomic, AFailedWriteThrowsWithPathAndOsErrorAndLeavesNothing) {
  const std::string dir = ecovil::testing::FreshTestDir("file_io_full");
  fs::create_directories(dir);
  const std::string msg = dir + "/message.txt";
  const int rc = WithFileSizeLimit(4096, [&] {
    try {
      WriteFileAtomic(dir + "/summary.json", std::string(64 * 1024, 'x'));
    } catch (const IoError& e) {
      std::ofstream(msg) << e.what();  // short: fits under the limit
      return 1;
    }
    return 0;
  });
  EXPECT_EQ(rc, 1) << "the write must fail, not look like success";
  EXPECT_THAT(Read(msg), HasSubstr(dir + "/summary.json"));
  EXPECT_THAT(Read(msg), HasSubstr("File too large"));
  EXPECT_FALSE(fs::exists(dir + "/summary.json"));
  EXPECT_FALSE(fs::exists(dir + "/summary.json.tmp"));
}

TEST(AtomicFileWriter, StreamedFileAppearsOnlyOnCommitAndAFailureIsSticky) {
  const std::string dir = ecovil::testing::FreshTestDir("file_io_stream");
  fs::create_directories(dir);
  {
    AtomicFileWriter w(dir + "/t.csv");
    w.Write("a,b\n");
    EXPECT_FALSE(fs::exists(dir + "/t.csv"));
    w.Commit();
  }
  EXPECT_EQ(Read(dir + "/t.csv"), "a,b\n");
  {
    AtomicFileWriter w(dir + "/abandoned.csv");
    w.Write("x");
  }  // never committed: nothing is left
  EXPECT_FALSE(fs::exists(dir + "/abandoned.csv"));
  EXPECT_FALSE(fs::exists(dir + "/abandoned.csv.tmp"));
  const int rc = WithFileSizeLimit(8192, [&] {
    AtomicFileWriter w(dir + "/big.csv");
    for (int i = 0; i < 1000; ++i) w.Write(std::string(100, 'y') + "\n");
    try {
      w.Commit();
    } catch (const IoError&) {
      return 1;
    }
    return 0;
  });
  EXPECT_EQ(rc, 1);
  EXPECT_FALSE(fs::exists(dir + "/big.csv"));
  EXPECT_FALSE(fs::exists(dir + "/big.csv.tmp"));
}

TEST(RunProcess, PassesArgumentsVerbatimWithoutAShell) {
  const std::string dir = ecovil::testing::FreshTestDir("process_noshell");
  fs::create_directories(dir);
  const std::string evil = "x'; touch " + dir + "/PWNED; '$(touch " + dir + "/PWNED2)";
  ProcessOptions o;
  o.log_path = dir + "/log.txt";
  const ProcessResult r = RunProcess({"printf", "%s|", evil, "a b"}, o);
  ASSERT_TRUE(r.ok()) << r.error;
  EXPECT_EQ(Read(dir + "/log.txt"), evil + "|a b|");
  EXPECT_FALSE(fs::exists(dir + "/PWNED"));
  EXPECT_FALSE(fs::exists(dir + "/PWNED2"));
  o.work_dir = dir;
  o.log_path = dir + "/pwd.txt";
  ASSERT_TRUE(RunProcess({"pwd"}, o).ok());
  EXPECT_EQ(fs::canonical(Read(dir + "/pwd.txt").substr(0, Read(dir + "/pwd.txt").size() - 1)), fs::canonical(dir));
  const ProcessResult missing = RunProcess({"/nonexistent/tool"});
  EXPECT_FALSE(missing.ok());
  EXPECT_THAT(missing.error, HasSubstr("No such file"));
  EXPECT_EQ(RunProcess({"sh", "-c", "exit 3"}).exit_code, 3);
  EXPECT_EQ(CaptureProcessOutput({"printf", "%s", evil}), evil);
}

}  // namespace
}  // namespace ecovil::core

namespace ecovil::core {
namespace {

// Issue 24 items 11, 17: input files are regular files of a bounded size; a FIFO, a device, a
// folder, an oversized file and a symbolic link loop are each named, and nothing blocks.
TEST(ReadInputFile, RefusesFifosDevicesFoldersLoopsAndOversizedFilesByName) {
  const std::string dir = ecovil::testing::FreshTestDir("file_io_input");
  fs::create_directories(dir);
  std::ofstream(dir + "/ok.txt") << "hello\n";
  EXPECT_EQ(ReadInputFile(dir + "/ok.txt", 6, "scenario"), "hello\n");
  ASSERT_EQ(::mkfifo((dir + "/fifo").c_str(), 0600), 0);
  fs::create_symlink(dir + "/b", dir + "/a");
  fs::create_symlink(dir + "/a", dir + "/b");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {dir + "/fifo", "not a regular file (a FIFO)"},
      {"/dev/zero", "not a regular file (a character device)"},
      {dir, "not a regular file (a folder)"},
      {dir + "/a", "cannot open the scenario file: a symbolic link loop"},
      {dir + "/missing", "cannot open the scenario file (it does not exist)"},
  };
  for (const auto& [path, why] : cases) {
    try {
      (void)ReadInputFile(path, 1000, "scenario");
      ADD_FAILURE() << path;
    } catch (const ConfigError& e) {
      EXPECT_THAT(std::string(e.what()), HasSubstr(path + ": " + why));
    }
    EXPECT_THROW(CheckInputFile(path, 1000, "scenario"), ConfigError) << path;
  }
  try {
    (void)ReadInputFile(dir + "/ok.txt", 5, "scenario");
    ADD_FAILURE();
  } catch (const ConfigError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("is 6 bytes, more than the 5 it may have"));
  }
  EXPECT_TRUE(FreeBytes(dir).has_value());
  EXPECT_FALSE(FreeBytes(dir + "/missing/x").has_value());
}

}  // namespace
}  // namespace ecovil::core
