// vlrr mission run: the main job (participants/cli/mission.hpp).
#include <iostream>

#include "participants/cli/commands.hpp"
#include "participants/cli/mission.hpp"

namespace vlrr::cli {

void add_mission_commands(CLI::App& app, Context& ctx) {
  auto opt = std::make_shared<mission::MissionOptions>();
  auto json = std::make_shared<bool>(false);
  CLI::App* mis = app.add_subcommand("mission", "fly a mission end to end over DDS");
  mis->require_subcommand(1);
  add_mission_submit_command(mis, ctx);
  add_operator_commands(mis, ctx);
  CLI::App* run = mis->add_subcommand(
      "run", "render (or load) the scene's photo, start every participant as its own process, fly, report");
  run->add_option("--scene", opt->scene_path, "scene file (scenes/*.yaml)")->required();
  run->add_option("--image", opt->image_path, "the operator's photo (default: the scene rendered)");
  run->add_option("--command", opt->command, "the operator's sentence (default: the scene's)");
  run->add_option("--controller", opt->controller, "nmpc | autopilot")->check(CLI::IsMember({"nmpc", "autopilot"}));
  run->add_option("--preset", opt->preset,
                  "NMPC preset: fast (the default: time-optimal trajectory, tracked and certified) | paper (the seed's "
                  "point-to-point formulation) | default")
      ->check(CLI::IsMember({"paper", "default", "fast"}));
  run->add_option("--out", opt->out_dir, "folder for photo, detection, plots, CSV, logs, configs, result.json");
  run->add_option("--qos", opt->qos_file, "participant profile XML (default qos/local.xml)");
  run->add_option("--domain", opt->domain, "DDS domain (default $ROS_DOMAIN_ID or 0)");
  run->add_option("--keystore", opt->keystore,
                  "DDS-Security keystore (vlrr security create-keystore DIR --all): every participant uses its enclave");
  run->add_option("--timeout", opt->timeout_s, "flight timeout after the plan [s]");
  run->add_option("--seed", opt->seed, "render and simulator noise seed");
  run->add_option("--config-dir", opt->extra_config_dir, "folder of <participant>.yaml merged into each config");
  run->add_flag("--json", *json, "print the result as one JSON object on stdout");
  run->add_flag("--no-plots", [opt](std::int64_t) { opt->plots = false; }, "skip the PNG plots");
  run->add_flag("--px4", opt->px4,
                "fly through vlrr-px4-bridge to a PX4-protocol vehicle in the loop (the simulator speaks PX4 v1.15's "
                "uXRCE-DDS side)");
  run->add_flag("--viz", opt->viz, "also start vlrr-viz: /tf, the flown trail and the photo for rviz2 (rviz/vlrr.rviz)");
  run->add_flag("--foxglove", [opt](int64_t) { if (opt->foxglove_port < 0) opt->foxglove_port = 8765; },
                "also start vlrr-foxglove-bridge: every topic live for Foxglove / Lichtblick on ws://localhost:8765");
  run->add_option("--foxglove-port", opt->foxglove_port, "the bridge's port (implies --foxglove; 0: any free port)")
      ->check(CLI::Range(0, 65535));
  run->add_option("--deadman", opt->deadman_s,
                  "the monitor's dead-man: this launcher's heartbeat (5 Hz) missing this many seconds holds, "
                  "5 s more lands (0: off)")
      ->check(CLI::NonNegativeNumber);
  run->add_flag("--realtime", opt->realtime,
                "the safety monitor, mocap ingest, simulator and controller on SCHED_FIFO (root or CAP_SYS_NICE), "
                "so a loaded machine (a parallel build) does not delay them");
  run->add_flag("--quiet", [opt](std::int64_t) { opt->progress = false; }, "no progress lines on stderr");
  run->callback([&ctx, opt, json] {
    guarded(ctx, "vlrr mission run", [&] {
      const mission::MissionResult r = mission::run_mission(*opt, ctx.shutdown);
      if (*json)
        std::cout << mission::to_json(r).dump() << std::endl;
      else
        std::cout << mission::result_table(r);
      return r.success ? 0 : (ctx.shutdown.requested() ? 130 : 1);
    });
  });
}

}  // namespace vlrr::cli
