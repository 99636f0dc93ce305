// The revision a binary reports is the one it was built from (core/install_paths.h), generated at
// build time by cmake/git_revision.cmake with a dirty flag, not read from the checkout at run time.

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include "core/install_paths.h"
#include "core/process.h"
#include "testing/text.h"

namespace ecovil::core {
namespace {

namespace fs = std::filesystem;

TEST(BuildRevision, TextIsTheBuiltRevisionWithItsDirtyFlag) {
  const std::string text = BuildRevisionText();
  EXPECT_TRUE(std::regex_match(text, std::regex("([0-9a-f]{12}(-dirty)?|unknown)"))) << text;
  EXPECT_EQ(text, std::string(BuildRevision()) + (BuildDirty() ? "-dirty" : ""));
  EXPECT_NE(VersionString().find(BuildRevision()), std::string::npos);
}

std::string ReadAll(const fs::path& p) { return ecovil::testing::ReadText(p.string()); }

std::string Trim(std::string s) {
  while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
  return s;
}

// Runs the generator on a scratch repository: clean, then with a tracked file changed, then after
// a new commit. What it writes is what the binary then reports.
TEST(BuildRevision, GeneratorRecordsHeadAndWhetherTrackedFilesDiffer) {
  const fs::path dir =
      fs::temp_directory_path() / ("ecovil_build_revision_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string repo = dir.string();
  const auto git = [&](std::vector<std::string> args) {
    std::vector<std::string> argv = {"git",           "-C", repo, "-c", "user.name=t", "-c",
                                     "user.email=t@t"};
    argv.insert(argv.end(), args.begin(), args.end());
    ASSERT_TRUE(RunProcess(argv).ok());
  };
  const fs::path out = dir / "out.cpp";
  const auto generate = [&] {
    const std::vector<std::string> argv = {
        "cmake",
        "-DSRC=" + repo,
        "-DIN=" + std::string(ECOVIL_SOURCE_DIR) + "/src/core/build_revision.cpp.in",
        "-DOUT=" + out.string(),
        "-P",
        std::string(ECOVIL_SOURCE_DIR) + "/cmake/git_revision.cmake"};
    EXPECT_TRUE(RunProcess(argv).ok());
    return ReadAll(out);
  };
  git({"init", "-q"});
  { std::ofstream(dir / "a.txt") << "one\n"; }
  git({"add", "a.txt"});
  git({"commit", "-q", "-m", "one"});
  const std::string rev1 =
      Trim(CaptureProcessOutput({"git", "-C", repo, "rev-parse", "--short=12", "HEAD"}));
  ASSERT_EQ(rev1.size(), 12u);

  std::string gen = generate();
  EXPECT_NE(gen.find("return \"" + rev1 + "\";"), std::string::npos) << gen;
  EXPECT_NE(gen.find("return false;"), std::string::npos) << gen;

  { std::ofstream(dir / "a.txt") << "two\n"; }
  gen = generate();
  EXPECT_NE(gen.find("return \"" + rev1 + "\";"), std::string::npos) << gen;
  EXPECT_NE(gen.find("return true;"), std::string::npos) << gen;  // dirty

  git({"commit", "-q", "-am", "two"});
  const std::string rev2 =
      Trim(CaptureProcessOutput({"git", "-C", repo, "rev-parse", "--short=12", "HEAD"}));
  gen = generate();
  EXPECT_NE(rev2, rev1);
  EXPECT_NE(gen.find("return \"" + rev2 + "\";"), std::string::npos) << gen;
  EXPECT_NE(gen.find("return false;"), std::string::npos) << gen;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace ecovil::core
