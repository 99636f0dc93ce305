#include "core/strict_yaml.h"

#include <fstream>

namespace ecovil::core {

YAML::Node LoadYamlFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path, "", "cannot open file");
  YAML::Node root;
  try {
    root = YAML::Load(in);
  } catch (const YAML::ParserException& e) {
    throw ConfigError(path, "", std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw ConfigError(path, "", "expected a YAML mapping at the top level");
  return root;
}

StrictMap::StrictMap(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) throw ConfigError(file_, path_, "expected a mapping");
}

void StrictMap::Fail(const std::string& key, const std::string& problem) const {
  throw ConfigError(file_, KeyPath(key), problem);
}

YAML::Node StrictMap::Take(const std::string& key, bool required) {
  used_.insert(key);
  YAML::Node n = node_[key];
  if (!n.IsDefined() || n.IsNull()) {
    if (required) Fail(key, "missing required key");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  return n;
}

StrictMap StrictMap::Map(const std::string& key) {
  const YAML::Node n = Take(key, true);
  if (!n.IsMap()) Fail(key, "expected a mapping");
  return StrictMap(n, file_, KeyPath(key));
}

std::vector<StrictMap> StrictMap::MapList(const std::string& key) {
  const YAML::Node n = Take(key, true);
  if (!n.IsSequence()) Fail(key, "expected a sequence of mappings");
  std::vector<StrictMap> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string k = KeyPath(key) + "[" + std::to_string(i) + "]";
    if (!n[i].IsMap()) throw ConfigError(file_, k, "expected a mapping");
    out.emplace_back(n[i], file_, k);
  }
  return out;
}

void StrictMap::Finish() const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.as<std::string>();
    if (!used_.count(key)) Fail(key, "unknown key");
  }
}

}  // namespace ecovil::core
