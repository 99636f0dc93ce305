// ecovil_scenario_doc: the key tables of docs/scenario-format.md, generated from the scenario's
// field list (core::DescribeScenarioFields, src/core/scenario.cpp). Each table sits between
//   <!-- scenario-fields: SECTION -->   and   <!-- /scenario-fields -->
// (SECTION "top" for the top level). Type, unit, default and rule come from the field list; the
// "meaning" column is prose kept from the document (a key without one is an error).
//   ecovil_scenario_doc                      print the tables
//   ecovil_scenario_doc --check FILE.md      exit 1 naming every table that differs
//   ecovil_scenario_doc --fix FILE.md        rewrite the tables in place (meanings kept)

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/scenario.h"

namespace {

using ecovil::core::FieldDoc;

constexpr const char* kBegin = "<!-- scenario-fields: ";
constexpr const char* kEnd = "<!-- /scenario-fields -->";

std::string Unit(const std::string& key) {
  const auto ends = [&](const char* s) {
    const std::string x(s);
    return key.size() > x.size() && key.compare(key.size() - x.size(), x.size(), x) == 0;
  };
  if (ends("_mps2")) return "m/s²";
  if (ends("_mps")) return "m/s";
  if (ends("_ms")) return "ms";
  if (ends("_deg")) return "deg";
  if (ends("_m")) return "m";
  if (ends("_s")) return "s";
  return "—";
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The cells of a table row "| a | b \| c | d |" (an escaped \| stays in its cell).
std::vector<std::string> Cells(const std::string& line) {
  std::vector<std::string> cells;
  std::string cur;
  const std::string t = Trim(line);
  for (std::size_t i = 1; i < t.size(); ++i) {
    if (t[i] == '\\' && i + 1 < t.size() && t[i + 1] == '|') {
      cur += "\\|";
      ++i;
    } else if (t[i] == '|') {
      cells.push_back(Trim(cur));
      cur.clear();
    } else {
      cur += t[i];
    }
  }
  return cells;
}

std::string Table(const std::vector<FieldDoc>& fields, const std::string& section,
                  const std::map<std::string, std::string>& meanings) {
  std::string out =
      "| key | type | unit | default | range / rule | meaning |\n|---|---|---|---|---|---|\n";
  for (const FieldDoc& f : fields) {
    if (f.section != (section == "top" ? "" : section)) continue;
    const auto m = meanings.find(f.key);
    out += "| `" + f.key + "` | " + f.type + " | " + Unit(f.key) + " | " +
           (f.default_text.empty() ? "\"\"" : f.default_text) + " | " +
           (f.rule.empty() ? "—" : f.rule) + " | " + (m == meanings.end() ? "" : m->second) +
           " |\n";
  }
  return out;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

struct Block {
  std::string section;
  std::size_t begin = 0, end = 0;  // line indices of the markers
};

int Run(int argc, char** argv) {
  const std::vector<FieldDoc> fields = ecovil::core::DescribeScenarioFields();
  std::vector<std::string> sections = {"top"};
  for (const FieldDoc& f : fields) {
    const std::string s = f.section.empty() ? "top" : f.section;
    if (std::find(sections.begin(), sections.end(), s) == sections.end()) sections.push_back(s);
  }
  if (argc == 1) {
    for (const auto& s : sections)
      std::printf("%s%s -->\n%s%s\n\n", kBegin, s.c_str(), Table(fields, s, {}).c_str(), kEnd);
    return 0;
  }
  const std::string mode = argv[1];
  if (argc != 3 || (mode != "--check" && mode != "--fix")) {
    std::fprintf(stderr, "usage: ecovil_scenario_doc [--check|--fix FILE.md]\n");
    return 2;
  }
  const std::string path = argv[2];
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "%s: cannot read\n", path.c_str());
    return 2;
  }
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);

  std::vector<Block> blocks;
  std::vector<std::string> problems;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind(kBegin, 0) != 0) continue;
    Block b;
    b.begin = i;
    b.section = Trim(lines[i].substr(std::string(kBegin).size()));
    if (b.section.size() >= 3 && b.section.compare(b.section.size() - 3, 3, "-->") == 0) {
      b.section = Trim(b.section.substr(0, b.section.size() - 3));
    }
    std::size_t j = i + 1;
    while (j < lines.size() && lines[j] != kEnd && lines[j].rfind(kBegin, 0) != 0) ++j;
    if (j == lines.size() || lines[j] != kEnd) {
      std::fprintf(stderr, "%s:%zu: scenario-fields: %s: no closing %s\n", path.c_str(), i + 1,
                   b.section.c_str(), kEnd);
      return 1;
    }
    b.end = j;
    if (std::find(sections.begin(), sections.end(), b.section) == sections.end()) {
      problems.push_back(std::to_string(i + 1) + ": scenario-fields: '" + b.section +
                         "' is not a section of the field list");
    }
    blocks.push_back(b);
    i = j;
  }
  for (const auto& s : sections) {
    if (std::none_of(blocks.begin(), blocks.end(),
                     [&](const Block& b) { return b.section == s; })) {
      problems.push_back("0: scenario-fields: no table for section '" + s + "' (add " + kBegin + s +
                         " --> ... " + kEnd + ")");
    }
  }

  std::vector<std::string> out_lines;
  std::size_t next = 0;
  for (const Block& b : blocks) {
    std::map<std::string, std::string> meanings;
    std::string current;
    for (std::size_t k = b.begin + 1; k < b.end; ++k) {
      current += lines[k] + "\n";
      const auto cells = Cells(lines[k]);
      if (cells.size() < 2 || cells[0] == "key" || cells[0].rfind("---", 0) == 0) continue;
      std::string key = cells[0];
      if (key.size() > 2 && key.front() == '`' && key.back() == '`')
        key = key.substr(1, key.size() - 2);
      meanings[key] = cells.back();
    }
    const std::string table = Table(fields, b.section, meanings);
    if (table != current) {
      problems.push_back(
          std::to_string(b.begin + 1) + ": scenario-fields: " + b.section +
          ": the table differs from the field list (src/core/scenario.cpp); regenerate it with "
          "ecovil_scenario_doc --fix " +
          path);
      const std::vector<std::string> want = Lines(table), have = Lines(current);
      int shown = 0;
      for (std::size_t k = 0; k < std::max(want.size(), have.size()) && shown < 3; ++k) {
        const std::string w = k < want.size() ? want[k] : "", h = k < have.size() ? have[k] : "";
        if (w != h) {
          problems.push_back("  field list: " + w);
          problems.push_back("  document:   " + h);
          ++shown;
        }
      }
    }
    for (const FieldDoc& f : fields) {
      if (f.section != (b.section == "top" ? "" : b.section)) continue;
      const auto m = meanings.find(f.key);
      if (m == meanings.end() || m->second.empty()) {
        problems.push_back(std::to_string(b.begin + 1) + ": " +
                           (b.section == "top" ? "" : b.section + ".") + f.key +
                           ": no meaning in the table (write one in its last column)");
      }
    }
    for (std::size_t k = next; k <= b.begin; ++k) out_lines.push_back(lines[k]);
    std::istringstream t(table);
    for (std::string l; std::getline(t, l);) out_lines.push_back(l);
    next = b.end;
  }
  for (std::size_t k = next; k < lines.size(); ++k) out_lines.push_back(lines[k]);

  if (mode == "--fix") {
    std::ofstream o(path, std::ios::trunc);
    for (const auto& l : out_lines) o << l << "\n";
    o.close();
    if (!o) {
      std::fprintf(stderr, "%s: cannot write\n", path.c_str());
      return 1;
    }
    // Only what --fix cannot supply is left: a key without its meaning, a section without a table.
    std::vector<std::string> left;
    for (const auto& p : problems) {
      if (p.find("differs from the field list") == std::string::npos && p.rfind("  ", 0) != 0)
        left.push_back(p);
    }
    problems = left;
  }
  for (const auto& p : problems) std::fprintf(stderr, "%s:%s\n", path.c_str(), p.c_str());
  return problems.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) { return Run(argc, argv); }
