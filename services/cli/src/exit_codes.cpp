#include "hil/cli/exit_codes.hpp"

#include <cstdio>

namespace hil::cli {

std::string exit_code_table(TableStyle style) {
  std::string s = style == TableStyle::kText ? "exit codes:\n" : "| code | meaning |\n|---|---|\n";
  for (const auto& e : kExitCodes) {
    char line[160];
    if (style == TableStyle::kText) std::snprintf(line, sizeof line, "  %3d  %s\n", e.code, e.meaning);
    else std::snprintf(line, sizeof line, "| %d | %s |\n", e.code, e.meaning);
    s += line;
  }
  return s;
}

}  // namespace hil::cli
