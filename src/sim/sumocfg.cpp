#include "sim/sumocfg.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>

#include "sim/network.h"

namespace ecovil::sim {

std::string SumoConfigXml(const std::vector<std::string>& args, const std::string& run_dir) {
  namespace fs = std::filesystem;
  static const std::map<std::string, std::string> kShort = {{"-n", "net-file"}, {"-r", "route-files"}};
  // Inputs point at the run's files; outputs get a replay_ prefix beside them.
  static const std::set<std::string> kInputs = {"net-file", "route-files", "additional-files"};
  static const std::set<std::string> kOutputs = {"log", "fcd-output", "tripinfo-output"};
  const fs::path base = fs::absolute(run_dir);
  std::string body;
  for (std::size_t i = 1; i < args.size(); i += 2) {
    std::string key = args[i];
    if (i + 1 >= args.size()) throw std::invalid_argument("SUMO option '" + key + "' has no value");
    std::string value = args[i + 1];
    if (auto it = kShort.find(key); it != kShort.end()) {
      key = it->second;
    } else if (key.rfind("--", 0) == 0) {
      key = key.substr(2);
    } else {
      throw std::invalid_argument("not a SUMO option: '" + key + "'");
    }
    if (kOutputs.count(key)) {
      fs::path rel = fs::absolute(value).lexically_normal().lexically_relative(base);
      rel = rel.parent_path() / ("replay_" + rel.filename().string());
      value = rel.generic_string();
    } else if (kInputs.count(key)) {
      // File lists (an imported network's demand and additional files): each path on its own.
      std::string list;
      std::size_t from = 0;
      while (from <= value.size()) {
        const std::size_t comma = std::min(value.find(',', from), value.size());
        const fs::path rel = fs::absolute(value.substr(from, comma - from))
                                 .lexically_normal()
                                 .lexically_relative(base);
        list += (list.empty() ? "" : ",") + rel.generic_string();
        from = comma + 1;
      }
      value = list;
    }
    body += "  <" + key + " value=\"" + XmlEscape(value) + "\"/>\n";
  }
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<!-- Reopens this run in plain SUMO: sumo -c run.sumocfg (or sumo-gui -c run.sumocfg), from any\n"
         "     directory. Outputs go to replay_*. Human drivers are SUMO's own, so an all-human run is\n"
         "     reproduced exactly; automated vehicles (AV/CAV, commanded by ecovil each step) drive here\n"
         "     under SUMO's default model instead. -->\n"
         "<configuration>\n" +
         body + "</configuration>\n";
}

}  // namespace ecovil::sim
