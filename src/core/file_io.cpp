#include "core/file_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/config_error.h"

namespace ecovil::core {

namespace {

std::string ParentDir(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

// fsync of the folder makes the rename itself durable; a folder that cannot be opened (e.g. no
// read permission) is not an error, the data is already synced.
void SyncDir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

IoError::IoError(const std::string& path, const std::string& operation, int errnum)
    : std::runtime_error(path + ": " + operation + ": " + std::strerror(errnum)) {}

void WriteFileAtomic(const std::string& path, std::string_view text) {
  AtomicFileWriter w(path);
  w.Write(text);
  w.Commit();
}

AtomicFileWriter::AtomicFileWriter(std::string path) : path_(std::move(path)), tmp_(path_ + ".tmp") {
  file_ = std::fopen(tmp_.c_str(), "wbe");
  if (file_ == nullptr) {
    const int err = errno;
    throw IoError(path_, "create " + tmp_, err);
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  if (file_ != nullptr) {
    std::fclose(file_);
    ::unlink(tmp_.c_str());
  }
}

void AtomicFileWriter::Fail(const char* op, int err) {
  if (error_ != 0) return;
  failed_op_ = op;
  error_ = err != 0 ? err : EIO;
}

void AtomicFileWriter::Write(std::string_view text) {
  if (error_ != 0 || file_ == nullptr || text.empty()) return;
  errno = 0;
  if (std::fwrite(text.data(), 1, text.size(), file_) != text.size()) Fail("write", errno);
}

void AtomicFileWriter::Check() const {
  if (error_ != 0) throw IoError(path_, failed_op_, error_);
}

void AtomicFileWriter::Commit() {
  if (file_ == nullptr) throw IoError(path_, "commit", EBADF);
  errno = 0;
  if (error_ == 0 && std::fflush(file_) != 0) Fail("write", errno);
  if (error_ == 0 && ::fsync(fileno(file_)) != 0) Fail("fsync", errno);
  errno = 0;
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (error_ == 0 && rc != 0) Fail("close", errno);
  if (error_ == 0 && std::rename(tmp_.c_str(), path_.c_str()) != 0) Fail("rename", errno);
  if (error_ != 0) {
    ::unlink(tmp_.c_str());
    throw IoError(path_, failed_op_, error_);
  }
  SyncDir(ParentDir(path_));
}

namespace {

// Opens `path` for reading (non-blocking: a FIFO without a writer returns at once) and checks the
// descriptor; returns it open, or throws ConfigError.
int OpenInputFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what,
                  std::uintmax_t* size) {
  const std::string kind = what.empty() ? std::string("file") : what + " file";
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT)
      throw ConfigError(path, "", "cannot open the " + kind + " (it does not exist)");
    if (err == ELOOP) {
      throw ConfigError(
          path, "",
          "cannot open the " + kind + ": a symbolic link loop (too many levels of symbolic links)");
    }
    throw ConfigError(path, "", "cannot open the " + kind + ": " + std::strerror(err));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw ConfigError(path, "", "cannot read the " + kind + "'s status: " + std::strerror(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    const char* type = S_ISDIR(st.st_mode)    ? "a folder"
                       : S_ISFIFO(st.st_mode) ? "a FIFO"
                       : S_ISCHR(st.st_mode)  ? "a character device"
                       : S_ISBLK(st.st_mode)  ? "a block device"
                       : S_ISSOCK(st.st_mode) ? "a socket"
                                              : "a special file";
    throw ConfigError(
        path, "",
        std::string("not a regular file (") + type + "); the " + kind + " must be a regular file");
  }
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw ConfigError(path, "",
                      "the " + kind + " is " + std::to_string(st.st_size) +
                          " bytes, more than the " + std::to_string(max_bytes) + " it may have");
  }
  *size = static_cast<std::uintmax_t>(st.st_size);
  return fd;
}

}  // namespace

void CheckInputFile(const std::string& path, std::uintmax_t max_bytes, const std::string& what) {
  std::uintmax_t size = 0;
  ::close(OpenInputFile(path, max_bytes, what, &size));
}

std::string ReadInputFile(const std::string& path, std::uintmax_t max_bytes,
                          const std::string& what) {
  std::uintmax_t size = 0;
  const int fd = OpenInputFile(path, max_bytes, what, &size);
  std::string text;
  text.resize(static_cast<std::size_t>(size));
  std::size_t have = 0;
  for (;;) {
    if (have == text.size()) {
      if (text.size() > max_bytes) break;  // grown past the limit: refused below
      text.resize(text.size() + 4096);     // a file still growing: read on, up to the limit + 1
    }
    const ssize_t n = ::read(fd, text.data() + have, text.size() - have);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw ConfigError(path, "", std::string("cannot read the file: ") + std::strerror(err));
    }
    if (n == 0) break;
    have += static_cast<std::size_t>(n);
  }
  ::close(fd);
  if (have > max_bytes) {
    throw ConfigError(path, "",
                      "the file grew past the " + std::to_string(max_bytes) +
                          " bytes it may have while it was read");
  }
  text.resize(have);
  return text;
}

std::optional<std::uint64_t> FreeBytes(const std::string& path) {
  struct statvfs s {};
  if (::statvfs(path.c_str(), &s) != 0) return std::nullopt;
  return static_cast<std::uint64_t>(s.f_bavail) * static_cast<std::uint64_t>(s.f_frsize);
}

void RemoveIfExists(const std::string& path) {
  if (::unlink(path.c_str()) != 0 && errno != ENOENT) throw IoError(path, "remove", errno);
}

}  // namespace ecovil::core
