// DDS-Security for one participant: which keystore and enclave it uses, and the Fast DDS
// properties that turn on the builtin plugins (PKI-DH, Access-Permissions, AES-GCM-GMAC)
// with the enclave's files. The keystore itself is made by participants/lib/security/.
//
// Keystore: QosOptions::keystore, else $ROS_SECURITY_KEYSTORE when $ROS_SECURITY_ENABLE is
// "true"; neither: security off. Enclave: QosOptions::enclave, else
// $ROS_SECURITY_ENCLAVE_OVERRIDE, else /vlrr/tools for the CLI's own participants (names
// starting "vlrr_"), else /vlrr/<node name>. A bare name "nmpc" means /vlrr/nmpc.
#pragma once

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "participants/lib/dds/dds.hpp"

namespace vlrr::dds {

struct SecurityConfig {
  std::string keystore;     // as given
  std::string enclave;      // "/vlrr/nmpc"
  std::string enclave_dir;  // absolute: <keystore>/enclaves/vlrr/nmpc
};

// The keystore and enclave of `node_name`; empty when security is off. Throws ConfigError
// for $ROS_SECURITY_ENABLE=true without a keystore or a malformed enclave name.
std::optional<SecurityConfig> security_config(const QosOptions& options, const std::string& node_name);

// The participant properties (name, value) that use the files of `enclave_dir`.
std::vector<std::pair<std::string, std::string>> security_properties(const std::string& enclave_dir);

// When security is on: checks the enclave (ConfigError naming the bad file) and replaces
// every dds.sec.* property of `qos` with those of the enclave. When off: ConfigError if
// the profile itself turns security on (qos/secure.xml without a keystore).
void apply_security(const QosOptions& options, const std::string& node_name, fdds::DomainParticipantQos& qos);

}  // namespace vlrr::dds
