#include "hil/run/partition.hpp"

#include <cctype>

namespace hil::dds {

std::string partition_problem(const std::string& name) {
  if (name.empty()) return "a partition name (1 to 64 of letters, digits, '_', '-', '.'), found an empty one";
  if (name.size() > 64) return "at most 64 characters, found " + std::to_string(name.size());
  for (const char c : name) {
    if (c == '*' || c == '?' || c == '[' || c == ']')
      return "a partition name without wildcards ('*', '?', '[...]' match other benches' partitions), found '" + name + "'";
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.')
      return "letters, digits, '_', '-' and '.' only, found '" + name + "'";
  }
  return "";
}

}  // namespace hil::dds
