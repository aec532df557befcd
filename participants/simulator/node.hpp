// vlrr-simulator's node: approved MotorCommands in (DDS), the plant integrated in real
// time, Vicon UDP datagrams out (to the ingest, as a lab's Vicon would send), ground truth
// on /vlrr/sim/truth. The logic is in participants/lib/simulator/sim_core.hpp.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <optional>
#include <thread>

#include "participants/lib/dds/node.hpp"
#include "participants/lib/base/udp.hpp"
#include "participants/lib/simulator/sim_core.hpp"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"

namespace vlrr::sim {

class SimulatorNode {
 public:
  SimulatorNode(const NodeContext& ctx, const SimConfig& config);
  ~SimulatorNode();

 private:
  void loop();
  double since_start_s() const {  // [s] on the steady clock since t0_: command arrivals and physics share it
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }

  NodeContext ctx_;
  SimConfig cfg_;
  std::unique_ptr<SimCore> core_;
  net::UdpSender mocap_out_;
  dds::Writer<nav_msgs::msg::dds_::Odometry_>* truth_ = nullptr;
  std::mutex cmd_mutex_;
  std::optional<models::Input> pending_cmd_;
  double pending_cmd_t_ = 0.0;  // [s] since t0_: when the command arrived (the reader's thread)
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace vlrr::sim
