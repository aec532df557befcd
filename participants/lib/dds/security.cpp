#include "participants/lib/dds/security.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <stdexcept>

#include "participants/lib/base/config.hpp"
#include "participants/lib/security/documents.hpp"
#include "participants/lib/security/keystore.hpp"

namespace vlrr::dds {

namespace {

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

bool is_security_property(const std::string& name) { return name.rfind("dds.sec.", 0) == 0; }

}  // namespace

std::optional<SecurityConfig> security_config(const QosOptions& options, const std::string& node_name) {
  SecurityConfig c;
  c.keystore = options.keystore;
  if (c.keystore.empty() && env("ROS_SECURITY_ENABLE") == "true") {
    c.keystore = env("ROS_SECURITY_KEYSTORE");
    if (c.keystore.empty()) throw ConfigError("ROS_SECURITY_ENABLE is true but ROS_SECURITY_KEYSTORE is not set");
  }
  if (c.keystore.empty()) return std::nullopt;
  std::string enclave = options.enclave;
  if (enclave.empty()) enclave = env("ROS_SECURITY_ENCLAVE_OVERRIDE");
  if (enclave.empty()) enclave = node_name.rfind("vlrr_", 0) == 0 ? "tools" : node_name;
  try {
    c.enclave = security::enclave_path(enclave);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("DDS-Security: ") + e.what());
  }
  c.enclave_dir = std::filesystem::absolute(security::enclave_dir(c.keystore, c.enclave)).lexically_normal().string();
  return c;
}

std::vector<std::pair<std::string, std::string>> security_properties(const std::string& enclave_dir) {
  const std::string f = "file://" + enclave_dir + "/";
  const std::string auth = "dds.sec.auth.builtin.PKI-DH.", access = "dds.sec.access.builtin.Access-Permissions.";
  return {
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {auth + "identity_ca", f + "identity_ca.cert.pem"},
      {auth + "identity_certificate", f + "cert.pem"},
      {auth + "private_key", f + "key.pem"},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {access + "permissions_ca", f + "permissions_ca.cert.pem"},
      {access + "governance", f + "governance.p7s"},
      {access + "permissions", f + "permissions.p7s"},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
}

void apply_security(const QosOptions& options, const std::string& node_name, fdds::DomainParticipantQos& qos) {
  auto& props = qos.properties().properties();
  const auto config = security_config(options, node_name);
  if (!config) {
    for (const auto& p : props)
      if (is_security_property(p.name()))
        throw ConfigError("the participant profile turns DDS-Security on (" + p.name() +
                          ") but no keystore is given: use --keystore DIR (or ROS_SECURITY_ENABLE=true and "
                          "ROS_SECURITY_KEYSTORE)");
    return;
  }
  if (!std::filesystem::is_directory(config->keystore))
    throw ConfigError("DDS-Security: keystore " + config->keystore + ": no such folder");
  const auto problems = security::check_enclave(config->enclave_dir);
  if (!problems.empty())
    throw ConfigError("DDS-Security: enclave " + config->enclave + " of keystore " + config->keystore + ": " +
                      problems.front() +
                      (problems.size() > 1 ? " (and " + std::to_string(problems.size() - 1) + " more)" : ""));
  props.erase(std::remove_if(props.begin(), props.end(), [](const auto& p) { return is_security_property(p.name()); }),
              props.end());
  for (const auto& [name, value] : security_properties(config->enclave_dir)) props.emplace_back(name, value);
  spdlog::info("DDS-Security on: enclave {} of keystore {}", config->enclave, config->keystore);
}

}  // namespace vlrr::dds
