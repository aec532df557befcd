// Fault injection: scene 1 flown through the safety monitor (safety::fly_gated) with the
// faults of a loaded 2-core machine — odometry late and jittery, controller answers slow,
// the controller and the monitor stalled for 20-120 ms a few times a second (the lab
// flights in network namespaces and the secure flights saw all of these). The flights must
// stay clean: no collision, no entry into the monitor's keep-out, every target reached, and
// no veto storm (a starved controller answers again within late_hysteresis_s).
//
// The NMPC's solves are capped by iterations only (max_cpu_time_s raised), so a flight is
// the same on a loaded CI machine. Measured (fault seeds 1-4, paper preset): 11.0-14.9 s,
// 67-126 vetoes, min clearance 0.100-0.104 m; before the late hysteresis and the brake to a
// stop: 15.7-23.3 s and 348-716 vetoes.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "participants/lib/autopilot/autopilot_controller.hpp"
#include "participants/lib/scene/scene.hpp"
#include "participants/lib/nmpc/controller.hpp"
#include "participants/lib/nmpc/lockstep.hpp"
#include "participants/lib/monitor/gated_flight.hpp"
#include "support/process.hpp"

namespace vlrr::safety {
namespace {

const models::VehicleParams kVp{};

Scene scene1() { return load_scene(testing::source_dir() + "/scenes/scene1.yaml"); }

SafetyParams params_for(const Scene& s) {
  SafetyParams sp;
  sp.set_geofence(s.arena.box());
  return sp;
}

GatedResult fly(control::Controller& c, const Scene& s, const LinkFaults& faults) {
  GatedOptions o;
  o.faults = faults;
  o.timeout_s = 30.0;
  return fly_gated(c, nmpc::mission_from_scene(s), nmpc::start_state(s), kVp, params_for(s), o);
}

void print(const char* what, std::uint64_t seed, const GatedResult& r) {
  std::string reasons;
  for (const auto& [k, n] : r.veto_reasons) reasons += " " + k + ":" + std::to_string(n);
  std::printf("[fault flight] %s seed %llu: %s %.2f s, %d/%d targets, clearance %.3f m, %d collisions, %d keep-out "
              "entries, %llu proposals, %llu vetoes, %d brakes, climb %.2f m, max z %.2f m, stalls %d/%d, cuts %d |%s\n",
              what, static_cast<unsigned long long>(seed), r.completed ? "done" : "NOT DONE", r.flight_s,
              r.targets_reached, r.targets_total, r.min_clearance_m, r.collisions, r.keep_out_entries,
              static_cast<unsigned long long>(r.proposals), static_cast<unsigned long long>(r.vetoes), r.brake_episodes,
              r.max_brake_climb_m, r.max_z_m, r.controller_stalls, r.monitor_stalls, r.motor_cuts, reasons.c_str());
}

// Without faults the gate is invisible to the autopilot: nothing vetoed, no stall.
TEST(FaultFlight, GivenNoFaultsWhenAutopilotFliesThroughTheGateThenNothingIsVetoed) {
  autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
  const GatedResult r = fly(ctl, scene1(), LinkFaults{});
  print("autopilot, no faults", 0, r);
  EXPECT_TRUE(r.completed);
  EXPECT_EQ(r.vetoes, 0u);
  EXPECT_LT(r.first_veto_s, 0.0);  // none: no first veto either
  EXPECT_TRUE(r.first_veto_reasons.empty());
  EXPECT_EQ(r.controller_stalls + r.monitor_stalls, 0);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.proposals, 1000u);
}

// The faults bite (stalls happen, stale proposals are vetoed), and the autopilot still
// flies clean through them.
TEST(FaultFlight, GivenLoadedMachineFaultsWhenAutopilotFliesThenStallsAreVetoedAndTheFlightIsClean) {
  const Scene s = scene1();
  for (std::uint64_t seed : {1u, 2u}) {
    autopilot::AutopilotController ctl(autopilot::AutopilotParams{}, kVp);
    const GatedResult r = fly(ctl, s, loaded_machine_faults(seed));
    print("autopilot", seed, r);
    EXPECT_TRUE(r.completed) << "seed " << seed;
    EXPECT_EQ(r.collisions, 0) << "seed " << seed;
    EXPECT_EQ(r.keep_out_entries, 0) << "seed " << seed;
    EXPECT_GT(r.controller_stalls, 10) << "seed " << seed;
    // The first veto is named: a time within the flight, its reasons, the state then.
    EXPECT_GE(r.first_veto_s, 0.0) << "seed " << seed;
    EXPECT_LE(r.first_veto_s, r.flight_s) << "seed " << seed;
    EXPECT_FALSE(r.first_veto_reasons.empty()) << "seed " << seed;
    EXPECT_GT(r.first_veto_x.segment<4>(6).norm(), 0.5) << "seed " << seed;  // a real state (a quaternion)
    EXPECT_GT(r.monitor_stalls, 5) << "seed " << seed;
    EXPECT_GT(r.veto_reasons.count("PROPOSAL_STALE"), 0u) << "seed " << seed;
    EXPECT_EQ(r.motor_cuts, 0) << "seed " << seed;  // stalls stay under the simulator's command timeout
  }
}

// The NMPC (paper preset) starved: it must fly clean, not climb into an obstacle's top
// while braking, and not spend the flight braking.
TEST(FaultFlight, GivenLoadedMachineFaultsWhenNmpcFliesThenNoCollisionNoKeepOutNoVetoStorm) {
  const Scene s = scene1();
  for (std::uint64_t seed : {1u, 2u}) {
    nmpc::NmpcParams np = nmpc::nmpc_preset("paper");
    np.solver.max_cpu_time_s = 0.5;  // iteration caps only: the same flight on a loaded machine
    nmpc::NmpcController ctl(np, kVp);
    const GatedResult r = fly(ctl, s, loaded_machine_faults(seed));
    print("nmpc paper", seed, r);
    EXPECT_TRUE(r.completed) << "seed " << seed;
    EXPECT_LT(r.flight_s, 22.0) << "seed " << seed;
    EXPECT_EQ(r.collisions, 0) << "seed " << seed;
    EXPECT_EQ(r.keep_out_entries, 0) << "seed " << seed;
    EXPECT_GT(r.min_clearance_m, 0.05) << "seed " << seed;
    EXPECT_LT(r.vetoes, 300u) << "seed " << seed;  // before the late hysteresis: 348-716
    EXPECT_LT(r.max_z_m, 1.6) << "seed " << seed;  // flight altitude 1.0, obstacle tops 1.8
    EXPECT_EQ(r.motor_cuts, 0) << "seed " << seed;
  }
}

// The fast preset (the planner's trajectory, certified by a monitor that follows it,
// tracked) behind a monitor that has the plan, no faults: every target, and not one veto,
// in both of the paper's scenes, within issue 18's goals (1.5x the physical limits 1.696 /
// 1.923 s: 2.5 / 2.9 s). Measured: 2.30 s and 2.59 s (1.36x, 1.35x; with the stoppable
// plans of a monitor that braked straight: 2.79 s and 4.18 s).
TEST(FaultFlight, GivenNoFaultsWhenTheFastPresetFliesScenesOneAndTwoThenNotOneVeto) {
  for (const auto& [file, bound_s] : {std::pair<const char*, double>{"scene1.yaml", 2.5}, {"scene2.yaml", 2.9}}) {
    const Scene s = load_scene(testing::source_dir() + "/scenes/" + file);
    nmpc::NmpcParams np = nmpc::nmpc_preset("fast");
    np.solver.max_cpu_time_s = 0.5;  // iteration caps only: the same flight on a loaded machine
    nmpc::NmpcController ctl(np, kVp);
    const GatedResult r = fly(ctl, s, LinkFaults{});
    print("nmpc fast", 0, r);
    EXPECT_TRUE(ctl.planned().certified) << file;  // the last plan (here: a short replan at the end, or the first)
    EXPECT_TRUE(r.completed) << file;
    EXPECT_EQ(r.vetoes, 0u) << file << " first veto at " << r.first_veto_s << " s: " << r.first_veto_reasons;
    EXPECT_EQ(r.collisions, 0) << file;
    EXPECT_EQ(r.keep_out_entries, 0) << file;
    EXPECT_LT(r.flight_s, bound_s) << file;
  }
}

}  // namespace
}  // namespace vlrr::safety
