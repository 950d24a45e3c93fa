// Every declared scenario section in one list: what hil-params renders into the
// README's key tables and what the generated key tests walk.
#pragma once

#include "hil/config/params.hpp"

#include <functional>
#include <string>
#include <vector>

namespace hil::params {

/// One params struct with its declarations: the sections it documents, its rows with
/// the defaults, and its loader (rows of what a file gave).
struct DeclarationSet {
  std::string name;                   ///< "plant"
  std::vector<std::string> sections;  ///< top-level sections whose keys it declares
  std::function<std::vector<config::Row>()> defaults;
  /// Loads the set from a whole scenario (with its own loader) and describes the result.
  std::function<std::vector<config::Row>(const config::Node& root)> load;
};

/// run, dds, cluster, plant (spacecraft, initial, plant), controller, expect, gateway
/// (gateway and one table per backend of the build: gateway.sim, gateway.modbus).
const std::vector<DeclarationSet>& declaration_sets();

/// The generated sections of the README, in order.
std::vector<std::string> table_sections();

/// "<!-- keys:S -->\n" + the markdown table of section S + "<!-- /keys:S -->".
std::string readme_block(const std::string& section);

/// `text` with every keys block regenerated. Problems (a marker missing, unpaired or
/// out of order) are appended to `problems`; then `text` comes back unchanged.
std::string update_readme(const std::string& text, std::vector<std::string>& problems);

}  // namespace hil::params
