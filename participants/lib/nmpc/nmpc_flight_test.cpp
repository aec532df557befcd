// Closed-loop lockstep flights of the paper's scenes with the NMPC (slower than the unit
// tests in nmpc_test.cpp: a few hundred Ipopt solves per flight, so its own program).
//
// The plant (drag, motor lag, thrust noise) and its seed are fixed; the solver's CPU-time
// caps are raised so that the flight is the same on a loaded machine (the iteration caps
// of the preset stay). Measured (seed 1): default 3.42 s / 4.12 s with 20 / 14 fallback
// ticks, paper 7.17 s / 9.34 s with 23 / 21 (scene 1 / scene 2). The bounds are about
// 1.5× the flight time and 2× the fallbacks, so they catch a regression of the tuning
// or the solver, not noise; no test asserts on a solve time.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ostream>
#include <string>
#include <vector>

#include "participants/lib/scene/scene.hpp"
#include "participants/lib/nmpc/controller.hpp"
#include "participants/lib/nmpc/lockstep.hpp"

namespace vlrr::nmpc {
namespace {

std::string source_dir() {
  if (const char* d = std::getenv("VLRR_SOURCE_DIR"); d && *d) return d;
  return VLRR_TEST_SOURCE_DIR;
}

struct FlightCase {
  std::string preset;
  std::string scene;
  double max_flight_s;  // [s] bound on the flight time (0.15 m acceptance)
  int max_fallbacks;    // ticks flown on the previous plan (solve not usable)
};

void PrintTo(const FlightCase& c, std::ostream* os) { *os << c.preset << " " << c.scene; }

std::string flight_name(const testing::TestParamInfo<FlightCase>& info) {
  return info.param.preset + "_" + info.param.scene;
}

class Flight : public testing::TestWithParam<FlightCase> {};

TEST_P(Flight, GivenSceneWhenFlownInLockstepThenCompletesWithoutCollisionWithinBound) {
  const FlightCase& c = GetParam();
  NmpcParams p = nmpc_preset(c.preset);
  p.solver.max_cpu_time_s = 30.0;
  p.solver.max_cpu_time_cold_s = 30.0;
  const Scene scene = load_scene(source_dir() + "/scenes/" + c.scene + ".yaml");
  const models::VehicleParams vehicle;
  NmpcController ctl(p, vehicle);
  LockstepOptions opt;
  opt.record_trajectory = false;
  const LockstepResult r = fly_lockstep(ctl, mission_from_scene(scene), start_state(scene), vehicle, opt);
  RecordProperty("flight_s", std::to_string(r.flight_time_s));
  RecordProperty("min_clearance_m", std::to_string(r.min_clearance_m));
  ASSERT_TRUE(r.completed) << "reached " << r.targets_reached << "/" << r.targets_total;
  EXPECT_EQ(r.targets_reached, r.targets_total);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.min_clearance_m, 0.0);
  EXPECT_LE(r.max_keep_out_violation_m, 0.0);
  EXPECT_EQ(r.plant_failures, 0);
  EXPECT_EQ(r.clamps, 0);
  EXPECT_LE(r.fallbacks, c.max_fallbacks) << "first: " << r.first_fallback;
  EXPECT_LT(r.flight_time_s, c.max_flight_s);
  ASSERT_EQ(r.reached_at_s.size(), static_cast<std::size_t>(r.targets_total));
  for (std::size_t i = 1; i < r.reached_at_s.size(); ++i) EXPECT_GE(r.reached_at_s[i], r.reached_at_s[i - 1]);
  std::printf("[ flight   ] %s %s: %.2f s, min clearance %.3f m, %d fallbacks, median iterations %.0f\n",
              c.preset.c_str(), c.scene.c_str(), r.flight_time_s, r.min_clearance_m, r.fallbacks,
              percentile(std::vector<double>(r.iterations.begin(), r.iterations.end()), 0.5));
}

// A lab flight starts on the floor: the NMPC takes off (the climb bound below the minimum
// altitude, OcpParams::climb_accel_mps2) and flies scene 1 from there.
TEST(FlightFromFloor, GivenVehicleOnTheFloorWhenSceneOneFlownThenTakesOffAndCompletes) {
  NmpcParams p = nmpc_preset("paper");
  p.solver.max_cpu_time_s = 30.0;
  p.solver.max_cpu_time_cold_s = 30.0;
  const Scene scene = load_scene(source_dir() + "/scenes/scene1.yaml");
  const models::VehicleParams vehicle;
  NmpcController ctl(p, vehicle);
  LockstepOptions opt;
  opt.record_trajectory = true;
  models::State x0 = start_state(scene);
  x0[models::kP + 2] = 0.0;
  const LockstepResult r = fly_lockstep(ctl, mission_from_scene(scene), x0, vehicle, opt);
  ASSERT_TRUE(r.completed) << "reached " << r.targets_reached << "/" << r.targets_total << "; first fallback: "
                           << r.first_fallback;
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LE(r.max_keep_out_violation_m, 0.0);
  EXPECT_EQ(r.plant_failures, 0);
  EXPECT_LE(r.fallbacks, 60) << "first: " << r.first_fallback;
  ASSERT_FALSE(r.trajectory.empty());
  double z_at_1s = 0.0;
  for (const auto& s : r.trajectory)
    if (s.t_s <= 1.0) z_at_1s = s.x[models::kP + 2];
  EXPECT_GT(z_at_1s, 0.25) << "off the floor within a second";
  std::printf("[ flight   ] paper scene1 from the floor: %.2f s, z at 1 s %.2f m, %d fallbacks\n", r.flight_time_s,
              z_at_1s, r.fallbacks);
}

INSTANTIATE_TEST_SUITE_P(Scenes, Flight,
                         testing::Values(FlightCase{"default", "scene1", 5.0, 40}, FlightCase{"default", "scene2", 6.0, 30},
                                         FlightCase{"paper", "scene1", 10.5, 46}, FlightCase{"paper", "scene2", 14.0, 42}),
                         flight_name);

}  // namespace
}  // namespace vlrr::nmpc
