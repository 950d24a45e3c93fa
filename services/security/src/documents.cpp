// The governance and permissions documents, element for element in the order of the
// OMG DDS-Security 1.1 schemas (Fast DDS 2.9's parser rejects another order).
#include <sstream>

#include "crypto.hpp"

namespace hil::security::detail {

namespace {

const char* kind(Protection p) {
  switch (p) {
    case Protection::kNone: return "NONE";
    case Protection::kSign: return "SIGN";
    case Protection::kEncrypt: return "ENCRYPT";
  }
  return "NONE";
}

const char* boolean(bool b) { return b ? "true" : "false"; }

std::string domains(int min, int max) {
  std::ostringstream s;
  s << "<domains><id_range><min>" << min << "</min><max>" << max << "</max></id_range></domains>";
  return s.str();
}

void topics(std::ostringstream& s, const char* element, const std::vector<std::string>& names) {
  if (names.empty()) return;  // an empty <topics> is not valid; no element grants nothing
  s << "        <" << element << "><topics>";
  for (const auto& t : names) s << "<topic>" << xml_escape(t) << "</topic>";
  // Without a partition list a grant covers only the empty partition; each run has its own.
  s << "</topics><partitions><partition>*</partition></partitions></" << element << ">\n";
}

}  // namespace

std::string governance_xml(const InitOptions& o) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n"
       "    <domain_rule>\n"
    << "      " << domains(o.domain_min, o.domain_max) << "\n"
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
    << "      <discovery_protection_kind>" << kind(o.discovery) << "</discovery_protection_kind>\n"
    << "      <liveliness_protection_kind>" << kind(o.liveliness) << "</liveliness_protection_kind>\n"
    << "      <rtps_protection_kind>" << kind(o.rtps) << "</rtps_protection_kind>\n"
    << "      <topic_access_rules>\n";
  for (const auto& r : o.rules) {
    s << "        <topic_rule>\n"
      << "          <topic_expression>" << xml_escape(r.topic) << "</topic_expression>\n"
      << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
      << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
      << "          <enable_read_access_control>" << boolean(r.read_access_control)
      << "</enable_read_access_control>\n"
      << "          <enable_write_access_control>" << boolean(r.write_access_control)
      << "</enable_write_access_control>\n"
      << "          <metadata_protection_kind>" << kind(r.metadata) << "</metadata_protection_kind>\n"
      << "          <data_protection_kind>" << kind(r.data) << "</data_protection_kind>\n"
      << "        </topic_rule>\n";
  }
  s << "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return s.str();
}

std::string permissions_xml(const std::string& grant_name, const std::string& subject,
                            const std::string& not_before, const std::string& not_after,
                            int domain_min, int domain_max, const Grant& grant) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
       "omg_shared_ca_permissions.xsd\">\n"
       "  <permissions>\n"
    << "    <grant name=\"" << xml_escape(grant_name) << "\">\n"
    << "      <subject_name>" << xml_escape(subject) << "</subject_name>\n"
    << "      <validity><not_before>" << not_before << "</not_before><not_after>" << not_after
    << "</not_after></validity>\n"
    << "      <allow_rule>\n"
    << "        " << domains(domain_min, domain_max) << "\n";
  topics(s, "publish", grant.publish);
  topics(s, "subscribe", grant.subscribe);
  s << "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return s.str();
}

}  // namespace hil::security::detail
