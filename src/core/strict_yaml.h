#pragma once
// Strict YAML reading: every key of a mapping must be consumed (unknown keys are an error), every
// required key present, every value of the stated type; errors name the file and the dotted key.

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "core/config_error.h"

namespace ecovil::core {

// Parses a file holding exactly one YAML document whose root is a mapping. A missing file, a
// directory, a file over kMaxYamlFileBytes, a YAML syntax error or a second document is a
// ConfigError naming the file.
inline constexpr std::uintmax_t kMaxYamlFileBytes = 1 << 20;
YAML::Node LoadYamlFile(const std::string& path);

// Mappings are read through StrictMap, which rejects duplicate keys, non-scalar keys, null values
// (`key: ~`), unknown keys and values of the wrong type.

class StrictMap {
 public:
  // `path` is the dotted key of this mapping ("" for the document root).
  StrictMap(const YAML::Node& node, std::string file, std::string path);

  template <typename T>
  T Required(const std::string& key) {
    const YAML::Node n = Take(key, true);
    return Convert<T>(n, key);
  }
  template <typename T>
  T Optional(const std::string& key, T fallback) {
    const YAML::Node n = Take(key, false);
    if (!n) return fallback;
    return Convert<T>(n, key);
  }
  bool Has(const std::string& key) const { return node_[key].IsDefined(); }
  StrictMap Map(const std::string& key);                    // required nested mapping
  std::vector<StrictMap> MapList(const std::string& key);   // required sequence of mappings
  template <typename T>
  std::vector<T> List(const std::string& key, bool required) {
    const YAML::Node n = Take(key, required);
    std::vector<T> out;
    if (!n) return out;
    if (!n.IsSequence()) Fail(key, "expected a sequence");
    for (std::size_t i = 0; i < n.size(); ++i) out.push_back(Convert<T>(n[i], key + "[" + std::to_string(i) + "]"));
    return out;
  }

  // Every key of an open mapping (ids chosen by the user) with its string value.
  std::map<std::string, std::string> AllStrings();
  // Throws for any key present in the mapping but never read.
  void Finish() const;

  [[noreturn]] void Fail(const std::string& key, const std::string& problem) const;
  std::string KeyPath(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const std::string& file() const { return file_; }

 private:
  YAML::Node Take(const std::string& key, bool required);
  template <typename T>
  T Convert(const YAML::Node& n, const std::string& key) const {
    if (!n.IsScalar()) Fail(key, "expected a scalar value");
    try {
      return n.as<T>();
    } catch (const YAML::Exception&) {
      Fail(key, "cannot read '" + n.Scalar() + "' as " + TypeName<T>());
    }
  }
  template <typename T>
  static const char* TypeName() {
    if constexpr (std::is_same_v<T, bool>) return "a boolean";
    else if constexpr (std::is_integral_v<T>) return "an integer";
    else if constexpr (std::is_floating_point_v<T>) return "a number";
    else return "a string";
  }

  YAML::Node node_;
  std::string file_;
  std::string path_;
  std::set<std::string> used_;
};

}  // namespace ecovil::core
