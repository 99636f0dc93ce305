#include "core/install_paths.h"

#include <dlfcn.h>

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "core/build_info.h"

namespace ecovil::core {

namespace fs = std::filesystem;

namespace {

bool IsInside(const fs::path& p, const fs::path& dir) {
  std::error_code ec;
  const fs::path d = fs::weakly_canonical(dir, ec);
  if (ec) return false;
  const auto rel = p.lexically_relative(d);
  return !rel.empty() && *rel.begin() != "..";
}

}  // namespace

std::string LoadedBinaryPath() {
  std::error_code ec;
  Dl_info info{};
  // The object holding this function: the executable, or the Python extension module.
  if (::dladdr(reinterpret_cast<void*>(&LoadedBinaryPath), &info) != 0 && info.dli_fname &&
      info.dli_fname[0] == '/') {
    const fs::path p = fs::canonical(info.dli_fname, ec);
    if (!ec) return p.string();
  }
  const fs::path exe = fs::canonical("/proc/self/exe", ec);  // main program: dli_fname is argv[0]
  return ec ? std::string() : exe.string();
}

bool IsBuildTreeBinary() {
  const std::string self = LoadedBinaryPath();
  return !self.empty() && IsInside(fs::path(self), fs::path(build::kBinaryDir));
}

namespace {

std::string ResolveDataDir() {
  if (const char* env = std::getenv("ECOVIL_DATA_DIR"); env && *env) return env;
  if (IsBuildTreeBinary()) return build::kSourceDir;
  const std::string self = LoadedBinaryPath();
  if (self.empty()) return {};
  std::error_code ec;
  for (fs::path dir = fs::path(self).parent_path(); !dir.empty(); dir = dir.parent_path()) {
    if (fs::is_directory(dir / "share" / "ecovil" / "tools", ec)) {
      return (dir / "share" / "ecovil").string();
    }
    if (dir == dir.root_path()) break;
  }
  return {};
}

}  // namespace

// Resolved once, at the first call (main() makes it early): a binary rebuilt while it runs (a long
// sweep during development) reads /proc/self/exe as ".../ecovil (deleted)" afterwards, which lies
// in no tree, and its report step found no tools/report.py.
std::string DataDir() {
  static const std::string dir = ResolveDataDir();
  return dir;
}

std::string ToolScript(const std::string& name) {
  const std::string dir = DataDir();
  return dir.empty() ? name : dir + "/tools/" + name;
}

std::string BuildRevisionText() {
  return std::string(BuildRevision()) + (BuildDirty() ? "-dirty" : "");
}

std::string VersionString() {
  return std::string(build::kVersion) + " (git " + BuildRevision() +
         (BuildDirty() ? ", dirty)" : ")");
}

}  // namespace ecovil::core
