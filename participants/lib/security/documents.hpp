// DDS-Security documents of a VLRR keystore, from the topic registry (no OpenSSL, no DDS):
// the governance document every participant shares and the permissions document of each
// enclave. Least privilege: an enclave may publish exactly what the registry says its
// participant writes and subscribe exactly what it reads, plus the ROS 2 graph topic
// ros_discovery_info (both ways, for everyone).
//
// Enclaves are SROS2 enclave paths ("/vlrr/nmpc"); the last path component names the
// stack participant whose registry role it gets, so "/lab2/nmpc" is an NMPC too.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace vlrr::security {

// One enclave the stack knows: its name (last path component), the registry participant
// whose rows grant its permissions, and what it is for.
struct EnclaveKind {
  std::string name;  // "autopilot"
  std::string role;  // "nmpc": the registry's controller rows
  std::string what;
};
// simulator, mocap_ingest, nmpc, autopilot, perception, safety_monitor, operator (the
// mission launcher), viz, tools (vlrr topic/bag: subscribe to everything, publish only the
// mission request).
const std::vector<EnclaveKind>& stack_enclaves();
// The stack enclave named `name` (last component of an enclave path); empty if unknown.
std::optional<EnclaveKind> find_enclave_kind(const std::string& name);

// "/vlrr/nmpc" for "nmpc" or "/vlrr/nmpc"; throws std::invalid_argument for a path with
// empty components, "." or "..", or characters other than [A-Za-z0-9_/].
std::string enclave_path(const std::string& name_or_path);
// "nmpc" for "/vlrr/nmpc".
std::string enclave_name(const std::string& path);

// DDS topic names (or fnmatch expressions, e.g. "rt/vlrr/mocap/*/pose") an enclave kind
// may publish and subscribe.
struct Grants {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
};
Grants grants_for(const EnclaveKind& kind);

// The DDS topic of the ROS 2 graph (rmw_dds_common), allowed for everyone.
inline const char* kRosDiscoveryInfo = "ros_discovery_info";

// Domains covered by governance and permissions (every DDS domain ROS 2 allows).
constexpr int kMinDomain = 0;
constexpr int kMaxDomain = 232;

// Governance (OMG DDS-Security 1.1, omg_shared_ca_governance.xsd): unauthenticated
// participants refused, join access control on, discovery, liveliness and RTPS messages
// encrypted, every topic with read and write access control and encrypted data and
// metadata.
std::string governance_xml();
// Permissions of `enclave` (a path): one grant for subject "CN=<enclave>" valid over
// [not_before, not_after] (ISO "YYYY-MM-DDTHH:MM:SS", UTC), default DENY.
std::string permissions_xml(const std::string& enclave, const Grants& grants, const std::string& not_before,
                            const std::string& not_after);

}  // namespace vlrr::security
