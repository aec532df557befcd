#include "participants/lib/security/documents.hpp"

#include <algorithm>
#include <cctype>
#include <sstream>
#include <stdexcept>

#include "participants/lib/base/topics.hpp"

namespace vlrr::security {

namespace {

// The registry rows of a participant role; mocap poses of any body as one expression.
std::vector<topics::TopicSpec> registry_rows() { return topics::all("*"); }

void add_unique(std::vector<std::string>& v, const std::string& s) {
  if (std::find(v.begin(), v.end(), s) == v.end()) v.push_back(s);
}

void topic_list(std::ostringstream& o, const char* tag, const std::vector<std::string>& names) {
  if (names.empty()) return;
  o << "        <" << tag << ">\n          <topics>\n";
  for (const auto& n : names) o << "            <topic>" << n << "</topic>\n";
  o << "          </topics>\n        </" << tag << ">\n";
}

std::string domains_xml(const char* indent) {
  std::ostringstream o;
  o << indent << "<domains><id_range><min>" << kMinDomain << "</min><max>" << kMaxDomain
    << "</max></id_range></domains>\n";
  return o.str();
}

}  // namespace

const std::vector<EnclaveKind>& stack_enclaves() {
  static const std::vector<EnclaveKind> kinds = {
      {"simulator", "simulator", "vlrr-simulator: reads approved commands, writes ground truth"},
      {"mocap_ingest", "mocap_ingest", "vlrr-mocap-ingest: writes odometry and poses"},
      {"nmpc", "nmpc", "vlrr-nmpc: the controller, the only writer of proposed commands"},
      {"autopilot", "nmpc", "vlrr-autopilot: the baseline controller, same rights as the NMPC"},
      {"perception", "perception", "vlrr-perception: reads the mission request, writes the plan"},
      {"safety_monitor", "safety_monitor", "vlrr-safety-monitor: the only writer of approved commands"},
      {"operator", "operator", "vlrr mission run: writes the mission request, reads status"},
      {"viz", "viz", "vlrr-viz: writes tf and the rviz trail"},
      {"tools", "tools", "vlrr topic / bag: reads every topic, writes only the mission request"},
  };
  return kinds;
}

std::optional<EnclaveKind> find_enclave_kind(const std::string& name) {
  for (const auto& k : stack_enclaves())
    if (k.name == name) return k;
  return std::nullopt;
}

std::string enclave_path(const std::string& name_or_path) {
  if (name_or_path.empty()) throw std::invalid_argument("empty enclave name");
  const std::string path = name_or_path[0] == '/' ? name_or_path : "/vlrr/" + name_or_path;
  for (const char c : path)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/'))
      throw std::invalid_argument("enclave '" + name_or_path + "': only letters, digits, '_' and '/' are allowed");
  std::size_t start = 1;
  while (start <= path.size()) {
    const std::size_t end = std::min(path.find('/', start), path.size());
    if (end == start)
      throw std::invalid_argument("enclave '" + name_or_path + "': empty path component");
    start = end + 1;
  }
  return path;
}

std::string enclave_name(const std::string& path) { return path.substr(path.rfind('/') + 1); }

Grants grants_for(const EnclaveKind& kind) {
  Grants g;
  if (kind.role == "tools") {
    add_unique(g.publish, topics::dds_topic_name(topics::mission_request().ros_name));
    add_unique(g.subscribe, "*");
  } else {
    for (const auto& t : registry_rows()) {
      const std::string dds = topics::dds_topic_name(t.ros_name);
      if (t.writer == kind.role) add_unique(g.publish, dds);
      if (std::find(t.readers.begin(), t.readers.end(), kind.role) != t.readers.end()) add_unique(g.subscribe, dds);
    }
  }
  add_unique(g.publish, kRosDiscoveryInfo);
  add_unique(g.subscribe, kRosDiscoveryInfo);
  return g;
}

std::string governance_xml() {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd\">\n"
       "  <domain_access_rules>\n"
       "    <domain_rule>\n"
    << domains_xml("      ")
    << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
       "      <enable_join_access_control>true</enable_join_access_control>\n"
       "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
       "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
       "      <rtps_protection_kind>ENCRYPT</rtps_protection_kind>\n"
       "      <topic_access_rules>\n"
       "        <topic_rule>\n"
       "          <topic_expression>*</topic_expression>\n"
       "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       "          <enable_read_access_control>true</enable_read_access_control>\n"
       "          <enable_write_access_control>true</enable_write_access_control>\n"
       "          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>\n"
       "          <data_protection_kind>ENCRYPT</data_protection_kind>\n"
       "        </topic_rule>\n"
       "      </topic_access_rules>\n"
       "    </domain_rule>\n"
       "  </domain_access_rules>\n"
       "</dds>\n";
  return o.str();
}

std::string permissions_xml(const std::string& enclave, const Grants& grants, const std::string& not_before,
                            const std::string& not_after) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
       "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
       "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd\">\n"
       "  <permissions>\n"
    << "    <grant name=\"" << enclave << "\">\n"
    << "      <subject_name>CN=" << enclave << "</subject_name>\n"
    << "      <validity>\n        <not_before>" << not_before << "</not_before>\n        <not_after>" << not_after
    << "</not_after>\n      </validity>\n"
    << "      <allow_rule>\n"
    << domains_xml("        ");
  topic_list(o, "publish", grants.publish);
  topic_list(o, "subscribe", grants.subscribe);
  o << "      </allow_rule>\n"
       "      <default>DENY</default>\n"
       "    </grant>\n"
       "  </permissions>\n"
       "</dds>\n";
  return o.str();
}

}  // namespace vlrr::security
