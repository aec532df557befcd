// vlrr topic list | echo | pub | registry: DDS introspection as the ROS 2 CLI does it,
// for every type of idl/ (decoded at run time from the IDL text, not per-type code).
#include <condition_variable>
#include <deque>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <set>
#include <thread>

#include "participants/cli/commands.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/dds/raw_type.hpp"
#include "participants/lib/base/topics.hpp"

namespace vlrr::cli {

namespace {

struct TopicArgs {
  CommonOptions common;
  std::string name;
  std::string type;  // pkg/msg/Name, for topics outside the registry
  double wait_s = 2.5;
  int count = 0;         // echo: stop after this many; 0: until stopped
  double timeout_s = 0;  // echo: give up after this long without a sample; 0: never
  bool no_arr = false;
  bool show_types = false, verbose = false;
  std::string value = "{}";
  double rate_hz = 1.0;
  int times = 0;  // pub: samples to send; 0: until stopped
  bool once = false;
};

void add_dds_options(CLI::App* c, TopicArgs& a) {
  c->add_option("--qos", a.common.qos_file, "Fast DDS participant profile XML (default: qos/default.xml)");
  c->add_option("--domain", a.common.domain, "DDS domain id (default: $ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
  add_security_options(c, a.common);
}

// The topic as the registry knows it, or as discovery reports it, or as --type names it.
topics::TopicSpec resolve(const TopicArgs& a, dds::Discovery& disc, Shutdown& sd) {
  if (auto t = topics::find(a.name)) return *t;
  topics::TopicSpec spec{a.name, a.type, "best_effort", 0, "?", {}};
  if (spec.ros_type.empty()) {
    const std::string dds_name = topics::dds_topic_name(a.name);
    const double end = monotonic_s() + a.wait_s;
    while (monotonic_s() < end && !sd.requested()) {
      const auto ws = disc.writers_of(dds_name);
      if (!ws.empty()) {
        spec.ros_type = topics::ros_type_name(ws.front().type);
        if (spec.ros_type.empty()) spec.ros_type = ws.front().type;
        spec.profile = ws.front().reliable ? (ws.front().transient_local ? "reliable_transient_local" : "reliable_volatile")
                                           : "best_effort";
        break;
      }
      sd.wait_for(0.05);
    }
    if (spec.ros_type.empty())
      throw ConfigError("topic " + a.name + " is not in the registry and no writer of it was seen in " +
                        std::to_string(a.wait_s) + " s; give its type with --type pkg/msg/Name");
  }
  return spec;
}

int do_list(TopicArgs& a, Shutdown& sd) {
  dds::Discovery disc;
  dds::Participant p("vlrr_cli", a.common.qos(), &disc);
  sd.wait_for(a.wait_s);
  std::map<std::string, std::set<std::string>> seen;  // ros name -> types
  std::map<std::string, std::vector<dds::DiscoveredWriter>> detail;
  for (const auto& w : disc.writers()) {
    const std::string ros = topics::ros_topic_name(w.topic);
    if (ros.empty()) continue;  // not a ROS topic (ros_discovery_info, ...)
    const std::string type = topics::ros_type_name(w.type);
    seen[ros].insert(type.empty() ? w.type : type);
    detail[ros].push_back(w);
  }
  for (const auto& [name, types] : seen) {
    std::cout << name;
    if (a.show_types || a.verbose) {
      std::cout << " [";
      bool first = true;
      for (const auto& t : types) std::cout << (first ? "" : ", ") << t, first = false;
      std::cout << "]";
    }
    std::cout << "\n";
    if (a.verbose) {
      for (const auto& w : detail[name]) {
        std::cout << "    writer: " << (w.reliable ? "RELIABLE" : "BEST_EFFORT") << ", "
                  << (w.transient_local ? "TRANSIENT_LOCAL" : "VOLATILE");
        if (w.deadline_ns >= 0) std::cout << ", deadline " << w.deadline_ns / 1e6 << " ms";
        std::cout << "\n";
      }
    }
  }
  return 0;
}

int do_registry() {
  std::cout << std::left << std::setw(26) << "name" << std::setw(36) << "type" << std::setw(26) << "profile"
            << std::setw(8) << "rate" << "writer\n";
  for (const auto& t : topics::all("<body>"))
    std::cout << std::setw(26) << t.ros_name << std::setw(36) << t.ros_type << std::setw(26) << t.profile
              << std::setw(8) << t.rate_hz << t.writer << "\n";
  return 0;
}

int do_echo(TopicArgs& a, Shutdown& sd) {
  // What the reader callback touches is declared before the participant, so it outlives it.
  std::mutex m;
  std::condition_variable cv;
  std::deque<std::vector<uint8_t>> queue;
  dds::Discovery disc;
  dds::Participant p("vlrr_cli", a.common.qos(), &disc);
  const topics::TopicSpec spec = resolve(a, disc, sd);
  const std::string dds_type = topics::dds_type_name(spec.ros_type);
  const idl::Schema& schema = idl::Schema::builtin();
  const bool known = schema.find(dds_type) != nullptr;

  p.raw_reader(spec, [&](const dds::RawSample& sample, const dds::SampleMeta&) {
    {
      std::lock_guard<std::mutex> l(m);
      if (queue.size() < 1000) queue.push_back(sample.bytes);
    }
    cv.notify_one();
  });

  int printed = 0;
  double last = monotonic_s();
  while (!sd.requested() && (a.count == 0 || printed < a.count)) {
    std::vector<uint8_t> bytes;
    {
      std::unique_lock<std::mutex> l(m);
      cv.wait_for(l, std::chrono::milliseconds(50), [&] { return !queue.empty(); });
      if (queue.empty()) {
        if (a.timeout_s > 0 && monotonic_s() - last > a.timeout_s) {
          std::cerr << "vlrr topic echo: no sample on " << a.name << " within " << a.timeout_s << " s\n";
          return 1;
        }
        continue;
      }
      bytes = std::move(queue.front());
      queue.pop_front();
    }
    last = monotonic_s();
    if (known) {
      try {
        std::cout << idl::to_yaml_text(schema.decode(dds_type, bytes.data(), bytes.size(), a.no_arr ? 16 : 0))
                  << "\n---" << std::endl;
      } catch (const idl::IdlError& e) {
        std::cout << "# undecodable sample (" << bytes.size() << " bytes): " << e.what() << "\n---" << std::endl;
      }
    } else {
      std::cout << "# " << bytes.size() << " bytes of " << spec.ros_type << " (type not in idl/)\n---" << std::endl;
    }
    ++printed;
    if (!std::cout) return 0;  // stdout closed (e.g. piped into head): nothing more to print to
  }
  return 0;
}

int do_pub(TopicArgs& a, Shutdown& sd) {
  dds::Discovery disc;
  dds::Participant p("vlrr_cli", a.common.qos(), topics::find(a.name) ? nullptr : &disc);
  if (!topics::find(a.name) && a.type.empty())
    throw ConfigError("topic " + a.name + " is not in the registry; give its type with --type pkg/msg/Name");
  const topics::TopicSpec spec = resolve(a, disc, sd);
  const std::string dds_type = topics::dds_type_name(spec.ros_type);
  dds::RawSample sample;
  try {
    sample.bytes = idl::Schema::builtin().encode(dds_type, YAML::Load(a.value));
  } catch (const YAML::Exception& e) {
    throw ConfigError("the value is not valid YAML: " + std::string(e.what()));
  } catch (const idl::IdlError& e) {
    throw ConfigError(std::string("the value does not fit ") + spec.ros_type + ": " + e.what());
  }
  auto& w = p.raw_writer(spec);
  const int times = a.once ? 1 : a.times;
  // Give readers a moment to match, so that counted publications reach someone.
  if (times > 0) w.wait_for_matched(1, a.wait_s);
  for (int sent = 0; !sd.requested() && (times == 0 || sent < times); ++sent) {
    if (!w.write(sample)) std::cerr << "vlrr topic pub: write refused\n";
    std::cout << "publishing #" << sent + 1 << std::endl;
    if (times == 0 || sent + 1 < times) sd.wait_for(1.0 / a.rate_hz);
  }
  if (times > 0) sd.wait_for(0.2);  // let reliable samples be acknowledged before leaving
  return 0;
}

}  // namespace

void add_topic_commands(CLI::App& app, Context& ctx) {
  auto args = std::make_shared<TopicArgs>();
  CLI::App* topic = app.add_subcommand("topic", "DDS topics: list, echo, pub, registry");
  topic->require_subcommand(1);

  CLI::App* list = topic->add_subcommand("list", "topics with writers on the bus (ROS names)");
  add_dds_options(list, *args);
  list->add_flag("-t,--show-types", args->show_types, "print each topic's type");
  list->add_flag("-v,--verbose", args->verbose, "print each writer's QoS");
  list->add_option("--wait", args->wait_s, "seconds to listen for discovery")->check(CLI::Range(0.0, 60.0));
  list->callback([&ctx, args] { guarded(ctx, "vlrr", [&] { return do_list(*args, ctx.shutdown); }); });

  CLI::App* reg = topic->add_subcommand("registry", "the topic registry: name, type, QoS profile, rate, writer");
  reg->callback([&ctx] { guarded(ctx, "vlrr", [] { return do_registry(); }); });

  CLI::App* echo = topic->add_subcommand("echo", "print samples of a topic as YAML, as `ros2 topic echo` does");
  echo->add_option("name", args->name, "ROS topic name, e.g. /vlrr/odom")->required();
  add_dds_options(echo, *args);
  echo->add_option("--type", args->type, "pkg/msg/Name, for a topic outside the registry");
  echo->add_option("--count", args->count, "stop after this many samples")->check(CLI::NonNegativeNumber);
  echo->add_flag("--once", [args](int64_t) { args->count = 1; }, "print one sample and stop");
  echo->add_option("--timeout", args->timeout_s, "exit 1 after this many seconds without a sample")
      ->check(CLI::NonNegativeNumber);
  echo->add_option("--wait", args->wait_s, "seconds to wait for discovery of an unknown topic's type");
  echo->add_flag("--no-arr", args->no_arr, "print sequences longer than 16 as their length");
  echo->callback([&ctx, args] { guarded(ctx, "vlrr", [&] { return do_echo(*args, ctx.shutdown); }); });

  CLI::App* pub = topic->add_subcommand("pub", "publish a sample given as YAML, as `ros2 topic pub` does");
  pub->add_option("name", args->name, "ROS topic name")->required();
  pub->add_option("value", args->value, "the sample as YAML (absent fields: zero)");
  add_dds_options(pub, *args);
  pub->add_option("--type", args->type, "pkg/msg/Name, for a topic outside the registry");
  pub->add_option("-r,--rate", args->rate_hz, "samples per second")->check(CLI::Range(0.001, 10000.0));
  pub->add_option("-t,--times", args->times, "samples to send, then exit (0: until stopped)")
      ->check(CLI::NonNegativeNumber);
  pub->add_flag("-1,--once", args->once, "send one sample, then exit");
  pub->add_option("--wait", args->wait_s, "seconds to wait for a reader before a counted publication");
  pub->callback([&ctx, args] { guarded(ctx, "vlrr", [&] { return do_pub(*args, ctx.shutdown); }); });
}

}  // namespace vlrr::cli
