#pragma once
// Scratch directories for tests: unique per process, because ctest -j runs test processes in
// parallel and two of them must never share a SUMO network or output directory.

#include <unistd.h>

#include <filesystem>
#include <string>

namespace ecovil::testing {

// temp/ecovil_<tag>_<pid>, left as it is.
inline std::filesystem::path TestScratchPath(const std::string& tag) {
  return std::filesystem::temp_directory_path() /
         ("ecovil_" + tag + "_" + std::to_string(static_cast<long>(::getpid())));
}

// The same, emptied first.
inline std::string FreshTestDir(const std::string& tag) {
  const auto d = TestScratchPath(tag);
  std::filesystem::remove_all(d);
  return d.string();
}

}  // namespace ecovil::testing
