// The model flown forward holding one input: latency compensation (controller node), the
// odometry brought to now (safety rules), the monitor's dead reckoning.
#pragma once

#include <algorithm>

#include "models/quadrotor.hpp"

namespace vlrr::models {

// x after duration_s (nothing if <= 0) holding u, in RK4 steps of at most max_step_s, the
// quaternion renormalised after each step.
inline State propagate(const VehicleParams& vp, State x, const Input& u, double duration_s, double max_step_s) {
  for (double left = duration_s; left > 1e-9;) {
    const double dt = std::min(left, max_step_s);
    x = rk4_step(vp, x, u, dt);
    normalize_quaternion(x);
    left -= dt;
  }
  return x;
}

}  // namespace vlrr::models
