// vlrr security create-keystore | add-enclave | add-enclaves | list-enclaves | check: an
// SROS2-layout DDS-Security keystore for the stack (participants/lib/security/keystore.hpp),
// as `ros2 security` makes one, with permissions from the topic registry.
//
// Exit codes: 0 done, 2 bad input (an existing keystore, an unknown enclave, a folder that
// cannot be written, an enclave that does not check), 1 another failure.
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "participants/cli/commands.hpp"
#include "participants/lib/security/documents.hpp"
#include "participants/lib/security/keystore.hpp"

namespace vlrr::cli {

namespace {

using security::KeystoreError;

int do_check(const std::string& keystore, const std::vector<std::string>& enclaves) {
  const auto names = enclaves.empty() ? security::list_enclaves(keystore) : enclaves;
  int bad = 0;
  for (const auto& name : names) {
    std::string path;
    try {
      path = security::enclave_path(name);
    } catch (const std::invalid_argument& e) {
      throw KeystoreError(e.what());
    }
    const auto problems = security::check_enclave(security::enclave_dir(keystore, path));
    std::cout << path << ": " << (problems.empty() ? "ok" : "BAD") << "\n";
    for (const auto& p : problems) std::cout << "  " << p << "\n";
    bad += problems.empty() ? 0 : 1;
  }
  return bad == 0 ? 0 : 2;
}

}  // namespace

void add_security_options(CLI::App* c, CommonOptions& o) {
  c->add_option("--keystore", o.keystore,
                "DDS-Security keystore (default: $ROS_SECURITY_KEYSTORE when $ROS_SECURITY_ENABLE=true)");
  c->add_option("--enclave", o.enclave, "enclave in the keystore (default: /vlrr/tools)");
}

void add_security_commands(CLI::App& app, Context& ctx) {
  CLI::App* sec = app.add_subcommand("security", "DDS-Security keystore (SROS2 layout): CAs, enclaves, permissions");
  sec->require_subcommand(1);

  auto dir = std::make_shared<std::string>();
  auto names = std::make_shared<std::vector<std::string>>();
  auto all = std::make_shared<bool>(false);
  auto json = std::make_shared<bool>(false);

  CLI::App* create = sec->add_subcommand("create-keystore", "new keystore: identity CA, permissions CA, governance");
  create->add_option("DIR", *dir, "keystore folder (must not exist or be empty)")->required();
  create->add_flag("--all", *all, "also add an enclave for every stack participant");
  create->callback([&ctx, dir, all] {
    guarded<KeystoreError>(ctx, "vlrr security create-keystore", [&] {
      security::create_keystore(*dir);
      std::cout << "keystore " << *dir << " created\n";
      if (*all)
        for (const auto& e : security::add_stack_enclaves(*dir)) std::cout << "enclave " << e << " added\n";
      return 0;
    });
  });

  CLI::App* add = sec->add_subcommand("add-enclave", "add enclaves: certificate, key and least-privilege permissions");
  add->add_option("DIR", *dir, "keystore folder")->required();
  add->add_option("NAME", *names, "enclave: a participant name (nmpc) or an enclave path (/vlrr/nmpc)")->required();
  add->callback([&ctx, dir, names] {
    guarded<KeystoreError>(ctx, "vlrr security add-enclave", [&] {
      for (const auto& n : *names) std::cout << "enclave " << security::add_enclave(*dir, n) << " added\n";
      return 0;
    });
  });

  CLI::App* adds = sec->add_subcommand("add-enclaves", "add /vlrr/<name> for every stack participant not yet there");
  adds->add_option("DIR", *dir, "keystore folder")->required();
  adds->callback([&ctx, dir] {
    guarded<KeystoreError>(ctx, "vlrr security add-enclaves", [&] {
      for (const auto& e : security::add_stack_enclaves(*dir)) std::cout << "enclave " << e << " added\n";
      return 0;
    });
  });

  CLI::App* list = sec->add_subcommand("list-enclaves", "the keystore's enclaves");
  list->add_option("DIR", *dir, "keystore folder")->required();
  list->add_flag("--json", *json, "print a JSON array");
  list->callback([&ctx, dir, json] {
    guarded<KeystoreError>(ctx, "vlrr security list-enclaves", [&] {
      const auto enclaves = security::list_enclaves(*dir);
      if (*json) {
        std::cout << nlohmann::json(enclaves).dump() << "\n";
      } else {
        for (const auto& e : enclaves) {
          const auto kind = security::find_enclave_kind(security::enclave_name(e));
          std::cout << e << (kind ? "  " + kind->what : "") << "\n";
        }
      }
      return 0;
    });
  });

  CLI::App* check = sec->add_subcommand(
      "check", "verify enclaves: certificate chain, key, signed governance and permissions (exit 2 if any is bad)");
  check->add_option("DIR", *dir, "keystore folder")->required();
  check->add_option("NAME", *names, "enclaves to check (default: all)");
  check->callback([&ctx, dir, names] {
    guarded<KeystoreError>(ctx, "vlrr security check", [&] { return do_check(*dir, *names); });
  });
}

}  // namespace vlrr::cli
