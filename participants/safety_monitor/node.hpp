// vlrr-safety-monitor's node: the gate between the controller and the motors.
//
// In : /vlrr/odom (state), /vlrr/control/proposed (the controller's motor forces, with
//      deadline and MANUAL_BY_TOPIC liveliness: a missed deadline or lost liveliness marks
//      the controller dead), /vlrr/nmpc/path (its prediction), /vlrr/mission/plan (obstacles),
//      /vlrr/operator/command (hold, resume, land, kill, arm, disarm: obeyed at once).
// Out: /vlrr/control/approved, the only topic the vehicle obeys: every proposal that
//      passes the rules, otherwise the built-in controller's fallback, and at least every
//      output period (100 Hz) even when nothing arrives; /vlrr/safety/status at status_rate_hz
//      and on every state change.
// The logic is participants/lib/monitor/monitor.hpp; this file only moves samples and time.
#pragma once

#include <atomic>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "participants/lib/dds/node.hpp"
#include "participants/lib/monitor/monitor.hpp"
#include "participants/lib/safety/params.hpp"
#include "models/params.hpp"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/SafetyStatusPubSubTypes.h"

namespace vlrr::safety {

struct MonitorNodeParams {
  double output_rate_hz = 100.0;  // [Hz] approved commands at least this often
  double status_rate_hz = 10.0;   // [Hz] SafetyStatus
  // A CSV of every tick's decision (time, state, reasons, source, the estimate, the plan
  // being followed, the motor forces sent); empty: none. For finding why a flight vetoed.
  std::string trace_csv;
  template <class V>
  void visit(V& v) {
    v("output_rate_hz", output_rate_hz, in_range(10.0, 2000.0));
    v("status_rate_hz", status_rate_hz, in_range(0.1, 1000.0));
    v("trace_csv", trace_csv);
  }
};

struct SafetyNodeConfig {
  MonitorNodeParams node;
  models::VehicleParams vehicle;
  SafetyParams safety;
  template <class V>
  void visit(V& v) {
    v("node", node);
    v("vehicle", vehicle);
    v("safety", safety);
  }
};

class SafetyMonitorNode {
 public:
  SafetyMonitorNode(const NodeContext& ctx, const SafetyNodeConfig& cfg);
  ~SafetyMonitorNode();

 private:
  void loop();
  void publish_status(const MonitorStatus& st, int64_t now_ns);

  NodeContext ctx_;
  SafetyNodeConfig cfg_;
  SafetyMonitor monitor_;
  dds::Writer<vlrr_msgs::msg::dds_::MotorCommand_>* approved_ = nullptr;
  dds::Writer<vlrr_msgs::msg::dds_::SafetyStatus_>* status_ = nullptr;
  std::mutex mutex_;  // guards monitor_ (reader callbacks and the loop)
  std::condition_variable wake_;
  bool new_proposal_ = false;
  std::string proposal_source_;  // the controller's name, carried onto approved proposals
  std::atomic<bool> stop_{false};
  std::ofstream trace_;  // node.trace_csv
  std::thread thread_;
};

}  // namespace vlrr::safety
