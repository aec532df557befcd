// vlrr qos check FILE: is this participant profile file usable with the registry?
#include <iostream>

#include "participants/cli/commands.hpp"
#include "participants/lib/dds/dds.hpp"

namespace vlrr::cli {

void add_qos_commands(CLI::App& app, Context& ctx) {
  auto file = std::make_shared<std::string>();
  CLI::App* qos = app.add_subcommand("qos", "QoS profile files");
  qos->require_subcommand(1);
  CLI::App* check = qos->add_subcommand("check", "load a participant profile file with qos/topics.xml and check "
                                                  "that every registry topic's profile exists");
  check->add_option("file", *file, "participant profile XML (e.g. qos/lab_unicast.xml)")->required();
  check->callback([&ctx, file] {
    const auto problems = dds::check_profiles(*file);
    for (const auto& p : problems) std::cerr << "vlrr qos check: " << p << "\n";
    if (problems.empty()) std::cout << *file << ": ok (vlrr_participant and " << topics::profiles().size()
                                    << " topic profiles)\n";
    ctx.exit_code = problems.empty() ? 0 : 1;
  });
}

}  // namespace vlrr::cli
