// vlrr: the stack's one CLI, with git-style subcommands (ARCHITECTURE.md, "Commands users run").
#include "participants/cli/commands.hpp"
#include "participants/lib/base/memory.hpp"

int main(int argc, char** argv) {
  vlrr::Shutdown shutdown;  // first: SIGINT/SIGTERM handled from here on, on any thread
  vlrr::keep_heap_mapped();  // photos and solves reuse mapped pages (memory.hpp)
  vlrr::init_logging("vlrr", "warn");
  CLI::App app("VLRR stack: vision-language informed NMPC for rapid UAV response, on Fast DDS", "vlrr");
  app.require_subcommand(1);
  vlrr::cli::Context ctx{shutdown};
  vlrr::cli::add_topic_commands(app, ctx);
  vlrr::cli::add_qos_commands(app, ctx);
  vlrr::cli::add_model_commands(app, ctx);
  vlrr::cli::add_perception_commands(app, ctx);
  vlrr::cli::add_bench_commands(app, ctx);
  vlrr::cli::add_mission_commands(app, ctx);
  vlrr::cli::add_plan_command(app, ctx);
  vlrr::cli::add_deploy_commands(app, ctx);
  vlrr::cli::add_bag_commands(app, ctx);
  vlrr::cli::add_security_commands(app, ctx);
  vlrr::cli::add_msgs_commands(app, ctx);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  return ctx.exit_code;
}
