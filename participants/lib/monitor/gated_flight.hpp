// Lockstep flights through the safety monitor with the faults of a real, loaded machine
// injected: late and jittery odometry, slow controller answers, controller stalls (the
// process not scheduled), monitor stalls. In process, faster than real time, deterministic
// for given seeds (the controller's own solve times aside); no DDS.
//
// Time runs in steps of step_s (1 ms). The processes are modelled as on the DDS stack:
//   mocap      samples the plant's state every 1/odom_rate_hz; each sample reaches the
//              controller and the monitor odom_delay_s (+ uniform jitter) later, in order.
//   controller a loop at control_rate_hz (the ControllerNode's): takes the newest odometry
//              it has, predicts it to now + predict_ahead_s holding its last command (the
//              node's latency compensation), computes, and its proposal (stamped with the
//              loop's start) reaches the monitor proposal_latency_s (+ jitter) later. A
//              stall (Poisson, controller_stalls_hz) blocks the loop for a duration drawn
//              from [stall_min_s, stall_max_s]; it resumes at the next period after.
//   monitor    ticks on each proposal and whenever output_period_s passes without one (the
//              node's loop); a stall (monitor_stalls_hz) stops its ticks for
//              [stall_min_s, stall_max_s]: the vehicle flies the last command meanwhile.
//   plan       the controller's planned trajectory (Controller::planned_trajectory) reaches
//              the monitor as soon as the controller has a new one (SafetyMonitor::set_plan;
//              followed only with SafetyParams::follow_plan).
//   trace      VLRR_GATED_TRACE=1 prints, on stderr, every monitor tick that vetoes and one
//              in 50 ms: state, reasons, the fallback's mode, where the vehicle is against
//              the plan, the controller's status (how a bad bench row is looked into).
//   plant      models::Plant flies the newest monitor output; like the simulator, a command
//              older than command_timeout_s cuts the motors.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "models/plant.hpp"
#include "participants/lib/control/control.hpp"
#include "participants/lib/monitor/monitor.hpp"

namespace vlrr::safety {

struct LinkFaults {
  double odom_delay_s = 0.0;          // [s] mocap + ingest + transport latency
  double odom_jitter_s = 0.0;         // [s] extra, uniform in [0, this]
  double proposal_latency_s = 0.0;    // [s] compute + transport of a proposal
  double proposal_jitter_s = 0.0;     // [s] extra, uniform in [0, this]
  double controller_stalls_hz = 0.0;  // [1/s] rate of controller stalls
  double monitor_stalls_hz = 0.0;     // [1/s] rate of monitor stalls
  double stall_min_s = 0.02;          // [s] shortest stall
  double stall_max_s = 0.12;          // [s] longest stall
  std::uint64_t seed = 1;
  bool any() const {
    return odom_delay_s > 0 || odom_jitter_s > 0 || proposal_latency_s > 0 || proposal_jitter_s > 0 ||
           controller_stalls_hz > 0 || monitor_stalls_hz > 0;
  }
};

// The faults measured on this 2-core machine with a whole lab (all participants, a
// discovery server, a packet delayer) on it: odometry 2-12 ms late, solves that take
// 5-30 ms of wall time, stalls of 20-120 ms a few times a second.
LinkFaults loaded_machine_faults(std::uint64_t seed);

struct GatedOptions {
  double step_s = 0.001;            // [s] simulation step
  double odom_rate_hz = 200.0;      // [Hz] mocap
  double control_rate_hz = 100.0;   // [Hz] controller loop
  double output_period_s = 0.01;    // [s] the monitor ticks at least this often
  double predict_ahead_s = 0.005;   // [s] controller latency compensation (ControllerNodeParams)
  double max_prediction_s = 0.05;   // [s]
  double command_timeout_s = 0.2;   // [s] the plant cuts its motors on older commands
  double timeout_s = 30.0;          // [s] plant time
  std::uint64_t plant_seed = 1;
  models::PlantParams plant;
  LinkFaults faults;
};

struct GatedResult {
  bool completed = false;
  double flight_s = 0.0;  // [s] to the last target (timeout if not completed)
  int targets_reached = 0;
  int targets_total = 0;
  double min_clearance_m = 0.0;  // [m] the plant's (+inf: no obstacles)
  int collisions = 0;
  int keep_out_entries = 0;       // entries into the monitor's keep-out (radius + vehicle + margin)
  std::uint64_t proposals = 0;
  std::uint64_t vetoes = 0;
  std::uint64_t fallback_ticks = 0;
  int brake_episodes = 0;         // PASS -> BRAKE transitions
  double max_brake_climb_m = 0.0; // [m] highest rise above the altitude at a brake's start, during it
  double max_z_m = 0.0;           // [m]
  int motor_cuts = 0;             // steps the plant cut its motors (command too old)
  int controller_stalls = 0;
  int monitor_stalls = 0;
  std::map<std::string, int> veto_reasons;  // reason text -> vetoed ticks
  // The first veto (what to look at first when a controller draws vetoes): plant time,
  // reasons and the true state then; t < 0 when there was none.
  double first_veto_s = -1.0;
  std::string first_veto_reasons;
  models::State first_veto_x = models::State::Zero();
};

// Flies `controller` through a monitor with safety params `sp` (geofence, obstacles from
// the mission) from x0 until every target is reached or timeout.
GatedResult fly_gated(control::Controller& controller, const control::Mission& mission, const models::State& x0,
                      const models::VehicleParams& vehicle, const SafetyParams& sp, const GatedOptions& options = {});

}  // namespace vlrr::safety
