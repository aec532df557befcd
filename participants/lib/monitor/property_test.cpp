// Property: over 10,000 random states and commands near obstacles, no approved command's
// rollout enters a keep-out. The check is independent of the monitor's own rollout: the
// model integrated with a step ten times finer, tested at every fine step. Two rules:
// holding the command for the whole horizon (rollout_recovery off), and holding it for
// rollout_hold_s then braking to a stop with the fallback (the default), where the fine rollout runs
// its own fallback pilot at the fine step.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <optional>
#include <random>

#include "participants/lib/safety/rules.hpp"

namespace vlrr::safety {
namespace {

using models::kP;
using models::kQ;
using models::kV;
using models::kW;

const models::VehicleParams kVp{};

// Smallest keep-out clearance (clearance minus the margin) along the fine rollout.
double fine_rollout_min_margin(const Rules& rules, models::State x, const models::Input& u_applied, double latency_s,
                               const models::Input& u, double horizon_s, double hold_s) {
  const double h = 0.002;
  for (double t = 0; t < latency_s - 1e-12; t += h) {
    x = models::rk4_step(kVp, x, u_applied, std::min(h, latency_s - t));
    models::normalize_quaternion(x);
  }
  double worst = rules.clearance_m(x.segment<3>(kP));
  const int n = static_cast<int>(std::lround(horizon_s / h));
  std::optional<autopilot::Pilot> pilot;
  models::Input uk = u;
  // The fallback runs at its control period (held between), the model at the fine step.
  const int per = static_cast<int>(std::lround(rules.params().rollout_dt_s / h));
  for (int k = 0; k < n; ++k) {
    if (k * h >= hold_s - 1e-9 && (k % per == 0 || !pilot)) {
      if (!pilot) {
        pilot.emplace(rules.params().fallback, kVp);
        pilot->brake(x, rules.brake_limits(), rules.hold_point_fn());
      }
      uk = pilot->update(k * h, x);
    }
    x = models::rk4_step(kVp, x, uk, h);
    models::normalize_quaternion(x);
    worst = std::min(worst, rules.clearance_m(x.segment<3>(kP)));
  }
  return worst - rules.params().keep_out_margin_m;
}

void property(bool recovery) {
  const auto t0 = std::chrono::steady_clock::now();
  SafetyParams p;
  p.rollout_recovery = recovery;
  if (!recovery) p.rollout_horizon_s = 0.5;
  const double hold_s = recovery ? p.rollout_hold_s : p.rollout_horizon_s;
  Rules rules(p, kVp);
  rules.set_obstacles({{0.0, 0.0, 0.10, 1.8}, {0.9, 0.6, 0.10, 1.8}});
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 1.0);
  auto uni = [&](double a, double b) { return a + (b - a) * U(rng); };
  int approved = 0, vetoed = 0, violations = 0, keep_out_vetoes = 0;
  double closest_approved = std::numeric_limits<double>::infinity();
  const double now = 100.0;
  const int kCases = 10000;
  for (int c = 0; c < kCases; ++c) {
    Odometry odom;
    odom.stamp_s = now - uni(0.0, 0.045);
    models::State& x = odom.x;
    const double ang = uni(0, 2 * M_PI), rad = uni(0.0, 1.4);
    x.segment<3>(kP) = Eigen::Vector3d(0.45 + rad * std::cos(ang), 0.3 + rad * std::sin(ang), uni(0.3, 2.2));
    x.segment<3>(kV) = Eigen::Vector3d(uni(-3, 3), uni(-3, 3), uni(-1, 1));
    const Eigen::Vector3d axis = Eigen::Vector3d(N(rng), N(rng), N(rng)).normalized();
    const Eigen::Quaterniond q(Eigen::AngleAxisd(uni(0, 35.0 * M_PI / 180.0), axis) *
                               Eigen::AngleAxisd(uni(-M_PI, M_PI), Eigen::Vector3d::UnitZ()));
    x.segment<4>(kQ) = Eigen::Vector4d(q.w(), q.x(), q.y(), q.z());
    x.segment<3>(kW) = Eigen::Vector3d(uni(-3, 3), uni(-3, 3), uni(-1, 1));
    auto random_command = [&]() {
      models::Input u;
      if (U(rng) < 0.5) {  // anywhere in the motor range
        for (int i = 0; i < 4; ++i) u[i] = uni(kVp.motor_force_min_N, kVp.motor_force_max_N);
      } else {  // near hover, as a controller would send
        for (int i = 0; i < 4; ++i)
          u[i] = std::clamp(kVp.hover_force_N() + 0.4 * N(rng), kVp.motor_force_min_N, kVp.motor_force_max_N);
      }
      return u;
    };
    const models::Input u_applied = random_command();
    MotorCommand cmd;
    cmd.stamp_s = now;
    cmd.u_N = random_command();
    const Decision d = rules.evaluate(&odom, &cmd, nullptr, u_applied, now);
    if (!d.approved()) {
      ++vetoed;
      if (d.reasons & kKeepOut) ++keep_out_vetoes;
      continue;
    }
    ++approved;
    const double m = fine_rollout_min_margin(rules, odom.x, u_applied, now - odom.stamp_s, cmd.u_N, p.rollout_horizon_s, hold_s);
    closest_approved = std::min(closest_approved, m);
    if (m < -1e-3) ++violations;  // 1 mm: the coarse and fine integrations' difference
  }
  const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("[safety property, recovery %s] %d cases: %d approved, %d vetoed (%d keep-out), %d violations, "
              "closest approved rollout %.4f m outside the keep-out, %.2f s\n",
              recovery ? "on" : "off", kCases, approved, vetoed, keep_out_vetoes, violations, closest_approved, secs);
  EXPECT_EQ(violations, 0);
  EXPECT_GT(approved, 1000);        // the property is not vacuous
  EXPECT_GT(keep_out_vetoes, 1000);  // and the rule does bite
  (void)secs;
}

TEST(SafetyProperty, GivenTenThousandRandomStatesAndCommandsNearObstaclesWhenApprovedThenRolloutNeverEntersAKeepOut) {
  property(false);
}

TEST(SafetyProperty, GivenRandomStatesWhenApprovedWithRecoveryThenHoldThenBrakeNeverEntersAKeepOut) {
  property(true);
}

}  // namespace
}  // namespace vlrr::safety
