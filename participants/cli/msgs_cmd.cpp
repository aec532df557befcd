// vlrr msgs export | show | samples: the ROS 2 .msg form of the stack's types, generated
// from idl/ (participants/lib/base/ros_msg.hpp). `export` writes what a ROS 2 interface
// package builds (ros2/vlrr_msgs runs it); `show --full` prints the definition rosbag2 and
// Foxglove carry; `samples` writes, per type, that definition, one CDR sample (the bytes the
// stack puts on the wire for it) and its field values as JSON, for tests that decode them
// with the ecosystem's own readers.
//
// Exit codes: 0 done, 2 bad input (an unknown type or package), 1 a file that cannot be written.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "participants/cli/commands.hpp"
#include "participants/lib/base/config.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/ros_msg.hpp"

namespace vlrr::cli {

namespace {

namespace fs = std::filesystem;

// "vlrr_msgs/msg/MissionPlan", "vlrr_msgs/MissionPlan" or the DDS name, to the DDS name.
std::string dds_name_of(const std::string& type) {
  if (type.find("::") != std::string::npos) return type;
  const auto slash = type.find('/');
  if (slash == std::string::npos) throw ConfigError("type '" + type + "': expected pkg/msg/Name or pkg/Name");
  const std::string pkg = type.substr(0, slash);
  std::string name = type.substr(type.rfind('/') + 1);
  return pkg + "::msg::dds_::" + name + "_";
}

void write_file(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

// A YAML value of an IDL type as typed JSON: numbers as numbers, 64-bit integers as decimal
// strings (JSON readers hold 53 bits), booleans, strings, lists and objects.
nlohmann::json typed_json(const idl::Schema& schema, const idl::Type& t, const YAML::Node& v) {
  using K = idl::Type::Kind;
  using P = idl::Prim;
  switch (t.kind) {
    case K::Primitive:
      switch (t.prim) {
        case P::Bool: return v.as<bool>();
        case P::String:
        case P::Char: return v.as<std::string>();
        case P::Float:
        case P::Double: return v.as<double>();
        case P::Int64: return std::to_string(v.as<long long>());
        case P::UInt64: return std::to_string(v.as<unsigned long long>());
        case P::Int8:
        case P::Int16:
        case P::Int32: return v.as<long long>();
        default: return v.as<unsigned long long>();
      }
    case K::Struct: {
      const idl::Struct* s = schema.find(t.struct_name);
      if (!s) throw idl::IdlError("no IDL struct " + t.struct_name);
      nlohmann::json o = nlohmann::json::object();
      for (const auto& f : s->fields) o[f.name] = typed_json(schema, f.type, v[f.name]);
      return o;
    }
    case K::Sequence:
    case K::Array: {
      nlohmann::json a = nlohmann::json::array();
      for (const auto& e : v) a.push_back(typed_json(schema, *t.element, e));
      return a;
    }
  }
  return nullptr;
}

int do_export(const std::string& out, const std::string& package) {
  const idl::Schema& schema = idl::Schema::builtin();
  const std::vector<std::string> types = idl::package_types(schema, package);
  if (types.empty()) throw ConfigError("--package: no IDL type in package '" + package + "'");
  fs::create_directories(fs::path(out) / "msg");
  for (const std::string& t : types) {
    const std::string ref = idl::msg_reference(t);
    write_file(fs::path(out) / "msg" / (ref.substr(ref.find('/') + 1) + ".msg"), idl::ros_msg_text(schema, t));
  }
  std::cerr << "vlrr msgs export: " << types.size() << " types of " << package << " in " << out << "/msg" << std::endl;
  return 0;
}

int do_samples(const std::string& out, const std::string& package, uint32_t seed) {
  const idl::Schema& schema = idl::Schema::builtin();
  const std::vector<std::string> types = idl::package_types(schema, package);
  if (types.empty()) throw ConfigError("--package: no IDL type in package '" + package + "'");
  fs::create_directories(out);
  nlohmann::json index = nlohmann::json::array();
  for (const std::string& t : types) {
    const std::string ref = idl::msg_reference(t);
    const std::string name = ref.substr(ref.find('/') + 1);
    const YAML::Node value = schema.example(t, seed, 3);
    const std::vector<uint8_t> cdr = schema.encode(t, value);
    write_file(fs::path(out) / (name + ".msgdef"), idl::ros_msg_definition(schema, t));
    write_file(fs::path(out) / (name + ".cdr"), std::string(cdr.begin(), cdr.end()));
    idl::Type root;
    root.kind = idl::Type::Kind::Struct;
    root.struct_name = t;
    write_file(fs::path(out) / (name + ".json"), typed_json(schema, root, value).dump(2) + "\n");
    index.push_back({{"type", package + "/msg/" + name}, {"name", name}});
  }
  write_file(fs::path(out) / "index.json", index.dump(2) + "\n");
  std::cerr << "vlrr msgs samples: " << types.size() << " types of " << package << " in " << out << std::endl;
  return 0;
}

}  // namespace

void add_msgs_commands(CLI::App& app, Context& ctx) {
  CLI::App* msgs = app.add_subcommand("msgs", "the ROS 2 .msg form of the stack's types, generated from idl/");
  msgs->require_subcommand(1);

  auto ea = std::make_shared<std::pair<std::string, std::string>>("", "vlrr_msgs");
  CLI::App* ex = msgs->add_subcommand("export", "write DIR/msg/<Name>.msg for every type of a package (rosidl's input)");
  ex->add_option("--out", ea->first, "folder to write msg/ into")->required();
  ex->add_option("--package", ea->second, "package")->capture_default_str();
  ex->callback([&ctx, ea] { guarded(ctx, "vlrr msgs export", [&] { return do_export(ea->first, ea->second); }); });

  struct ShowArgs {
    std::string type;
    bool full = false;
  };
  auto sa = std::make_shared<ShowArgs>();
  CLI::App* show = msgs->add_subcommand("show", "print a type's .msg text");
  show->add_option("type", sa->type, "pkg/msg/Name, pkg/Name or the DDS name")->required();
  show->add_flag("--full", sa->full, "with every type it uses, as rosbag2 and MCAP (ros2msg) carry it");
  show->callback([&ctx, sa] {
    guarded(ctx, "vlrr msgs show", [&] {
      const idl::Schema& schema = idl::Schema::builtin();
      const std::string t = dds_name_of(sa->type);
      if (!schema.find(t)) throw ConfigError("type '" + sa->type + "': not in idl/");
      std::cout << (sa->full ? idl::ros_msg_definition(schema, t) : idl::ros_msg_text(schema, t)) << std::flush;
      return 0;
    });
  });

  struct SampleArgs {
    std::string out, package = "vlrr_msgs";
    uint32_t seed = 1;
  };
  auto pa = std::make_shared<SampleArgs>();
  CLI::App* samples = msgs->add_subcommand(
      "samples", "per type of a package: <Name>.msgdef (full definition), <Name>.cdr (one sample), <Name>.json (its values)");
  samples->add_option("--out", pa->out, "folder to write into")->required();
  samples->add_option("--package", pa->package, "package")->capture_default_str();
  samples->add_option("--seed", pa->seed, "seed of the sample values")->capture_default_str();
  samples->callback([&ctx, pa] { guarded(ctx, "vlrr msgs samples", [&] { return do_samples(pa->out, pa->package, pa->seed); }); });
}

}  // namespace vlrr::cli
