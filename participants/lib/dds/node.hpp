// Start-up every participant shares: flags, logging, typed config (printed at start),
// the DDS participant, a clock, and a clean stop on SIGINT/SIGTERM.
//
//   int main(int argc, char** argv) {
//     return vlrr::run_participant<NmpcConfig, NmpcNode>(argc, argv, "nmpc", "Point-to-point NMPC");
//   }
//
// Node is constructed as Node(const NodeContext&, const Config&); it starts its own
// threads and stops them in its destructor, which runs before the participant goes.
// Optional hooks: a Node with `static constexpr bool kWantsDiscovery = true` gets a
// dds::Discovery that heard every remote writer from the participant's start
// (NodeContext::discovery); a Config with `static std::function<void(Config&)>
// add_flags(CLI::App&)` adds its own flags, applied over the config file's values.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>

#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/config.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/log.hpp"
#include "participants/lib/base/memory.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/base/shutdown.hpp"

namespace vlrr {

struct CommonOptions {
  std::string config_file;  // --config: the participant's YAML; empty: defaults
  std::string qos_file;     // --qos: participant profile XML; empty: $FASTRTPS_DEFAULT_PROFILES_FILE or qos/default.xml
  int domain = -1;          // --domain; -1: $ROS_DOMAIN_ID or 0
  std::string log_level = "info";
  bool print_config = false;  // --print-config: print the values in force and exit
  std::string keystore;       // --keystore: SROS2 keystore folder (DDS-Security on)
  std::string enclave;        // --enclave: enclave in the keystore; empty: /vlrr/<name>
  std::string ros_graph = "humble";  // --ros-graph: humble | iron | off
  bool use_sim_time = false;  // --use-sim-time: time from /clock (bag replay), as ROS 2's use_sim_time
  int realtime_priority = 0;  // --realtime-priority: SCHED_FIFO for the process's threads; 0: the ordinary scheduler

  dds::QosOptions qos() const {
    dds::QosOptions q;
    q.qos_file = qos_file;
    if (domain >= 0) q.domain = domain;
    q.keystore = keystore;
    q.enclave = enclave;
    q.ros_graph = ros_graph;
    return q;
  }
};

void add_common_options(CLI::App& app, CommonOptions& o);

// The process clock: wall time, or with --use-sim-time a SimTimeClock fed from /clock on
// `participant`, returned once its first tick came (null if shutdown came first).
std::shared_ptr<Clock> make_clock(dds::Participant& participant, const CommonOptions& o, Shutdown& shutdown);

struct NodeContext {
  std::string name;
  dds::Participant& participant;
  const Clock& clock;
  Shutdown& shutdown;
  dds::Discovery* discovery = nullptr;  // only for a Node that wants it (above)
};

namespace detail {
template <class T, class = void>
struct wants_discovery : std::false_type {};
template <class T>
struct wants_discovery<T, std::void_t<decltype(T::kWantsDiscovery)>> : std::bool_constant<T::kWantsDiscovery> {};
template <class T, class = void>
struct has_flags : std::false_type {};
template <class T>
struct has_flags<T, std::void_t<decltype(&T::add_flags)>> : std::true_type {};
}  // namespace detail

// Exit codes: 0 clean stop, 1 runtime failure, 2 bad flags or config.
template <class Config, class Node>
int run_participant(int argc, char** argv, const std::string& name, const std::string& description) {
  Shutdown shutdown;  // first: SIGINT/SIGTERM handled from here on, on any thread
  keep_heap_mapped();  // before the first large buffer (memory.hpp)
  CLI::App app(description, "vlrr-" + name);
  CommonOptions opts;
  add_common_options(app, opts);
  std::function<void(Config&)> apply_flags;
  if constexpr (detail::has_flags<Config>::value) apply_flags = Config::add_flags(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  init_logging(name, opts.log_level);
  Config config;
  try {
    if (!opts.config_file.empty()) config = load_config_file<Config>(opts.config_file);
    if (apply_flags) apply_flags(config);
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  }
  if (opts.print_config) {
    std::cout << dump_config(config) << std::endl;
    return 0;
  }
  spdlog::info("config in force:\n{}", dump_config(config));
  if (opts.realtime_priority > 0) {
    // Before the DDS participant: its threads, and the node's, inherit the policy.
    const std::string why = set_realtime_priority(opts.realtime_priority);
    if (why.empty())
      spdlog::info("real-time: SCHED_FIFO priority {} (background workers at priority 1)", opts.realtime_priority);
    else
      spdlog::warn("real-time priority {} not granted ({}): running on the ordinary scheduler", opts.realtime_priority, why);
  }
  try {
    std::unique_ptr<dds::Discovery> discovery;  // outlives the participant that calls it
    if constexpr (detail::wants_discovery<Node>::value) discovery = std::make_unique<dds::Discovery>();
    dds::Participant participant(name, opts.qos(), discovery.get());
    spdlog::info("joined DDS domain {} as '{}'", participant.domain(), name);
    const std::shared_ptr<Clock> clock = make_clock(participant, opts, shutdown);
    if (!clock) return 0;  // stopped while waiting for /clock
    {
      Node node(NodeContext{name, participant, *clock, shutdown, discovery.get()}, config);
      shutdown.wait();
      spdlog::info("stopping ({})", shutdown.signal() ? "signal" : "requested");
    }
  } catch (const ConfigError& e) {
    spdlog::error("{}", e.what());
    return 2;
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return 1;
  }
  return 0;
}

}  // namespace vlrr
