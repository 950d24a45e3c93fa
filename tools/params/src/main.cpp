// hil-params: the scenario key tables, generated from the parameter declarations.
//   hil-params --markdown          print every table block (the README's, markers included)
//   hil-params --check README.md   exit 1 if the README's blocks differ from the declarations
//   hil-params --update README.md  rewrite the README's blocks in place
#include "hil/params/catalog.hpp"

#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

namespace {

int usage(int code) {
  (code ? std::cerr : std::cout)
      << "usage: hil-params --markdown | --check README.md | --update README.md\n"
         "  --markdown       print the key tables of every declared section (with their markers)\n"
         "  --check FILE     exit 1 if FILE's <!-- keys:SECTION --> blocks differ from the declarations\n"
         "  --update FILE    regenerate those blocks in FILE\n";
  return code;
}

bool read(const std::string& file, std::string& text) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  text = s.str();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.size() == 1 && (args[0] == "-h" || args[0] == "--help")) return usage(0);
  if (args.size() == 1 && args[0] == "--markdown") {
    for (const auto& s : hil::params::table_sections()) std::cout << hil::params::readme_block(s) << "\n\n";
    return 0;
  }
  if (args.size() != 2 || (args[0] != "--check" && args[0] != "--update")) return usage(2);
  const std::string& file = args[1];
  std::string text;
  if (!read(file, text)) {
    std::cerr << "hil-params: cannot read " << file << "\n";
    return 1;
  }
  std::vector<std::string> problems;
  const std::string fresh = hil::params::update_readme(text, problems);
  for (const auto& p : problems) std::cerr << "hil-params: " << file << ": " << p << "\n";
  if (!problems.empty()) return 1;
  if (args[0] == "--update") {
    if (fresh != text) {
      std::ofstream out(file, std::ios::binary);
      out << fresh;
      if (!out) {
        std::cerr << "hil-params: cannot write " << file << "\n";
        return 1;
      }
    }
    return 0;
  }
  if (fresh == text) return 0;
  for (const auto& s : hil::params::table_sections()) {
    const std::string block = hil::params::readme_block(s);
    if (text.find(block) == std::string::npos)
      std::cerr << "hil-params: " << file << ": the keys:" << s << " table differs from the declarations\n";
  }
  std::cerr << "regenerate the tables with: build/bin/hil-params --update " << file << "\n";
  return 1;
}
