// The nmpc participant's config and node (main.cpp only runs it): the shared
// controller DDS node (participants/lib/dds/controller_node.hpp) around the control law.
#pragma once

#include <memory>

#include <spdlog/spdlog.h>

#include "participants/lib/dds/controller_node.hpp"
#include "participants/lib/nmpc/controller.hpp"
#include "participants/lib/nmpc/lockstep.hpp"

namespace vlrr::nmpc {

// At start the node flies a probe mission in lockstep with its own parameters and refuses a
// configuration whose solves cannot fit the control period (probe_solve_fit), with the
// measured times, instead of flying it into the CPU cap.
struct SolveCheckParams {
  bool enabled = true;
  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
  }
};

struct NmpcNodeConfig {
  control::ControllerNodeParams node;
  models::VehicleParams vehicle;
  NmpcParams nmpc = nmpc_preset("default");
  SolveCheckParams solve_check;
  template <class V>
  void visit(V& v) {
    v("node", node);
    v("vehicle", vehicle);
    v("nmpc", nmpc);
    v("solve_check", solve_check);
  }
};

class NmpcNode {
 public:
  NmpcNode(const NodeContext& ctx, const NmpcNodeConfig& cfg)
      : node_(ctx, cfg.node, cfg.vehicle, checked_controller(cfg), cfg.nmpc.preset) {}

 private:
  static std::unique_ptr<NmpcController> checked_controller(const NmpcNodeConfig& cfg) {
    if (cfg.solve_check.enabled) {
      const SolveFit f = probe_solve_fit(cfg.nmpc, cfg.vehicle, cfg.node.rate_hz);
      if (!f.fits) throw ConfigError("nmpc: refused at start: " + f.reason);
      spdlog::info("solve time fits the period: {}", f.summary());
      if (!f.warning.empty()) spdlog::warn("{}", f.warning);
    }
    // A node runs in real time: its control loop never waits for the planner or a cold solve.
    return std::make_unique<NmpcController>(realtime_params(cfg.nmpc), cfg.vehicle);
  }
  control::ControllerNode node_;
};

}  // namespace vlrr::nmpc
