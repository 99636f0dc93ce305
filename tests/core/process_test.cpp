// core::RunProcess children die with their parent (issue 24 item 17: after kill -9 of a sweep,
// report.py and a worker's plot script kept running; both are started through RunProcess).

#include "core/process.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include "test_dirs.h"

namespace ecovil::core {
namespace {

namespace fs = std::filesystem;

bool Alive(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  if (!std::getline(stat, text)) return false;
  const auto close = text.rfind(')');
  return close != std::string::npos && close + 2 < text.size() && text[close + 2] != 'Z';
}

TEST(RunProcess, TheChildDiesWhenItsParentIsKilled) {
  const std::string dir = ecovil::testing::FreshTestDir("process_pdeathsig");
  fs::create_directories(dir);
  const std::string pid_file = dir + "/child.pid";
  // The parent stands for a sweep (or a worker) waiting in RunProcess for report.py (a plot
  // script).
  const pid_t parent = ::fork();
  if (parent == 0) {
    (void)RunProcess({"sh", "-c", "echo $$ > '" + pid_file + "'; exec sleep 60"});
    ::_exit(0);
  }
  pid_t child = 0;
  for (int i = 0; i < 200 && child == 0; ++i) {
    std::ifstream in(pid_file);
    if (!(in >> child)) child = 0;
    if (child == 0) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  ASSERT_GT(child, 0) << "the child never started";
  ASSERT_TRUE(Alive(child));
  ::kill(parent, SIGKILL);
  ::waitpid(parent, nullptr, 0);
  bool alive = true;
  for (int i = 0; i < 200 && alive; ++i) {
    alive = Alive(child);
    if (alive) std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  if (alive) ::kill(child, SIGKILL);
  EXPECT_FALSE(alive) << "child " << child << " outlived its killed parent";
}

TEST(RunProcess, ReportsWhyAChildDidNotStart) {
  const ProcessResult missing = RunProcess({"/nonexistent/tool"});
  EXPECT_FALSE(missing.started);
  EXPECT_EQ(missing.error, "/nonexistent/tool: No such file or directory");
  ProcessOptions o;
  o.work_dir = "/nonexistent/dir";
  EXPECT_EQ(RunProcess({"true"}, o).error, "true: No such file or directory");
  EXPECT_EQ(CaptureProcessOutput({"sh", "-c", "echo out; echo err >&2"}), "out\n");
}

}  // namespace
}  // namespace ecovil::core
