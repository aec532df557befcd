// vlrr bag record | info | play | bench: rosbag2-compatible recording and playback of any topic of
// any type, as raw CDR. The format and the record/play cores are participants/lib/bag (no
// DDS); the DDS entities (raw readers matching what each writer offers, raw writers with
// each topic's recorded QoS, /clock) are participants/lib/dds/bag_node. This file parses
// flags, opens the bag and runs the loops.
//
// Exit codes: 0 done, 2 bad input (flags, topic names), 1 another failure (a bag that
// cannot be written or read: the message names the path). `bench` measures the recorder
// (a child process) under a synthetic load: messages sent vs recorded, and its CPU.
#include <nlohmann/json.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <thread>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "participants/lib/bag/player.hpp"
#include "participants/lib/bag/qos_yaml.hpp"
#include "participants/lib/bag/reader.hpp"
#include "participants/lib/bag/recorder.hpp"
#include "participants/lib/bag/writer.hpp"
#include "participants/cli/commands.hpp"
#include "participants/cli/synthetic_load.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/config.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/ros_msg.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/dds/raw_type.hpp"
#include "participants/lib/dds/bag_node.hpp"
#include "participants/lib/base/topics.hpp"

namespace vlrr::cli {

namespace {

struct RecordArgs {
  CommonOptions common;
  std::string output;
  bool all = false;
  std::vector<std::string> topics;
  uint64_t max_bag_size = 0;
  double max_bag_duration_s = 0;
  std::string storage = "sqlite3";
  std::string chunk_compression = "zstd";
};

std::string fs_stem(const std::string& dir) { return std::filesystem::path(dir).filename().string(); }

std::string default_bag_name() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "rosbag2_%Y_%m_%d-%H_%M_%S");
  return s.str();
}

int do_record(RecordArgs& a, Shutdown& sd) {
  if (a.all == !a.topics.empty()) throw ConfigError("give either --all or the topic names to record");
  for (const auto& t : a.topics)
    if (t.empty() || t[0] != '/') throw ConfigError("topic '" + t + "': expected a ROS name such as /vlrr/odom");
  bag::WriterOptions wo;
  wo.uri = a.output.empty() ? default_bag_name() : a.output;
  wo.max_bagfile_size = a.max_bag_size;
  wo.max_bagfile_duration_ns = static_cast<int64_t>(std::llround(a.max_bag_duration_s * 1e9));
  wo.storage = a.storage;
  wo.mcap_compression = a.chunk_compression;
  bag::Recorder rec(wo);  // the bag exists (or the error names the path) before DDS starts
  {
    dds::Discovery disc;
    dds::Participant p("vlrr_bag_record", a.common.qos(), &disc);
    dds::BagRecorderNode node(p, disc, rec, a.all, std::set<std::string>(a.topics.begin(), a.topics.end()));
    std::cerr << "vlrr bag record: recording to " << rec.uri() << " (" << (a.all ? "all topics" : "selected topics")
              << "); Ctrl-C stops" << std::endl;
    while (!sd.requested() && rec.error().empty()) {
      node.poll();
      sd.wait_for(0.1);
    }
  }  // readers gone: nothing more arrives
  const std::string failure = rec.error();
  try {
    rec.stop();
  } catch (const std::exception& e) {
    std::cerr << "vlrr bag record: " << e.what() << std::endl;
    return 1;
  }
  const auto st = rec.stats();
  const auto md = rec.metadata();
  std::cerr << "vlrr bag record: " << st.written << " messages on " << md.topics.size() << " topics in " << rec.uri()
            << " (" << md.files.size() << " file" << (md.files.size() == 1 ? "" : "s") << "; received " << st.received
            << ", dropped " << st.dropped << ")" << std::endl;
  return failure.empty() ? 0 : 1;
}

// ------------------------------------------------------------------ convert

struct ConvertArgs {
  std::string input, output;
  std::string storage = "mcap";
  std::string chunk_compression = "zstd";
};

// Every message of one bag into a new one of the given storage, byte for byte, with the
// topics' types, QoS and message definitions (the input's own, else idl/'s).
int do_convert(const ConvertArgs& a) {
  bag::Reader r(a.input);
  bag::WriterOptions wo;
  wo.uri = a.output;
  wo.storage = a.storage;
  wo.mcap_compression = a.chunk_compression;
  if (!r.metadata().ros_distro.empty()) wo.ros_distro = r.metadata().ros_distro;
  bag::Writer w(wo);
  std::vector<std::size_t> index;
  std::size_t without_definition = 0;
  for (auto t : r.topics()) {
    if (t.message_definition.empty())
      t.message_definition = idl::known_definition(idl::Schema::builtin(), topics::dds_type_name(bag::canonical_type(t.type)));
    if (t.message_definition.empty()) ++without_definition;
    index.push_back(w.add_topic(t));
  }
  bag::BagMessage m;
  uint64_t n = 0;
  r.open();
  while (r.next(m)) {
    w.write(index[m.topic], m.timestamp_ns, m.data);
    ++n;
  }
  w.close();
  std::cerr << "vlrr bag convert: " << n << " messages on " << r.topics().size() << " topics from " << a.input << " to "
            << w.uri() << " (" << a.storage << (a.storage == "mcap" ? ", chunks " + a.chunk_compression : std::string())
            << ")";
  if (without_definition > 0) std::cerr << "; " << without_definition << " topic(s) of a type with no known definition";
  std::cerr << std::endl;
  return 0;
}

// ------------------------------------------------------------------ info

std::string human_size(uint64_t b) {
  std::ostringstream s;
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(b);
  int u = 0;
  while (v >= 1024.0 && u < 4) v /= 1024.0, ++u;
  s << std::fixed << std::setprecision(u ? 1 : 0) << v << " " << units[u];
  return s.str();
}

std::string human_time(int64_t ns) {
  const std::time_t sec = static_cast<std::time_t>(ns / 1000000000LL);
  std::tm tm{};
  localtime_r(&sec, &tm);
  std::ostringstream s;
  s << std::put_time(&tm, "%b %e %Y %H:%M:%S") << "." << std::setw(3) << std::setfill('0')
    << (ns % 1000000000LL) / 1000000 << " (" << sec << "." << std::setw(3) << (ns % 1000000000LL) / 1000000 << ")";
  return s.str();
}

int do_info(const std::string& uri, bool json) {
  bag::Reader r(uri);
  const bag::BagMetadata& m = r.metadata();
  const bool empty = m.message_count == 0 || m.starting_time_ns == bag::kNoStartingTime;
  if (json) {
    nlohmann::json j;
    j["uri"] = uri;
    j["version"] = m.version;
    j["storage_identifier"] = m.storage_identifier.empty() ? "sqlite3" : m.storage_identifier;
    j["metadata_file"] = r.has_metadata_file();
    j["size_bytes"] = r.size_bytes();
    j["message_count"] = m.message_count;
    j["starting_time_ns"] = empty ? 0 : m.starting_time_ns;
    j["duration_ns"] = m.duration_ns;
    j["ending_time_ns"] = empty ? 0 : m.starting_time_ns + m.duration_ns;
    nlohmann::json files = nlohmann::json::array();
    for (const auto& f : r.files()) files.push_back(f);
    j["files"] = files;
    nlohmann::json ts = nlohmann::json::array();
    for (const auto& t : r.topics())
      ts.push_back({{"name", t.name}, {"type", t.type}, {"serialization_format", t.serialization_format},
                    {"message_count", t.message_count}, {"offered_qos_profiles", t.offered_qos_profiles}});
    j["topics"] = ts;
    j["warnings"] = r.warnings();
    std::cout << j.dump(2) << std::endl;
    return 0;
  }
  auto row = [](const std::string& k) { return k + std::string(19 - std::min<std::size_t>(18, k.size()), ' '); };
  std::cout << row("Files:");
  for (std::size_t i = 0; i < r.files().size(); ++i)
    std::cout << (i ? std::string(19, ' ') : "") << r.files()[i] << "\n";
  std::cout << row("Bag size:") << human_size(r.size_bytes()) << "\n";
  std::cout << row("Storage id:") << (m.storage_identifier.empty() ? "sqlite3" : m.storage_identifier) << "\n";
  std::cout << row("Duration:") << std::fixed << std::setprecision(3) << static_cast<double>(m.duration_ns) * 1e-9
            << "s\n";
  if (!empty) {
    std::cout << row("Start:") << human_time(m.starting_time_ns) << "\n";
    std::cout << row("End:") << human_time(m.starting_time_ns + m.duration_ns) << "\n";
  }
  std::cout << row("Messages:") << m.message_count << "\n";
  std::cout << row("Topic information:");
  std::size_t width = 0;
  for (const auto& t : r.topics()) width = std::max(width, t.name.size());
  for (std::size_t i = 0; i < r.topics().size(); ++i) {
    const auto& t = r.topics()[i];
    std::cout << (i ? std::string(19, ' ') : "") << "Topic: " << std::left << std::setw(static_cast<int>(width))
              << std::setfill(' ') << t.name << " | Type: " << t.type << " | Count: " << t.message_count
              << " | Serialization Format: " << t.serialization_format << "\n";
  }
  if (r.topics().empty()) std::cout << "\n";
  for (std::size_t i = 0; i < r.warnings().size(); ++i)
    std::cout << (i ? std::string(19, ' ') : row("Warnings:")) << r.warnings()[i] << "\n";
  std::cout << std::flush;
  return 0;
}

// ------------------------------------------------------------------ play

struct PlayArgs {
  CommonOptions common;
  std::string uri;
  double rate = 1.0;
  bool loop = false;
  std::vector<std::string> topics;
  double start_offset_s = 0;
  double delay_s = 0;
  double wait_for_readers_s = 0;
  double clock_hz = 0;  // --clock: publish /clock at this rate; 0: no /clock
};

int do_play(PlayArgs& a, Shutdown& sd) {
  if (!(a.rate > 0.0)) throw ConfigError("--rate: must be > 0");
  bag::Reader reader(a.uri);
  for (const auto& t : a.topics)
    if (std::none_of(reader.topics().begin(), reader.topics().end(), [&](const bag::TopicInfo& x) { return x.name == t; }))
      throw ConfigError("--topics: the bag has no topic " + t);
  bag::PlayOptions po;
  po.rate = a.rate;
  po.loop = a.loop;
  po.start_offset_s = a.start_offset_s;
  dds::Participant p("vlrr_bag_play", a.common.qos());
  dds::BagPlayerNode pubs(p);
  for (std::size_t i = 0; i < reader.topics().size(); ++i) {
    const auto& t = reader.topics()[i];
    if (!a.topics.empty() && std::find(a.topics.begin(), a.topics.end(), t.name) == a.topics.end()) continue;
    if (a.clock_hz > 0 && t.name == topics::clock().ros_name) continue;  // --clock makes its own
    if (t.serialization_format != "cdr") {
      std::cerr << "vlrr bag play: skipping " << t.name << ": serialization '" << t.serialization_format
                << "' (only cdr)" << std::endl;
      continue;
    }
    pubs.add(i, t);
    po.topics.push_back(t.name);
  }
  if (po.topics.empty()) throw ConfigError("nothing to play: no cdr topic selected");
  if (a.clock_hz > 0) {
    bag::Reader first(a.uri);
    first.open(po.topics);
    bag::BagMessage m;
    const int64_t start_ns = first.next(m) ? m.timestamp_ns + static_cast<int64_t>(a.start_offset_s * 1e9) : 0;
    pubs.start_clock(a.clock_hz, start_ns, a.rate);
  }
  if (a.wait_for_readers_s > 0) {
    const auto missing = pubs.wait_for_readers(a.wait_for_readers_s, sd);
    for (const auto& m : missing) std::cerr << "vlrr bag play: no reader of " << m << " yet; playing anyway" << std::endl;
    sd.wait_for(0.1);  // let the readers' side of discovery catch up
  }
  if (a.delay_s > 0) sd.wait_for(a.delay_s);
  if (sd.requested()) return 0;

  const auto t0 = std::chrono::steady_clock::now();
  uint64_t refused = 0;
  const bag::PlayStats st = bag::play(
      reader, po,
      [&](const bag::TopicInfo&, const bag::BagMessage& m) {
        if (!pubs.write(m.topic, m.data)) ++refused;
        pubs.played(m.timestamp_ns);
      },
      [&](int64_t offset_ns) {
        const auto due = t0 + std::chrono::nanoseconds(offset_ns);
        for (;;) {
          const auto left = due - std::chrono::steady_clock::now();
          if (left <= std::chrono::nanoseconds(0)) return !sd.requested();
          if (sd.wait_for(std::chrono::duration<double>(left).count())) return false;
        }
      });
  pubs.wait_for_acknowledgments(2.0);
  std::cerr << "vlrr bag play: published " << st.published << " messages" << (refused ? " (" : "")
            << (refused ? std::to_string(refused) + " refused by DDS)" : "") << std::endl;
  return 0;
}

// ------------------------------------------------------------------ bench

struct BenchArgs {
  CommonOptions common;
  std::string load = "odom-commands";
  double duration_s = 10.0;
  std::size_t seq_len = 20;
  std::string output;
  bool json = false;
  std::string storage = "sqlite3";
  std::string chunk_compression = "zstd";
};

// `vlrr bag record --all` as a child process under a synthetic load published from here at
// exact rates; counts what reached the bag and what the recorder cost.
int do_bench(BenchArgs& a, Shutdown& sd) {
  std::vector<topics::TopicSpec> load;
  if (a.load == "odom-commands") {
    topics::TopicSpec odom = topics::odom(), cmd = topics::control_proposed();
    odom.rate_hz = 100;
    cmd.rate_hz = 100;
    load = {odom, cmd};
  } else {
    load = registry_load();
  }
  if (a.common.qos_file.empty()) a.common.qos_file = dds::qos_dir() + "/local.xml";
  const int domain = a.common.domain >= 0 ? a.common.domain : dds::domain_from_env();
  const std::string dir = a.output.empty() ? "/tmp/vlrr_bag_bench_" + std::to_string(getpid()) : a.output;
  std::vector<std::string> argv = {executable_dir() + "/vlrr", "bag", "record", "--all", "-o", dir,
                                   "--qos", a.common.qos_file, "--domain", std::to_string(domain),
                                   "--storage", a.storage, "--chunk-compression", a.chunk_compression};
  ChildProcess rec(argv, dir + ".out", dir + ".err");
  const std::string stem = fs_stem(dir);
  const std::string first_file = dir + "/" + stem + (a.storage == "mcap" ? "_0.mcap" : "_0.db3");
  const double up_by = monotonic_s() + 20.0;
  while (!std::ifstream(first_file) && rec.running() && monotonic_s() < up_by) sd.wait_for(0.05);
  if (!rec.running()) throw std::runtime_error("the recorder did not start; see " + dir + ".err");

  dds::QosOptions q = a.common.qos();
  q.domain = domain;
  dds::Participant p("vlrr_bag_bench", q);
  SyntheticLoad synthetic(p, load, a.seq_len);
  synthetic.wait_for_matched(1, 20.0, "the recorder");
  sd.wait_for(0.3);

  const double cpu0 = process_cpu_seconds(rec.pid());
  const auto t0 = std::chrono::steady_clock::now();
  synthetic.run(a.duration_s, sd);
  // The recorder's cost over the load and a 0.3 s drain; then every reliable sample is
  // acknowledged (a lagging ack only delays the count, it costs the recorder nothing).
  sd.wait_for(0.3);
  const double cpu1 = process_cpu_seconds(rec.pid());
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  for (auto& s : synthetic.streams()) s.writer->wait_for_acknowledgments(2.0);
  sd.wait_for(0.2);
  rec.signal(SIGINT);
  if (!rec.wait(20.0)) throw std::runtime_error("the recorder did not stop on SIGINT");

  bag::Reader bag_read(dir);
  nlohmann::json j;
  nlohmann::json rows = nlohmann::json::array();
  uint64_t sent = 0, recorded = 0;
  for (const auto& s : synthetic.streams()) {
    uint64_t got = 0;
    for (const auto& t : bag_read.topics())
      if (t.name == s.spec.ros_name) got = t.message_count;
    rows.push_back({{"topic", s.spec.ros_name}, {"rate_hz", s.spec.rate_hz}, {"sent", s.sent}, {"recorded", got}});
    sent += s.sent;
    recorded += got;
  }
  j["load"] = a.load;
  j["storage"] = a.storage;
  j["duration_s"] = a.duration_s;
  j["topics"] = rows;
  j["sent"] = sent;
  j["recorded"] = recorded;
  j["dropped"] = sent > recorded ? sent - recorded : 0;
  j["recorder_cpu_s"] = cpu1 - cpu0;
  j["wall_s"] = wall;
  j["recorder_cpu_percent_of_one_core"] = 100.0 * (cpu1 - cpu0) / wall;
  j["bag_bytes"] = bag_read.size_bytes();
  j["recorder_exit_code"] = rec.exit_code();
  if (a.output.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    std::filesystem::remove(dir + ".out", ec);
    std::filesystem::remove(dir + ".err", ec);
  }
  if (a.json) {
    std::cout << j.dump() << std::endl;
  } else {
    for (const auto& r : rows)
      std::cout << std::left << std::setw(26) << r["topic"].get<std::string>() << std::right << std::setw(6)
                << r["rate_hz"].get<double>() << " Hz  sent " << std::setw(6) << r["sent"].get<uint64_t>()
                << "  recorded " << std::setw(6) << r["recorded"].get<uint64_t>() << "\n";
    std::cout << "dropped " << j["dropped"] << " of " << sent << "; recorder CPU " << std::fixed << std::setprecision(2)
              << j["recorder_cpu_percent_of_one_core"].get<double>() << " % of one core over " << wall << " s\n";
  }
  return rec.exit_code() == 0 && recorded >= sent ? 0 : 1;
}

void add_dds_options(CLI::App* c, CommonOptions& o) {
  c->add_option("--qos", o.qos_file, "Fast DDS participant profile XML (default: qos/default.xml)");
  c->add_option("--domain", o.domain, "DDS domain id (default: $ROS_DOMAIN_ID, else 0)")->check(CLI::Range(0, 232));
  add_security_options(c, o);
}

}  // namespace

void add_bag_commands(CLI::App& app, Context& ctx) {
  CLI::App* bag = app.add_subcommand("bag", "rosbag2-compatible bags (sqlite3 or MCAP): record, info, play, convert");
  bag->require_subcommand(1);

  auto ra = std::make_shared<RecordArgs>();
  CLI::App* rec = bag->add_subcommand("record", "record topics of any type into a rosbag2 bag (sqlite3 or MCAP) until Ctrl-C");
  rec->add_option("topics", ra->topics, "ROS names of the topics to record");
  rec->add_flag("-a,--all", ra->all, "record every topic on the bus, also those appearing later");
  rec->add_option("-o,--output", ra->output, "bag directory to create (default: rosbag2_YYYY_MM_DD-HH_MM_SS)");
  rec->add_option("-b,--max-bag-size", ra->max_bag_size, "start a new .db3 beyond this many bytes (0: never)");
  rec->add_option("-d,--max-bag-duration", ra->max_bag_duration_s, "start a new .db3 after this many seconds (0: never)")
      ->check(CLI::NonNegativeNumber);
  rec->add_option("-s,--storage", ra->storage, "sqlite3 (what Humble writes) or mcap (Iron and later; Foxglove opens it)")
      ->check(CLI::IsMember({"sqlite3", "mcap"}))
      ->capture_default_str();
  rec->add_option("--chunk-compression", ra->chunk_compression, "MCAP chunks: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  add_dds_options(rec, ra->common);
  rec->callback([&ctx, ra] { guarded<std::invalid_argument>(ctx, "vlrr bag record", [&] { return do_record(*ra, ctx.shutdown); }); });

  auto ca = std::make_shared<ConvertArgs>();
  CLI::App* conv = bag->add_subcommand("convert", "copy a bag into a new one of another storage (e.g. sqlite3 to MCAP for Foxglove)");
  conv->add_option("bag", ca->input, "bag directory, .db3 or .mcap file")->required();
  conv->add_option("-o,--output", ca->output, "bag directory to create")->required();
  conv->add_option("-s,--storage", ca->storage, "sqlite3 or mcap")->check(CLI::IsMember({"sqlite3", "mcap"}))->capture_default_str();
  conv->add_option("--chunk-compression", ca->chunk_compression, "MCAP chunks: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  conv->callback([&ctx, ca] { guarded<std::invalid_argument>(ctx, "vlrr bag convert", [&] { return do_convert(*ca); }); });

  auto ia = std::make_shared<std::pair<std::string, bool>>();
  CLI::App* info = bag->add_subcommand("info", "what a bag holds: files, size, duration, topics and counts");
  info->add_option("bag", ia->first, "bag directory, .db3 or .mcap file")->required();
  info->add_flag("--json", ia->second, "one JSON object on stdout");
  info->callback([&ctx, ia] { guarded<std::invalid_argument>(ctx, "vlrr bag info", [&] { return do_info(ia->first, ia->second); }); });

  auto pa = std::make_shared<PlayArgs>();
  CLI::App* play = bag->add_subcommand("play", "republish a bag's messages byte for byte, with their spacing and QoS");
  play->add_option("bag", pa->uri, "bag directory, .db3 or .mcap file")->required();
  play->add_option("-r,--rate", pa->rate, "playback speed factor")->check(CLI::PositiveNumber);
  play->add_flag("-l,--loop", pa->loop, "start over at the end, until stopped");
  play->add_option("--topics", pa->topics, "play only these topics (ROS names)");
  play->add_option("--start-offset", pa->start_offset_s, "skip this many seconds of the bag's start")
      ->check(CLI::NonNegativeNumber);
  play->add_option("--delay", pa->delay_s, "seconds to sleep before playing")->check(CLI::NonNegativeNumber);
  play->add_option("--wait-for-readers", pa->wait_for_readers_s,
                   "wait up to this many seconds for every played topic to have a reader")
      ->check(CLI::NonNegativeNumber);
  play->add_option("--clock", pa->clock_hz,
                   "publish /clock (rosgraph_msgs/Clock) with the bag's time at this rate [Hz], for participants "
                   "run with --use-sim-time")
      ->check(CLI::Range(1.0, 1000.0));
  add_dds_options(play, pa->common);
  play->callback([&ctx, pa] { guarded<std::invalid_argument>(ctx, "vlrr bag play", [&] { return do_play(*pa, ctx.shutdown); }); });

  auto ba = std::make_shared<BenchArgs>();
  CLI::App* bench = bag->add_subcommand(
      "bench", "record a synthetic load in a child `vlrr bag record`: messages sent vs recorded, recorder CPU");
  bench->add_option("--load", ba->load, "odom-commands: 100 Hz odom + 100 Hz commands; registry: every registry topic at its rate")
      ->check(CLI::IsMember({"odom-commands", "registry"}))
      ->capture_default_str();
  bench->add_option("--duration", ba->duration_s, "seconds of load")->check(CLI::Range(0.1, 3600.0))->capture_default_str();
  bench->add_option("--seq-len", ba->seq_len, "elements per sequence in the sample payloads")->capture_default_str();
  bench->add_option("-o,--output", ba->output, "keep the bag in this directory (default: a temporary one, removed)");
  bench->add_flag("--json", ba->json, "one JSON object on stdout");
  bench->add_option("-s,--storage", ba->storage, "sqlite3 or mcap")->check(CLI::IsMember({"sqlite3", "mcap"}))->capture_default_str();
  bench->add_option("--chunk-compression", ba->chunk_compression, "MCAP chunks: zstd, lz4 or none")
      ->check(CLI::IsMember({"zstd", "lz4", "none"}))
      ->capture_default_str();
  add_dds_options(bench, ba->common);
  bench->callback([&ctx, ba] { guarded<std::invalid_argument>(ctx, "vlrr bag bench", [&] { return do_bench(*ba, ctx.shutdown); }); });
}

}  // namespace vlrr::cli
