#include "participants/lib/dds/node.hpp"

#include "rosgraph_msgs/msg/ClockPubSubTypes.h"

namespace vlrr {

void add_common_options(CLI::App& app, CommonOptions& o) {
  app.add_option("--config", o.config_file, "participant config YAML (absent keys keep their defaults)")
      ->check(CLI::ExistingFile);
  app.add_option("--qos", o.qos_file,
                 "Fast DDS participant profile XML (qos/local.xml, qos/udp_only.xml, ...); "
                 "default: $FASTRTPS_DEFAULT_PROFILES_FILE, else qos/default.xml");
  app.add_option("--domain", o.domain, "DDS domain id (default: $ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
  app.add_option("--log-level", o.log_level, "trace, debug, info, warn, error, off")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "off"}));
  app.add_flag("--print-config", o.print_config, "print the config values in force and exit");
  app.add_option("--keystore", o.keystore,
                 "SROS2 keystore folder: DDS-Security on (default: $ROS_SECURITY_KEYSTORE when "
                 "$ROS_SECURITY_ENABLE=true)");
  app.add_option("--enclave", o.enclave, "enclave in the keystore (default: $ROS_SECURITY_ENCLAVE_OVERRIDE, else /vlrr/<name>)");
  app.add_option("--ros-graph", o.ros_graph, "ros_discovery_info Gid layout: humble (24-byte), iron (16-byte), off")
      ->check(CLI::IsMember({"humble", "iron", "off"}));
  app.add_flag("--use-sim-time", o.use_sim_time,
               "take time from /clock (`vlrr bag play --clock`, `ros2 bag play --clock`) instead of the wall clock");
  app.add_option("--realtime-priority", o.realtime_priority,
                 "SCHED_FIFO priority (1-98) for the participant's threads (root or CAP_SYS_NICE); 0: off")
      ->check(CLI::Range(0, 98));
}

std::shared_ptr<Clock> make_clock(dds::Participant& participant, const CommonOptions& o, Shutdown& shutdown) {
  if (!o.use_sim_time) return std::make_shared<SystemClock>();
  auto clock = std::make_shared<SimTimeClock>();
  // The reader holds the clock, so a late tick never reaches a destroyed one.
  participant.reader<rosgraph_msgs::msg::dds_::Clock_PubSubType>(
      topics::clock(), [clock](const rosgraph_msgs::msg::dds_::Clock_& m, const dds::SampleMeta&) {
        clock->on_tick(static_cast<int64_t>(m.clock().sec()) * 1'000'000'000LL + m.clock().nanosec());
      });
  spdlog::info("--use-sim-time: waiting for {}", topics::clock().ros_name);
  for (int polls = 1; !clock->started(); ++polls) {
    if (shutdown.wait_for(0.01)) return nullptr;
    if (polls % 500 == 0) spdlog::info("still no {} after {} s", topics::clock().ros_name, polls / 100);
  }
  spdlog::info("sim time from {}: {:.3f} s", topics::clock().ros_name, clock->now_s());
  return clock;
}

}  // namespace vlrr
