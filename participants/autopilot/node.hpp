// The autopilot participant's config and node (main.cpp only runs it): the shared
// controller DDS node (participants/lib/dds/controller_node.hpp) around the control law.
#pragma once

#include <memory>

#include "participants/lib/autopilot/autopilot_controller.hpp"
#include "participants/lib/dds/controller_node.hpp"

namespace vlrr::autopilot {

struct AutopilotNodeConfig {
  control::ControllerNodeParams node;
  models::VehicleParams vehicle;
  AutopilotParams autopilot;
  template <class V>
  void visit(V& v) {
    v("node", node);
    v("vehicle", vehicle);
    v("autopilot", autopilot);
  }
};

class AutopilotNode {
 public:
  AutopilotNode(const NodeContext& ctx, const AutopilotNodeConfig& cfg)
      : node_(ctx, cfg.node, cfg.vehicle, std::make_unique<AutopilotController>(cfg.autopilot, cfg.vehicle), "px4-defaults") {}

 private:
  control::ControllerNode node_;
};

}  // namespace vlrr::autopilot
