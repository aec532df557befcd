// A mission's obstacles as the simulator plant's collision cylinders (models::Plant):
// the same x, y, radius and height, without the vehicle's radius or any margin.
#pragma once

#include <vector>

#include "models/plant.hpp"
#include "participants/common/control.hpp"

namespace vlrr::control {

inline std::vector<models::Cylinder> obstacle_cylinders(const Mission& mission) {
  std::vector<models::Cylinder> c;
  c.reserve(mission.obstacles.size());
  for (const auto& o : mission.obstacles) c.push_back({o.x_m, o.y_m, o.radius_m, o.height_m});
  return c;
}

}  // namespace vlrr::control
