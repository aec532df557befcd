// What the benches that time one participant child over loopback (bench operator, px4,
// foxglove) share: their --qos / --domain / --json options, and the QoS file and domain the
// child and the bench's own participant both use (qos/local.xml and $ROS_DOMAIN_ID unless
// given).
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

#include "participants/cli/commands.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/dds/dds.hpp"

namespace vlrr::cli {

struct ChildBenchOptions {
  CommonOptions common;
  bool json = false;

  void add_to(CLI::App* c) {
    c->add_option("--qos", common.qos_file, "participant profile XML (default: qos/local.xml)");
    c->add_option("--domain", common.domain, "DDS domain (default: $ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
    c->add_flag("--json", json, "one JSON object on stdout");
  }
  // Fills the defaults in; call once before the child starts.
  void resolve() {
    if (common.qos_file.empty()) common.qos_file = dds::qos_dir() + "/local.xml";
    if (common.domain < 0) common.domain = dds::domain_from_env();
  }
  // The child's command line: build/bin/<executable> --qos F --domain D, then `more`.
  std::vector<std::string> child_argv(const std::string& executable, std::vector<std::string> more = {}) const {
    std::vector<std::string> argv = {executable_dir() + "/" + executable, "--qos", common.qos_file, "--domain",
                                     std::to_string(common.domain)};
    argv.insert(argv.end(), more.begin(), more.end());
    return argv;
  }
  // The bench's own participant, on the child's profile and domain.
  dds::QosOptions qos() const { return common.qos(); }
};

}  // namespace vlrr::cli
