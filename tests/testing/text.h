#pragma once
// Reading the files a test's subject wrote.

#include <fstream>
#include <sstream>
#include <string>

namespace ecovil::testing {

// The whole file, byte for byte; empty when it cannot be read.
inline std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// SUMO's and netconvert's XML outputs open with a comment holding the date and the options (with
// paths): the document from the end of that comment on ("-->..."), or all of it without one.
inline std::string WithoutXmlHeader(const std::string& xml) {
  const auto end = xml.find("-->");
  return end == std::string::npos ? xml : xml.substr(end);
}

}  // namespace ecovil::testing
