#pragma once
// Output files that are either complete or absent: written to "<path>.tmp", every write checked,
// flushed, closed, fsynced and renamed into place (then the folder is fsynced). Any failure throws
// IoError naming the path and the OS error ("x/summary.json: write: No space left on device") and
// removes the temporary file, so a full disk can never look like success.

#include <cstdint>
#include <cstdio>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace ecovil::core {

class IoError : public std::runtime_error {
 public:
  // what(): "<path>: <operation>: <strerror(errnum)>"
  IoError(const std::string& path, const std::string& operation, int errnum);
  explicit IoError(const std::string& message) : std::runtime_error(message) {}
};

// Writes `text` to `path` atomically (temporary file + fsync + rename). Throws IoError.
void WriteFileAtomic(const std::string& path, std::string_view text);

// A file written incrementally (trajectories, recordings) that appears under its name only on
// Commit(). Errors are sticky: the first failed write is reported by Commit() (or by Check()).
// Destroying an uncommitted writer removes the temporary file.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::string path);  // creates "<path>.tmp"; throws IoError
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void Write(std::string_view text);  // buffered; no throw, no allocation
  void Check() const;                 // throws IoError if a write already failed
  void Commit();                      // flush, fsync, close, rename; throws IoError
  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] bool ok() const { return error_ == 0; }

 private:
  void Fail(const char* op, int err);
  std::string path_;
  std::string tmp_;
  std::FILE* file_ = nullptr;
  const char* failed_op_ = "";
  int error_ = 0;
};

// Removes `path` if it exists (a file); throws IoError when it exists and cannot be removed.
void RemoveIfExists(const std::string& path);

// Input files (scenarios, recordings, matrices): the file must be a regular file (symbolic links
// followed) of at most max_bytes, or a ConfigError "<path>: <problem>" says why not: it does not
// exist, a symbolic link loop, not a regular file (a FIFO, a device such as /dev/zero, a folder),
// larger than max_bytes, no permission. `what` names the kind of file ("scenario", "recording").
// The file is opened without blocking (a FIFO never hangs) and checked on the open descriptor.
void CheckInputFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what);
// CheckInputFile, then the whole text; never more than max_bytes (a file that grows meanwhile is
// refused too).
[[nodiscard]] std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes,
                                        const std::string& what);

// Free bytes for an unprivileged writer in the file system holding `path` (statvfs f_bavail);
// nullopt when it cannot be read.
[[nodiscard]] std::optional<std::uint64_t> FreeBytes(const std::string& path);

}  // namespace ecovil::core
