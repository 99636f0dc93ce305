#pragma once
// Where the program finds its helper files (tools/*.py plot and report scripts, scenarios), and
// the version of the build (`ecovil --version`).
//
// Rule: a binary (the `ecovil` program or the Python module) that lives in the build tree it was
// built in uses the source tree; any other copy (installed, or unpacked from the .deb anywhere)
// uses the first ancestor of its own directory that holds share/ecovil/tools, i.e.
// <prefix>/share/ecovil. It never falls back to the source tree, so an installed binary cannot
// silently depend on a checkout. ECOVIL_DATA_DIR overrides both.

#include <string>

namespace ecovil::core {

// The file (executable or shared object) this code was loaded from, canonical.
[[nodiscard]] std::string LoadedBinaryPath();

// True when LoadedBinaryPath() is inside the build tree (CMake's binary dir).
[[nodiscard]] bool IsBuildTreeBinary();

// Directory holding tools/ and scenarios/ (see the rule above); empty when none is found. Resolved
// once, at the first call.
[[nodiscard]] std::string DataDir();

// DataDir()/tools/<name>; when no data dir is found, the bare name (the caller's command then
// fails with "can't open file '<name>'" in its log).
[[nodiscard]] std::string ToolScript(const std::string& name);

// Git revision of the build (12 hex digits, or "unknown") and whether tracked files differed
// from it when it was built. Generated at build time (cmake/git_revision.cmake).
[[nodiscard]] const char* BuildRevision();
[[nodiscard]] bool BuildDirty();
// The two as one text, as outputs record it: "8ea65ae1c2d3", "8ea65ae1c2d3-dirty" or "unknown".
// Fixed when the binary is built: a checkout changed after the build does not change it.
[[nodiscard]] std::string BuildRevisionText();

// "0.1.0 (git 8ea65ae1c2d3, dirty)" / "0.1.0 (git 8ea65ae1c2d3)".
[[nodiscard]] std::string VersionString();

}  // namespace ecovil::core
