#pragma once
// Bad configuration is an exception thrown at load time (STYLE.md), naming the file, the key and
// the problem.

#include <stdexcept>
#include <string>

namespace ecovil::core {

class ConfigError : public std::runtime_error {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& problem)
      : std::runtime_error(file + ": " + (key.empty() ? std::string() : key + ": ") + problem),
        file_(file), key_(key), problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, problem_;
};

}  // namespace ecovil::core
