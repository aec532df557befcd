// vlrr bench security: what DDS-Security costs. (1) /vlrr/odom at --rate Hz (200, the
// mocap rate) from a writer process (enclave mocap_ingest) to a reader here (enclave nmpc),
// security off then on: end-to-end latency (writer's source stamp to the reader's callback,
// one host clock) p50/p99/max, samples lost, and the CPU of writer and reader [% of one
// core]. (2) With --mission: scene 1 flown by `vlrr mission run` security off then on: the
// rate of approved commands the operator receives during the flight, flight time, success.
// A benchmark, not a test: it prints figures; exit 1 only when a run could not be made.
//
// The writer is this program again with the hidden flag --writer (so the bench needs
// nothing but the vlrr executable); without --keystore a temporary keystore is made.
#include <signal.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "participants/cli/commands.hpp"
#include "participants/cli/mission.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/security/keystore.hpp"

namespace vlrr::cli {

namespace {

namespace fs = std::filesystem;
using Odom = nav_msgs::msg::dds_::Odometry_;
using OdomPST = nav_msgs::msg::dds_::Odometry_PubSubType;

struct Args {
  std::string keystore, qos, scene;
  int domain = -1;
  double rate_hz = 200.0, seconds = 10.0;
  bool mission = false, json = false;
  bool writer = false;  // hidden: be the odometry writer
  std::string enclave;  // hidden, for --writer
};

int64_t wall_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

double cpu_s_of(pid_t pid) {  // utime + stime from /proc/<pid>/stat
  std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto close = s.rfind(')');
  if (close == std::string::npos) return 0.0;
  std::istringstream rest(s.substr(close + 2));
  std::string field;
  double ut = 0, st = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) ut = std::stod(field);
    if (i == 15) st = std::stod(field);
  }
  return (ut + st) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

double own_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

dds::QosOptions qos_of(const Args& a, const std::string& keystore, const std::string& enclave) {
  dds::QosOptions q;
  q.qos_file = a.qos;
  q.domain = a.domain;
  q.keystore = keystore;
  q.enclave = enclave;
  return q;
}

// The hidden writer: odometry at a.rate_hz on absolute deadlines until SIGTERM.
int run_writer(const Args& a, Shutdown& sd) {
  dds::Participant p("bench_writer", qos_of(a, a.keystore, a.enclave));
  auto& w = p.writer<OdomPST>(topics::odom());
  Odom o;
  o.header().frame_id("world");
  o.child_frame_id("vlrr_quad");
  const auto period = std::chrono::nanoseconds(static_cast<int64_t>(1e9 / a.rate_hz));
  auto next = std::chrono::steady_clock::now();
  for (uint64_t i = 0; !sd.requested(); ++i) {
    o.pose().pose().position().x(static_cast<double>(i));
    w.write(o);
    next += period;
    std::this_thread::sleep_until(next);
  }
  return 0;
}

struct OdomFigures {
  double p50_ms = 0, p99_ms = 0, max_ms = 0;
  uint64_t received = 0, expected = 0;
  double writer_cpu_pct = 0, reader_cpu_pct = 0;
};

double quantile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * static_cast<double>(v.size())))];
}

OdomFigures measure_odom(const Args& a, const std::string& keystore, Shutdown& sd) {
  std::vector<std::string> argv = {"/proc/self/exe", "bench", "security", "--writer", "--rate",
                                   std::to_string(a.rate_hz), "--domain", std::to_string(a.domain)};
  if (!a.qos.empty()) argv.insert(argv.end(), {"--qos", a.qos});
  if (!keystore.empty()) argv.insert(argv.end(), {"--keystore", keystore, "--enclave", "mocap_ingest"});
  argv[0] = fs::read_symlink("/proc/self/exe").string();
  std::mutex m;
  std::vector<double> lat_ms;
  bool recording = false;
  dds::Participant p("nmpc", qos_of(a, keystore, "nmpc"));
  auto& r = p.reader<OdomPST>(topics::odom(), [&](const Odom&, const dds::SampleMeta& meta) {
    const int64_t now = wall_ns();
    std::lock_guard<std::mutex> l(m);
    if (recording) lat_ms.push_back(1e-6 * static_cast<double>(now - meta.source_time_ns));
  });
  ChildProcess writer(argv, "", "/tmp/vlrr_bench_security_writer.log");
  if (!r.wait_for_matched(1, 20.0)) throw std::runtime_error("the odometry writer did not match within 20 s");
  sd.wait_for(1.0);  // warm up
  const double w0 = cpu_s_of(writer.pid()), r0 = own_cpu_s();
  const auto t0 = std::chrono::steady_clock::now();
  {
    std::lock_guard<std::mutex> l(m);
    recording = true;
  }
  sd.wait_for(a.seconds);
  {
    std::lock_guard<std::mutex> l(m);
    recording = false;
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  OdomFigures f;
  f.writer_cpu_pct = 100.0 * (cpu_s_of(writer.pid()) - w0) / wall;
  f.reader_cpu_pct = 100.0 * (own_cpu_s() - r0) / wall;
  writer.signal(SIGTERM);
  writer.wait(5.0);
  std::lock_guard<std::mutex> l(m);
  f.received = lat_ms.size();
  f.expected = static_cast<uint64_t>(std::llround(wall * a.rate_hz));
  f.p50_ms = quantile(lat_ms, 0.50);
  f.p99_ms = quantile(lat_ms, 0.99);
  f.max_ms = lat_ms.empty() ? std::nan("") : *std::max_element(lat_ms.begin(), lat_ms.end());
  return f;
}

struct MissionFigures {
  bool success = false;
  double flight_s = 0, command_rate_hz = 0, solve_ms_median = 0;
  uint64_t vetoes = 0;
};

MissionFigures measure_mission(const Args& a, const std::string& keystore, Shutdown& sd) {
  mission::MissionOptions o;
  o.scene_path = a.scene.empty() ? source_dir() + "/scenes/scene1.yaml" : a.scene;
  o.out_dir = (fs::temp_directory_path() / ("vlrr_bench_security_" + std::to_string(getpid()))).string();
  o.qos_file = a.qos;
  o.domain = a.domain;
  o.keystore = keystore;
  o.progress = false;
  o.plots = false;
  const mission::MissionResult r = mission::run_mission(o, sd);
  std::error_code ec;
  fs::remove_all(o.out_dir, ec);
  MissionFigures f;
  f.success = r.success;
  f.flight_s = r.flight_s;
  f.vetoes = r.vetoes;
  f.solve_ms_median = r.solve_ms_median;
  // Approved commands received during the flight (t >= 0: after the plan arrived).
  std::vector<double> t;
  for (const auto& c : r.commands)
    if (c.t_s >= 0.0) t.push_back(c.t_s);
  if (t.size() > 1) f.command_rate_hz = static_cast<double>(t.size() - 1) / (t.back() - t.front());
  return f;
}

int run_bench(Args a, Shutdown& sd) {
  if (a.domain < 0) a.domain = 1 + static_cast<int>(getpid() % 200);
  std::string keystore = a.keystore;
  fs::path temp;
  if (keystore.empty()) {
    temp = fs::temp_directory_path() / ("vlrr_bench_keystore_" + std::to_string(getpid()));
    security::create_keystore(temp.string());
    security::add_stack_enclaves(temp.string());
    keystore = temp.string();
  }
  nlohmann::json j;
  j["rate_hz"] = a.rate_hz;
  j["seconds"] = a.seconds;
  for (const bool on : {false, true}) {
    const OdomFigures f = measure_odom(a, on ? keystore : "", sd);
    j["odom"][on ? "secure" : "plain"] = {{"latency_ms", {{"p50", f.p50_ms}, {"p99", f.p99_ms}, {"max", f.max_ms}}},
                                          {"received", f.received},
                                          {"expected", f.expected},
                                          {"writer_cpu_pct", f.writer_cpu_pct},
                                          {"reader_cpu_pct", f.reader_cpu_pct}};
  }
  if (a.mission) {
    for (const bool on : {false, true}) {
      const MissionFigures f = measure_mission(a, on ? keystore : "", sd);
      j["mission"][on ? "secure" : "plain"] = {{"success", f.success},
                                               {"flight_s", f.flight_s},
                                               {"approved_rate_hz", f.command_rate_hz},
                                               {"solve_ms_median", f.solve_ms_median},
                                               {"vetoes", f.vetoes}};
    }
  }
  if (!temp.empty()) fs::remove_all(temp);
  if (a.json) {
    std::cout << j.dump() << std::endl;
    return 0;
  }
  std::printf("/vlrr/odom at %.0f Hz for %.0f s (writer process -> reader here, one host):\n", a.rate_hz, a.seconds);
  std::printf("  %-8s %9s %9s %9s %12s %11s %11s\n", "", "p50 [ms]", "p99 [ms]", "max [ms]", "received", "writer CPU",
              "reader CPU");
  for (const char* k : {"plain", "secure"}) {
    const auto& o = j["odom"][k];
    std::printf("  %-8s %9.3f %9.3f %9.3f %5llu/%-6llu %10.1f%% %10.1f%%\n", k, o["latency_ms"]["p50"].get<double>(),
                o["latency_ms"]["p99"].get<double>(), o["latency_ms"]["max"].get<double>(),
                static_cast<unsigned long long>(o["received"].get<uint64_t>()),
                static_cast<unsigned long long>(o["expected"].get<uint64_t>()), o["writer_cpu_pct"].get<double>(),
                o["reader_cpu_pct"].get<double>());
  }
  if (a.mission) {
    std::printf("scene 1 over DDS (vlrr mission run):\n  %-8s %8s %10s %14s %12s %7s\n", "", "success", "flight [s]",
                "approved [Hz]", "solve [ms]", "vetoes");
    for (const char* k : {"plain", "secure"}) {
      const auto& o = j["mission"][k];
      std::printf("  %-8s %8s %10.2f %14.1f %12.2f %7llu\n", k, o["success"].get<bool>() ? "yes" : "no",
                  o["flight_s"].get<double>(), o["approved_rate_hz"].get<double>(), o["solve_ms_median"].get<double>(),
                  static_cast<unsigned long long>(o["vetoes"].get<uint64_t>()));
    }
  }
  return 0;
}

}  // namespace

void add_bench_security_command(CLI::App* bench, Context& ctx) {
  auto a = std::make_shared<Args>();
  CLI::App* sec = bench->add_subcommand(
      "security", "cost of DDS-Security: /vlrr/odom latency and CPU, and (--mission) the control rate, off vs on");
  sec->add_option("--keystore", a->keystore, "keystore with the stack's enclaves (default: a temporary one)");
  sec->add_option("--qos", a->qos, "participant profile XML (default: qos/local.xml)");
  sec->add_option("--domain", a->domain, "DDS domain (default: one of this process's own)")->check(CLI::Range(0, 232));
  sec->add_option("--rate", a->rate_hz, "odometry rate [Hz]")->check(CLI::Range(1.0, 5000.0));
  sec->add_option("--seconds", a->seconds, "measurement window per run [s]")->check(CLI::Range(1.0, 600.0));
  sec->add_flag("--mission", a->mission, "also fly scene 1 with security off and on");
  sec->add_option("--scene", a->scene, "scene for --mission (default scenes/scene1.yaml)");
  sec->add_flag("--json", a->json, "print one JSON object");
  sec->add_flag("--writer", a->writer)->group("");  // internal: the odometry writer process
  sec->add_option("--enclave", a->enclave)->group("");
  sec->callback([&ctx, a] {
    guarded<security::KeystoreError>(ctx, "vlrr bench security", [&] {
      if (a->qos.empty()) a->qos = source_dir() + "/qos/local.xml";
      return a->writer ? run_writer(*a, ctx.shutdown) : run_bench(*a, ctx.shutdown);
    });
  });
}

}  // namespace vlrr::cli
