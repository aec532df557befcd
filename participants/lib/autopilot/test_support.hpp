// Closed-loop helpers for the autopilot and safety tests: a scene as a Mission, and a
// controller flown against the simulator plant at a fixed control rate. Test-only.
#pragma once

#include <string>

#include "models/plant.hpp"
#include "participants/lib/control/control.hpp"
#include "participants/lib/scene/scene.hpp"

namespace vlrr::autopilot::testing {

inline control::Mission mission_from_scene(const Scene& s) {
  control::Mission m;
  m.request_id = s.name;
  for (const auto& t : s.targets) m.targets_W.emplace_back(t.x, t.y, s.flight_altitude_m);
  m.obstacles = s.world_obstacles();
  m.arena = s.arena.box();
  return m;
}

inline std::string scene_path(const std::string& name) {
  return std::string(VLRR_TEST_SOURCE_DIR) + "/scenes/" + name + ".yaml";
}

}  // namespace vlrr::autopilot::testing
