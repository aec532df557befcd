// vlrr bench px4: what a vlrr-px4-bridge child adds between the safety monitor and PX4, over
// loopback DDS. This process plays both ends: the monitor (SafetyStatus PASS at 10 Hz, approved
// MotorCommands at 100 Hz, each force carrying its sequence number) and PX4
// (participants/lib/px4/vehicle_side: status, acks, the offboard protocol). Once the bridge
// has PX4 armed in offboard it measures each approved command's time to its ActuatorMotors,
// counts the lost, and then the operator's kill: LANDED with OPERATOR_KILL to the first
// all-NaN ActuatorMotors.
#include <nlohmann/json.hpp>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "participants/cli/child_bench.hpp"
#include "participants/cli/commands.hpp"
#include "participants/cli/synthetic_load.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/dds/px4_convert.hpp"
#include "participants/lib/px4/frames.hpp"
#include "participants/lib/px4/vehicle_side.hpp"
#include "px4_msgs/msg/ActuatorMotorsPubSubTypes.h"
#include "px4_msgs/msg/OffboardControlModePubSubTypes.h"
#include "px4_msgs/msg/VehicleCommandAckPubSubTypes.h"
#include "px4_msgs/msg/VehicleCommandPubSubTypes.h"
#include "px4_msgs/msg/VehicleStatusPubSubTypes.h"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/SafetyStatusPubSubTypes.h"

namespace vlrr::cli {

namespace {

struct Px4BenchArgs {
  ChildBenchOptions bench;  // --qos, --domain, --json
  int commands = 1000;
};

constexpr double kBaseN = 1.5, kStepN = 0.001;  // approved force = base + (seq % 1000) * step

int do_bench_px4(Px4BenchArgs& a, Shutdown& sd) {
  a.bench.resolve();
  const std::string base = "/tmp/vlrr_bench_px4_" + std::to_string(getpid());
  const models::VehicleParams vp;
  px4::VehicleSideParams side;
  side.actuators = px4::model_airframe(vp);  // the bridge's check passes
  {
    std::ofstream cfg(base + ".yaml");
    cfg << "bridge:\n  actuators:\n    px4_ccw: [";
    for (std::size_t r = 0; r < 4; ++r) cfg << (r ? ", " : "") << (side.actuators.px4_ccw[r] ? "true" : "false");
    cfg << "]\n";
  }
  ChildProcess bridge(a.bench.child_argv("vlrr-px4-bridge", {"--config", base + ".yaml"}), base + ".log", base + ".log");
  const dds::QosOptions q = a.bench.qos();
  dds::Participant p("bench_px4", q);
  const SystemClock clock;
  px4::Px4VehicleSide px4(side, vp);
  std::mutex m;
  auto& status_w = p.writer<px4_msgs::msg::dds_::VehicleStatus_PubSubType>(topics::px4_vehicle_status(""));
  auto& ack_w = p.writer<px4_msgs::msg::dds_::VehicleCommandAck_PubSubType>(topics::px4_vehicle_command_ack(""));
  auto& safety_w = p.writer<vlrr_msgs::msg::dds_::SafetyStatus_PubSubType>(topics::safety_status());
  auto& approved_w = p.writer<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(topics::control_approved());
  const auto t0 = std::chrono::steady_clock::now();
  const auto since = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::map<int, int64_t> sent_at;  // seq % 1000 -> write time [ns]
  std::vector<double> latency_ms;
  int64_t kill_at = -1, kill_seen = -1;
  p.reader<px4_msgs::msg::dds_::OffboardControlMode_PubSubType>(
      topics::px4_offboard_control_mode(""), [&](const px4_msgs::msg::dds_::OffboardControlMode_& o, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(m);
        px4.on_offboard_mode(convert::from_offboard_mode(o), since());
      });
  p.reader<px4_msgs::msg::dds_::VehicleCommand_PubSubType>(
      topics::px4_vehicle_command(""), [&](const px4_msgs::msg::dds_::VehicleCommand_& c, const dds::SampleMeta&) {
        std::optional<std::uint8_t> r;
        {
          std::lock_guard<std::mutex> l(m);
          r = px4.on_command(c.command(), c.param1(), c.param2(), c.target_system(), c.target_component(), since());
        }
        if (r) ack_w.write(convert::to_vehicle_command_ack(c.command(), *r, px4::us_of_ns(clock.now_ns())));
      });
  p.reader<px4_msgs::msg::dds_::ActuatorMotors_PubSubType>(
      topics::px4_actuator_motors(""), [&](const px4_msgs::msg::dds_::ActuatorMotors_& am, const dds::SampleMeta&) {
        const int64_t now = clock.now_ns();
        const px4::ActuatorControls c = convert::from_actuator_motors(am);
        std::lock_guard<std::mutex> l(m);
        px4.on_motors(c, since());
        if (std::isnan(c[0])) {
          if (kill_at >= 0 && kill_seen < 0) kill_seen = now;
          return;
        }
        const int k = static_cast<int>(std::lround((px4::thrust_of_control(c[0], side.actuators) - kBaseN) / kStepN));
        const auto it = sent_at.find(k);
        if (it == sent_at.end()) return;
        latency_ms.push_back(1e-6 * static_cast<double>(now - it->second));
        sent_at.erase(it);
      });
  const auto publish_status = [&](std::uint8_t monitor_state, std::uint32_t reasons) {
    px4::Px4Status s;
    {
      std::lock_guard<std::mutex> l(m);
      px4.tick(since(), false);
      s = px4.status();
    }
    status_w.write(convert::to_vehicle_status(s, px4::us_of_ns(clock.now_ns()), 1, 1));
    vlrr_msgs::msg::dds_::SafetyStatus_ st;
    st.stamp(convert::to_time(clock.now_ns()));
    st.state(monitor_state);
    st.reasons(reasons);
    safety_w.write(st);
    return s;
  };
  // Until the bridge has PX4 armed in offboard (it streams 1.2 s first).
  bool armed = false;
  for (int i = 0; i < 1000 && !armed && !sd.requested(); ++i) {
    armed = publish_status(px4::kMonitorPass, 0).arming_state == px4::kArmingArmed;
    approved_w.write(convert::to_motor_command(models::hover_input(vp), clock.now_ns(), 0, "bench"));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!armed) throw std::runtime_error("the bridge did not arm PX4's side in 10 s; see " + base + ".log");
  for (int i = 0; i < 10; ++i) {  // the bridge sees ARMED (commands keep coming: a pause would hand PX4 over)
    approved_w.write(convert::to_motor_command(models::hover_input(vp), clock.now_ns(), 0, "bench"));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  {
    std::lock_guard<std::mutex> l(m);
    latency_ms.clear();
  }
  for (int seq = 0; seq < a.commands && !sd.requested(); ++seq) {
    if (seq % 10 == 0) publish_status(px4::kMonitorPass, 0);
    const int k = seq % 1000;
    {
      std::lock_guard<std::mutex> l(m);
      sent_at[k] = clock.now_ns();
    }
    approved_w.write(convert::to_motor_command(models::Input::Constant(kBaseN + k * kStepN), clock.now_ns(),
                                               static_cast<std::uint64_t>(seq), "bench"));
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  {
    std::lock_guard<std::mutex> l(m);
    kill_at = clock.now_ns();
  }
  for (int i = 0; i < 100; ++i) {
    publish_status(px4::kMonitorLanded, px4::kReasonOperatorKill);
    {
      std::lock_guard<std::mutex> l(m);
      if (kill_seen >= 0) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  bridge.signal(SIGTERM);
  bridge.wait(5.0);
  std::lock_guard<std::mutex> l(m);
  const std::size_t lost = static_cast<std::size_t>(a.commands) - latency_ms.size();
  const double kill_ms = kill_seen >= 0 ? 1e-6 * static_cast<double>(kill_seen - kill_at) : -1.0;
  nlohmann::json j{{"commands", a.commands},
                   {"received", latency_ms.size()},
                   {"lost", lost},
                   {"approved_to_actuator_ms",
                    {{"p50", nearest_rank_quantile(latency_ms, 0.5)},
                     {"p99", nearest_rank_quantile(latency_ms, 0.99)},
                     {"max", latency_ms.empty() ? 0.0 : *std::max_element(latency_ms.begin(), latency_ms.end())}}},
                   {"kill_to_nan_ms", kill_ms},
                   {"protocol_ok", px4.report().protocol_ok()}};
  if (a.bench.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("approved command -> ActuatorMotors through vlrr-px4-bridge, %zu of %d: p50 %.3f ms, p99 %.3f ms, max %.3f ms; "
                "%zu lost; kill -> all-NaN motors %.2f ms; PX4's side: protocol %s\n",
                latency_ms.size(), a.commands, j["approved_to_actuator_ms"]["p50"].get<double>(),
                j["approved_to_actuator_ms"]["p99"].get<double>(), j["approved_to_actuator_ms"]["max"].get<double>(), lost,
                kill_ms, px4.report().protocol_ok() ? "ok" : px4.report().first_violation.c_str());
  }
  return kill_ms >= 0 && px4.report().protocol_ok() ? 0 : 1;
}

}  // namespace

void add_bench_px4_command(CLI::App* bench, Context& ctx) {
  auto a = std::make_shared<Px4BenchArgs>();
  CLI::App* c = bench->add_subcommand(
      "px4", "latency a vlrr-px4-bridge child adds: approved command to ActuatorMotors, kill to NaN motors (loopback)");
  c->add_option("--commands", a->commands, "approved commands timed (100 Hz)")->check(CLI::Range(10, 100000))->capture_default_str();
  a->bench.add_to(c);
  c->callback([&ctx, a] { guarded(ctx, "vlrr bench px4", [&] { return do_bench_px4(*a, ctx.shutdown); }); });
}

}  // namespace vlrr::cli
