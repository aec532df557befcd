// The nmpc participant's config and node (main.cpp only runs it): the shared
// controller DDS node (participants/lib/dds/controller_node.hpp) around the control law.
#pragma once

#include <memory>

#include "participants/lib/dds/controller_node.hpp"
#include "participants/lib/nmpc/controller.hpp"

namespace vlrr::nmpc {

struct NmpcNodeConfig {
  control::ControllerNodeParams node;
  models::VehicleParams vehicle;
  NmpcParams nmpc = nmpc_preset("default");
  template <class V>
  void visit(V& v) {
    v("node", node);
    v("vehicle", vehicle);
    v("nmpc", nmpc);
  }
};

class NmpcNode {
 public:
  NmpcNode(const NodeContext& ctx, const NmpcNodeConfig& cfg)
      : node_(ctx, cfg.node, cfg.vehicle, std::make_unique<NmpcController>(realtime(cfg.nmpc), cfg.vehicle),
              cfg.nmpc.preset) {}

 private:
  // A node runs in real time: its control loop never waits for the planner.
  static NmpcParams realtime(NmpcParams p) {
    p.reference.plan_async = true;
    return p;
  }
  control::ControllerNode node_;
};

}  // namespace vlrr::nmpc
