#include "core/strict_yaml.h"

#include <yaml-cpp/eventhandler.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include "core/file_io.h"

namespace ecovil::core {

namespace {

// Counts the documents of a stream, stopping at two. Not YAML::LoadAll: yaml-cpp 0.7 never leaves
// some malformed input (a lone ",") and LoadAll then loops for ever appending empty documents
// (found by tests/fuzz/fuzz_scenario).
int CountDocuments(const std::string& text) {
  struct Ignore : YAML::EventHandler {
    void OnDocumentStart(const YAML::Mark&) override {}
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  } ignore;
  std::istringstream in(text);
  YAML::Parser parser(in);
  int n = 0;
  while (n < 2 && parser.HandleNextDocument(ignore)) ++n;
  return n;
}

}  // namespace

YAML::Node LoadYamlFile(const std::string& path) {
  // A missing file, a symbolic link loop, a FIFO or device, an oversized file: core/file_io.h.
  const std::string text = ReadInputFile(path, kMaxYamlFileBytes, "");
  YAML::Node root;
  int documents = 0;
  try {
    root = YAML::Load(text);
    if (root.IsMap()) documents = CountDocuments(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(path, "", std::string("not valid YAML: ") + e.what());
  }
  if (!root.IsMap()) throw ConfigError(path, "", "expected a YAML mapping at the top level");
  if (documents > 1) throw ConfigError(path, "", "holds more than one YAML document; expected exactly one");
  return root;
}

StrictMap::StrictMap(const YAML::Node& node, std::string file, std::string path)
    : node_(node), file_(std::move(file)), path_(std::move(path)) {
  if (!node_.IsMap()) throw ConfigError(file_, path_, "expected a mapping");
  // yaml-cpp keeps duplicate keys and answers lookups with the first: a strict loader rejects them.
  std::set<std::string> seen;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) {
      throw ConfigError(file_, path_, "a key must be a plain scalar (got a " +
                                          std::string(kv.first.IsSequence() ? "sequence" : "mapping") + ")");
    }
    const std::string& key = kv.first.Scalar();
    if (!seen.insert(key).second) Fail(key, "duplicate key");
  }
}

void StrictMap::Fail(const std::string& key, const std::string& problem) const {
  throw ConfigError(file_, KeyPath(key), problem);
}

YAML::Node StrictMap::Take(const std::string& key, bool required) {
  used_.insert(key);
  YAML::Node n = node_[key];
  if (!n.IsDefined()) {
    if (required) Fail(key, "missing required key");
    return YAML::Node(YAML::NodeType::Undefined);
  }
  // `key: ~` (or `key:` with nothing) is not a way to ask for the default: omit the key instead.
  if (n.IsNull()) Fail(key, "has no value (null); give a value, or omit an optional key for its default");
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

std::map<std::string, std::string> StrictMap::AllStrings() {
  std::map<std::string, std::string> out;
  for (const auto& kv : node_) {
    if (!kv.first.IsScalar()) throw ConfigError(file_, path_, "keys must be scalars");
    const std::string key = kv.first.Scalar();
    out[key] = Required<std::string>(key);
  }
  return out;
}

void StrictMap::Finish() const {
  for (const auto& kv : node_) {
    const std::string& key = kv.first.Scalar();
    if (!used_.count(key)) Fail(key, "unknown key");
  }
}

}  // namespace ecovil::core
