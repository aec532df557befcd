// vlrr mission hold | resume | land | kill | arm | disarm: the operator's commands to the
// safety monitor (/vlrr/operator/command, reliable, keep all, transient local). Each waits
// for a monitor to match, sends the command, waits until every monitor acknowledged it,
// and says what the monitor's status then shows.
//
// Exit codes: 0 acknowledged, 1 no monitor matched or no acknowledgement in --wait seconds,
// 2 bad flags.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <iostream>
#include <memory>
#include <string>
#include <thread>

#include "participants/cli/commands.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/dds/dds.hpp"
#include "vlrr_msgs/msg/OperatorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/SafetyStatusPubSubTypes.h"

namespace vlrr::cli {

namespace {

struct OperatorArgs {
  CommonOptions common;
  double wait_s = 5.0;
};

int send(const OperatorArgs& a, std::uint8_t command, const std::string& name) {
  dds::Participant p("operator", a.common.qos());
  auto& w = p.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_command());
  std::atomic<int> state{-1};
  std::atomic<std::uint32_t> reasons{0};
  p.reader<vlrr_msgs::msg::dds_::SafetyStatus_PubSubType>(
      topics::safety_status(), [&](const vlrr_msgs::msg::dds_::SafetyStatus_& s, const dds::SampleMeta&) {
        state = s.state();
        reasons = s.reasons();
      });
  if (!w.wait_for_matched(1, a.wait_s)) {
    std::cerr << "vlrr mission " << name << ": no safety monitor on the bus after " << a.wait_s << " s" << std::endl;
    return 1;
  }
  const auto m = convert::to_operator_command(command, SystemClock().now_ns(),
                                             "vlrr mission " + name + " (pid " + std::to_string(getpid()) + ")", 1);
  const auto t0 = std::chrono::steady_clock::now();
  if (!w.write(m)) {
    std::cerr << "vlrr mission " << name << ": DDS refused the command" << std::endl;
    return 1;
  }
  if (!w.wait_for_acknowledgments(a.wait_s)) {
    std::cerr << "vlrr mission " << name << ": not acknowledged by every monitor within " << a.wait_s << " s" << std::endl;
    return 1;
  }
  const double ack_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  // The monitor publishes its status on every change: give it one status period.
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  std::cout << name << ": acknowledged by " << w.matched() << " monitor(s) in " << ack_ms << " ms";
  if (state >= 0) std::cout << "; monitor state " << state << ", reasons " << reasons;
  std::cout << std::endl;
  return 0;
}

}  // namespace

void add_operator_commands(CLI::App* mission, Context& ctx) {
  struct Cmd {
    const char* name;
    std::uint8_t code;
    const char* help;
  };
  static const Cmd cmds[] = {
      {"hold", 1, "the safety monitor brakes and hovers; the mission's proposals are refused until resume"},
      {"resume", 2, "end a hold: the mission's proposals pass again"},
      {"land", 3, "descend at the configured rate and cut the motors on touchdown"},
      {"kill", 4, "cut the motors at once, at any height"},
      {"arm", 5, "after a kill or a landing, on the floor: ready for a new flight"},
      {"disarm", 6, "on the floor: motors at their minimum"},
  };
  for (const Cmd& c : cmds) {
    auto a = std::make_shared<OperatorArgs>();
    CLI::App* sub = mission->add_subcommand(c.name, c.help);
    sub->add_option("--qos", a->common.qos_file, "participant profile XML (default: qos/default.xml)");
    sub->add_option("--domain", a->common.domain, "DDS domain (default: $ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
    sub->add_option("--wait", a->wait_s, "seconds to wait for a monitor and its acknowledgement")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    add_security_options(sub, a->common);
    const std::string name = c.name;
    const std::uint8_t code = c.code;
    sub->callback([&ctx, a, name, code] {
      guarded(ctx, ("vlrr mission " + name).c_str(), [&] { return send(*a, code, name); });
    });
  }
}

}  // namespace vlrr::cli
