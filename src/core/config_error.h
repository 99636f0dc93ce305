#pragma once
// Bad configuration is an exception thrown at load time, naming the file (or the options
// struct), the key and the problem. The one exception for configuration: IsValid of an options
// struct is turned into it by core::RequireValid (core/check.h). An invalid_argument: the caller
// passed it.

#include <stdexcept>
#include <string>

namespace ecovil::core {

class ConfigError : public std::invalid_argument {
 public:
  ConfigError(const std::string& file, const std::string& key, const std::string& problem)
      : std::invalid_argument(file + ": " + (key.empty() ? std::string() : key + ": ") + problem),
        file_(file),
        key_(key),
        problem_(problem) {}
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }
  const std::string& problem() const { return problem_; }

 private:
  std::string file_, key_, problem_;
};

}  // namespace ecovil::core
