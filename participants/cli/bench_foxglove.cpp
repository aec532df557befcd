// vlrr bench foxglove: what vlrr-foxglove-bridge costs and how late it delivers, through a real
// bridge child on loopback DDS and loopback TCP. Every registry topic with a rate is published
// from here at that rate (a mission's load: odometry and truth at 200 Hz, commands at 100 Hz,
// ...); the bridge is measured with 0, 1, ... --clients clients, each subscribed to every
// channel, for --duration s per phase (then 0 clients again, the baseline): its CPU (% of one
// core, from /proc), and per client the
// frames received and odometry's latency from the write here (the header stamp, set just
// before the write) to the frame's arrival in the client: DDS, the bridge and the WebSocket.
// Goals (issue 20): at most 2 % of a core more per connected client; odometry p99 <= 2 ms.
#include <nlohmann/json.hpp>

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "participants/cli/child_bench.hpp"
#include "participants/cli/commands.hpp"
#include "participants/cli/synthetic_load.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/foxglove/client.hpp"

namespace vlrr::cli {

namespace {

struct FoxgloveBenchArgs {
  ChildBenchOptions bench;  // --qos, --domain, --json
  double duration_s = 10.0;
  int clients = 2;
  std::string bridge_config;  // --config for the bridge child (e.g. max_queue_messages: 100)
};

int free_tcp_port_here() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t n = sizeof a;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n) == 0;
  ::close(fd);
  if (!ok) throw std::runtime_error("no free TCP port on loopback");
  return ntohs(a.sin_port);
}

uint64_t le_at(const std::string& b, std::size_t at, int bytes) {
  uint64_t v = 0;
  for (int i = 0; i < bytes; ++i) v |= static_cast<uint64_t>(static_cast<uint8_t>(b[at + static_cast<std::size_t>(i)])) << (8 * i);
  return v;
}

// One client that subscribes to every channel as it is advertised and times odometry.
class TimingClient {
 public:
  explicit TimingClient(uint16_t port)
      : client_("127.0.0.1", port, {[this](const std::string& t) { on_text(t); }, [this](const std::string& b) { on_binary(b); }}) {}
  std::size_t frames() const {
    std::lock_guard<std::mutex> l(mutex_);
    return frames_;
  }
  std::vector<double> latencies_ms() const {
    std::lock_guard<std::mutex> l(mutex_);
    return latencies_ms_;
  }
  void reset() {
    std::lock_guard<std::mutex> l(mutex_);
    frames_ = 0;
    latencies_ms_.clear();
  }

 private:
  void on_text(const std::string& text) {
    const auto j = nlohmann::json::parse(text, nullptr, false);
    if (!j.is_object() || j.value("op", "") != "advertise") return;
    nlohmann::json subs = nlohmann::json::array();
    std::lock_guard<std::mutex> l(mutex_);
    for (const auto& c : j["channels"]) {
      const uint32_t id = c["id"].get<uint32_t>();
      if (c["topic"] == "/vlrr/odom") odom_channel_ = id;
      subs.push_back({{"id", id}, {"channelId", id}});  // subscription id = channel id
    }
    client_.send(nlohmann::json{{"op", "subscribe"}, {"subscriptions", subs}}.dump());
  }
  void on_binary(const std::string& b) {
    const int64_t now = SystemClock().now_ns();
    if (b.size() < 13 || b[0] != 1) return;
    std::lock_guard<std::mutex> l(mutex_);
    ++frames_;
    // Odometry's CDR: the encapsulation (4 bytes), then header.stamp: sec int32, nanosec uint32.
    if (le_at(b, 1, 4) != odom_channel_ || b.size() < 13 + 12) return;
    const int64_t stamp = static_cast<int64_t>(static_cast<int32_t>(le_at(b, 17, 4))) * 1'000'000'000 +
                          static_cast<int64_t>(le_at(b, 21, 4));
    latencies_ms_.push_back(static_cast<double>(now - stamp) * 1e-6);
  }

  mutable std::mutex mutex_;
  uint32_t odom_channel_ = 0;
  std::size_t frames_ = 0;
  std::vector<double> latencies_ms_;
  foxglove::Client client_;  // last: its thread stops before the members it calls into go
};

int do_bench_foxglove(FoxgloveBenchArgs& a, Shutdown& sd) {
  a.bench.resolve();
  const int port = free_tcp_port_here();
  const std::string log = "/tmp/vlrr_bench_foxglove_" + std::to_string(getpid()) + ".log";
  std::vector<std::string> argv = a.bench.child_argv("vlrr-foxglove-bridge", {"--port", std::to_string(port)});
  if (!a.bridge_config.empty()) argv.insert(argv.end(), {"--config", a.bridge_config});
  ChildProcess bridge(argv, log, log);
  const dds::QosOptions q = a.bench.qos();
  dds::Participant p("vlrr_bench_foxglove", q);
  SyntheticLoad load(p, registry_load(), 20);
  load.wait_for_matched(1, 20.0, "the bridge");
  const auto stamp_odom = [](SyntheticLoad::Stream& s) {
    if (s.spec.ros_name != "/vlrr/odom" || s.sample.bytes.size() < 12) return;
    const int64_t now = SystemClock().now_ns();
    const auto sec = static_cast<uint32_t>(now / 1'000'000'000), nsec = static_cast<uint32_t>(now % 1'000'000'000);
    for (int i = 0; i < 4; ++i) {
      s.sample.bytes[static_cast<std::size_t>(4 + i)] = static_cast<uint8_t>(sec >> (8 * i));
      s.sample.bytes[static_cast<std::size_t>(8 + i)] = static_cast<uint8_t>(nsec >> (8 * i));
    }
  };
  load.run(1.0, sd, stamp_odom);  // warm-up: every topic discovered and advertised

  // Phases of 0, 1, ..., --clients clients, then 0 again: the bridge's first seconds carry
  // discovery's own traffic (measured: the first 0-client phase up to twice the last), so the
  // cost per client is taken against the last phase.
  nlohmann::json phases = nlohmann::json::array();
  std::vector<int> plan;
  for (int k = 0; k <= a.clients; ++k) plan.push_back(k);
  if (a.clients > 0) plan.push_back(0);
  for (const int k : plan) {
    if (sd.requested()) break;
    std::vector<std::unique_ptr<TimingClient>> clients;
    for (int i = 0; i < k; ++i) clients.push_back(std::make_unique<TimingClient>(static_cast<uint16_t>(port)));
    load.run(1.0, sd, stamp_odom);  // connected and subscribed before the measurement
    for (auto& c : clients) c->reset();
    const double cpu0 = process_cpu_seconds(bridge.pid());
    const auto t0 = std::chrono::steady_clock::now();
    load.run(a.duration_s, sd, stamp_odom);
    const double cpu1 = process_cpu_seconds(bridge.pid());
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const double cpu = 100.0 * (cpu1 - cpu0) / wall;
    nlohmann::json per = nlohmann::json::array();
    for (auto& c : clients) {
      const auto lat = c->latencies_ms();
      per.push_back({{"frames", c->frames()},
                     {"odom_frames", lat.size()},
                     {"odom_latency_ms", {{"p50", nearest_rank_quantile(lat, 0.5)}, {"p99", nearest_rank_quantile(lat, 0.99)},
                                          {"max", lat.empty() ? 0.0 : *std::max_element(lat.begin(), lat.end())}}}});
    }
    phases.push_back({{"clients", k}, {"bridge_cpu_percent_of_one_core", cpu}, {"client", per}});
  }
  const double cpu_none = phases.empty() ? 0.0 : phases.back()["bridge_cpu_percent_of_one_core"].get<double>();
  for (auto& ph : phases) {
    const int k = ph["clients"].get<int>();
    ph["per_client_cpu_percent"] = k > 0 ? (ph["bridge_cpu_percent_of_one_core"].get<double>() - cpu_none) / k : 0.0;
  }
  bridge.signal(SIGINT);
  bridge.wait(10.0);
  nlohmann::json j{{"duration_s", a.duration_s}, {"phases", phases}, {"bridge_log", log}};
  if (a.bench.json) {
    std::cout << j.dump(2) << std::endl;
    return 0;
  }
  std::printf("vlrr-foxglove-bridge under the registry load (%zu topics), %.0f s per phase\n", load.streams().size(),
              a.duration_s);
  for (const auto& ph : phases) {
    std::printf("  %d client(s): bridge CPU %5.2f %% of one core (%+.2f %% per client)\n", ph["clients"].get<int>(),
                ph["bridge_cpu_percent_of_one_core"].get<double>(), ph["per_client_cpu_percent"].get<double>());
    for (const auto& c : ph["client"])
      std::printf("    client: %zu frames, odometry latency p50 %.3f ms, p99 %.3f ms, max %.3f ms (%zu samples)\n",
                  c["frames"].get<std::size_t>(), c["odom_latency_ms"]["p50"].get<double>(),
                  c["odom_latency_ms"]["p99"].get<double>(), c["odom_latency_ms"]["max"].get<double>(),
                  c["odom_frames"].get<std::size_t>());
  }
  return 0;
}

}  // namespace

void add_bench_foxglove_command(CLI::App* bench, Context& ctx) {
  auto a = std::make_shared<FoxgloveBenchArgs>();
  CLI::App* c = bench->add_subcommand(
      "foxglove", "cost and latency of a vlrr-foxglove-bridge child under the registry load, with 0.. --clients clients");
  c->add_option("--duration", a->duration_s, "seconds per phase")->check(CLI::Range(1.0, 3600.0))->capture_default_str();
  c->add_option("--clients", a->clients, "phases of 0 to this many clients")->check(CLI::Range(0, 16))->capture_default_str();
  a->bench.add_to(c);
  c->add_option("--bridge-config", a->bridge_config, "the bridge's config YAML (e.g. max_queue_messages: 100)")->check(CLI::ExistingFile);
  c->callback([&ctx, a] { guarded(ctx, "vlrr bench foxglove", [&] { return do_bench_foxglove(*a, ctx.shutdown); }); });
}

}  // namespace vlrr::cli
