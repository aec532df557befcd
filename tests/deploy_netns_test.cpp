// The lab deployment across three hosts, each a Linux network namespace the test creates:
// "drone" (simulator, mocap ingest, NMPC, safety monitor), "server" (perception, and the
// Fast DDS discovery server in the discovery-server case), "ground" (the operator,
// `vlrr mission submit`). Each host has one veth into a bridge that lives in a fourth
// namespace (the lab switch), so no address, link or bridge touches the machine's own
// namespace; removing the four namespaces removes everything (the Lab destructor does it
// on every exit path; a run killed outright is swept by the next run: names carry the pid).
//
// Each host runs `vlrr deploy run --host H` from one deployment file, with the lab's
// addresses written into its profile. The drone's launcher records the flight from the
// drone's side (flight.json): the tests judge the mission by that record (ground truth
// from the simulator against the scene's true obstacles), and by the operator's outcome.
//
// Link faults are made in the kernel: a link cut is the switch port set down; loss is an
// nftables rule (numgen random) in the drone's namespace on its traffic to and from the
// server; delay (with loss) holds every packet of that path in the kernel's NFQUEUE until
// vlrr-netdelay (tests/support/netdelay.cpp) accepts it 50 ms later, so it needs no tc
// netem (this machine's kernel has no sch_netem), only iptables' NFQUEUE target.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "tests/support/process.hpp"

namespace vlrr {
namespace {

using testing::Process;
namespace fs = std::filesystem;

constexpr const char* kIp = "/usr/sbin/ip";
constexpr int kTargets = 3;  // scene 1
// The drone's controller in these flights: the NMPC (the deployment's preset, paper). Until
// the mocap ingest measured the Vicon frame rate from frame numbers, a loaded machine's
// bunched datagrams gave velocity estimates of hundreds of m/s: about one netns flight in
// ten went into a veto storm and two of ~26 collided during the fallback brake, so these
// flights flew the autopilot for a while.
constexpr const char* kController = "nmpc";

// Runs a command (no shell), returns its exit code; output to `out` when given.
int run(const std::vector<std::string>& argv, std::string* out = nullptr) {
  Process p(argv);
  if (!p.wait(20.0)) return -1;
  if (out) *out = p.out() + p.err();
  return p.exit_code();
}

void must(const std::vector<std::string>& argv) {
  std::string out;
  const int rc = run(argv, &out);
  std::string cmd;
  for (const auto& a : argv) cmd += a + " ";
  if (rc != 0) throw std::runtime_error("'" + cmd + "' failed (" + std::to_string(rc) + "): " + out);
}

bool pid_alive(long pid) { return kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH; }

// Namespaces of earlier runs that died without cleaning up (vlrrt<pid>-...).
void sweep_stale() {
  std::string out;
  run({kIp, "netns", "list"}, &out);
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    const std::string name = line.substr(0, line.find(' '));
    if (name.rfind("vlrrt", 0) != 0) continue;
    const long pid = std::atol(name.c_str() + 5);
    if (pid > 0 && pid != getpid() && !pid_alive(pid)) run({kIp, "netns", "del", name});
  }
}

// Three hosts on one switch: 10.77.0.1 drone, .2 server, .3 ground.
class Lab {
 public:
  static constexpr const char* kHosts[] = {"drone", "server", "ground"};

  Lab() {
    sweep_stale();
    tag_ = "vlrrt" + std::to_string(getpid()) + "-" + std::to_string(serial_++);
    try {
      must({kIp, "netns", "add", ns("switch")});
      made_.push_back(ns("switch"));
      sw({"ip", "link", "add", "br0", "type", "bridge"});
      sw({"ip", "link", "set", "br0", "up"});
      sw({"ip", "link", "set", "lo", "up"});
      for (int i = 0; i < 3; ++i) {
        const std::string h = kHosts[i];
        must({kIp, "netns", "add", ns(h)});
        made_.push_back(ns(h));
        // Created inside the host's namespace, the peer moved to the switch's: nothing in ours.
        host(h, {"ip", "link", "add", "eth0", "type", "veth", "peer", "name", port(h)});
        host(h, {"ip", "link", "set", port(h), "netns", ns("switch")});
        host(h, {"ip", "addr", "add", address(h) + "/24", "dev", "eth0"});
        host(h, {"ip", "link", "set", "eth0", "up"});
        host(h, {"ip", "link", "set", "lo", "up"});
        sw({"ip", "link", "set", port(h), "master", "br0"});
        sw({"ip", "link", "set", port(h), "up"});
      }
    } catch (...) {
      remove();
      throw;
    }
  }
  ~Lab() { remove(); }

  std::string ns(const std::string& h) const { return tag_ + "-" + h; }
  static std::string address(const std::string& h) {
    return h == "drone" ? "10.77.0.1" : h == "server" ? "10.77.0.2" : "10.77.0.3";
  }
  // A command inside a host's namespace (argv[0] a program on PATH or a path).
  std::vector<std::string> in(const std::string& h, std::vector<std::string> argv) const {
    std::vector<std::string> a = {kIp, "netns", "exec", ns(h)};
    a.insert(a.end(), argv.begin(), argv.end());
    return a;
  }
  void host(const std::string& h, std::vector<std::string> argv) const { must(in(h, std::move(argv))); }
  void sw(std::vector<std::string> argv) const { must(in("switch", std::move(argv))); }
  // Cut or restore a host's link at the switch.
  void link(const std::string& h, bool up) const { sw({"ip", "link", "set", port(h), up ? "up" : "down"}); }

 private:
  static std::string port(const std::string& h) { return "sw-" + h; }
  void remove() {
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) run({kIp, "netns", "del", *it});
    made_.clear();
  }
  std::string tag_;
  std::vector<std::string> made_;
  static inline int serial_ = 0;
};

std::string scene1() { return testing::source_dir() + "/scenes/scene1.yaml"; }

// The deployment file of the three namespaces, with the profile of the case.
std::string write_deployment(const std::string& dir, const std::string& profile, bool discovery_server) {
  fs::create_directories(dir);
  const std::string path = dir + "/lab.yaml";
  std::ofstream f(path);
  f << "domain: " << testing::test_domain() << "\n"
    << "profile: " << testing::source_dir() << "/qos/" << profile << "\n"
    << (discovery_server ? "discovery_server: {host: server, port: 11811}\n" : "")
    << "scene: " << scene1() << "\n"
    << "hosts:\n"
    << "  drone: {address: " << Lab::address("drone") << ", participants: [simulator, mocap_ingest, safety_monitor, " << kController << "]}\n"
    << "  server: {address: " << Lab::address("server") << ", participants: [perception]}\n"
    << "  ground: {address: " << Lab::address("ground") << "}\n";
  return path;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  if (!in) return nlohmann::json();
  try {
    return nlohmann::json::parse(in);
  } catch (const std::exception&) {
    return nlohmann::json();
  }
}

// One case: the lab, its deployment, the two host launchers; the operator on demand.
class Deployed {
 public:
  // split_server: the server host as the compose file runs it, one launcher per service
  // (`--only discovery_server`, `--only perception`).
  Deployed(const std::string& name, const std::string& profile, bool discovery_server, bool split_server = false)
      : dir_("/tmp/vlrr_deploy_" + std::to_string(getpid()) + "_" + name) {
    fs::remove_all(dir_);
    file_ = write_deployment(dir_, profile, discovery_server);
    const std::string vlrr = testing::bin("vlrr");
    drone_ = std::make_unique<Process>(
        lab_.in("drone", {vlrr, "deploy", "run", "--deployment", file_, "--host", "drone", "--out", dir_ + "/drone"}));
    if (split_server)
      server_ds_ = std::make_unique<Process>(lab_.in("server", {vlrr, "deploy", "run", "--deployment", file_, "--host", "server",
                                                                "--only", "discovery_server", "--out", dir_ + "/server"}));
    std::vector<std::string> argv = {vlrr, "deploy", "run", "--deployment", file_, "--host", "server", "--out", dir_ + "/server"};
    if (split_server) argv.insert(argv.end(), {"--only", "perception"});
    server_ = std::make_unique<Process>(lab_.in("server", argv));
  }
  ~Deployed() {
    ground_.reset();
    drone_.reset();
    server_.reset();
    server_ds_.reset();
  }

  Lab& lab() { return lab_; }
  nlohmann::json flight() const { return read_json(dir_ + "/drone/flight.json"); }
  // The drone's loop runs (truth recorded, the monitor passing commands).
  bool drone_holding() const {
    const auto f = flight();
    return f.is_object() && f["hold_samples"].get<long>() > 50 && f["safety_state"] == "PASS";
  }
  void submit(double plan_timeout_s = 60) {
    ground_ = std::make_unique<Process>(lab_.in(
        "ground", {testing::bin("vlrr"), "mission", "submit", "--deployment", file_, "--host", "ground", "--scene",
                   scene1(), "--json", "--timeout", "40", "--plan-timeout", std::to_string(plan_timeout_s)}));
  }
  Process& ground() { return *ground_; }
  Process& drone() { return *drone_; }
  Process& server() { return *server_; }
  std::string logs() const {
    std::string s = "--- drone launcher:\n" + drone_->err() + "--- server launcher:\n" + server_->err();
    if (ground_) s += "--- ground (mission submit):\n" + ground_->err() + ground_->out();
    // The event lines of every participant's log (the config dump at the top is indented
    // or a bare section name; skipped), the last 25 of each.
    for (const std::string& p : {std::string("drone/logs/") + kController + ".log", std::string("drone/logs/safety_monitor.log"),
                                std::string("drone/logs/simulator.log"), std::string("drone/logs/mocap_ingest.log"),
                                std::string("server/logs/perception.log")}) {
      std::ifstream in(dir_ + "/" + p);
      std::vector<std::string> events;
      for (std::string line; std::getline(in, line);)
        if (!line.empty() && line[0] == '[') events.push_back(line.substr(0, 240));
      s += "--- " + p + " (events, last 25 of " + std::to_string(events.size()) + "):\n";
      for (std::size_t i = events.size() > 25 ? events.size() - 25 : 0; i < events.size(); ++i) s += events[i] + "\n";
    }
    return s;
  }
  // Both launchers stop cleanly on SIGTERM (exit 0, every participant reaped).
  void stop_hosts() {
    for (Process* p : {drone_.get(), server_.get(), server_ds_.get()}) {
      if (!p) continue;
      p->signal(SIGTERM);
      ASSERT_TRUE(p->wait(15.0)) << logs();
      EXPECT_EQ(p->exit_code(), 0) << logs();
    }
  }

 private:
  Lab lab_;
  std::string dir_, file_;
  std::unique_ptr<Process> drone_, server_, server_ds_, ground_;
};

nlohmann::json outcome(Process& ground) {
  const std::string out = ground.out();
  try {
    return nlohmann::json::parse(out.substr(0, out.find('\n')));
  } catch (const std::exception&) {
    return nlohmann::json();
  }
}

// The mission flew to the end on the drone's own record, without touching an obstacle.
void expect_flown(const nlohmann::json& f, const std::string& logs) {
  ASSERT_TRUE(f.is_object()) << logs;
  EXPECT_TRUE(f["mission_complete"].get<bool>()) << f.dump(2) << logs;
  EXPECT_EQ(f["targets_reached"], kTargets) << f.dump(2);
  EXPECT_EQ(f["targets_total"], kTargets) << f.dump(2);
  EXPECT_EQ(f["collisions"], 0) << f.dump(2);
  EXPECT_GT(f["min_clearance_m"].get<double>(), 0.0) << f.dump(2);
  std::printf("drone record: %s, min clearance %.3f m, %s vetoes\n", kController, f["min_clearance_m"].get<double>(),
              f.contains("vetoes") ? f["vetoes"].dump().c_str() : "?");
}

// The whole mission across hosts: the operator's outcome and the drone's record agree.
void fly(Deployed& lab) {
  ASSERT_TRUE(testing::eventually([&] { return lab.drone_holding(); }, 30.0)) << lab.logs();
  lab.submit();
  ASSERT_TRUE(lab.ground().wait(90.0)) << lab.logs();
  const auto o = outcome(lab.ground());
  EXPECT_EQ(lab.ground().exit_code(), 0) << lab.logs();
  ASSERT_TRUE(o.is_object()) << lab.logs();
  EXPECT_TRUE(o["success"].get<bool>()) << o.dump();
  EXPECT_EQ(o["targets_reached"], kTargets) << o.dump();
  std::printf("operator: perception %.3f s, flight %.2f s\n", o["perception_s"].get<double>(),
              o["flight_s"].get<double>());
  ASSERT_TRUE(testing::eventually([&] { return lab.flight()["mission_complete"] == true; }, 5.0)) << lab.logs();
  expect_flown(lab.flight(), lab.logs());
  lab.stop_hosts();
}

TEST(DeployNetns, SimpleDiscoveryUnicastPeers) {
  Deployed lab("simple", "lab_unicast.xml", false);
  fly(lab);
}

TEST(DeployNetns, ThroughDiscoveryServer) {
  Deployed lab("ds", "discovery_client.xml", true, true);
  fly(lab);
  // The server host ran the discovery server and the clients went through it.
  std::ifstream in("/tmp/vlrr_deploy_" + std::to_string(getpid()) + "_ds/server/logs/discovery_server.log");
  std::stringstream b;
  b << in.rdbuf();
  EXPECT_NE(b.str().find("Server is running"), std::string::npos) << b.str();
}

// 5 % loss each way between drone and server (nftables in the drone's namespace): the
// plan still arrives (reliable), and the control loop never crosses that link.
TEST(DeployNetns, LossyDroneServerLink) {
  Deployed lab("loss", "lab_unicast.xml", false);
  const std::string server = Lab::address("server");
  lab.lab().host("drone", {"nft", "add", "table", "ip", "vlrr_lossy"});
  lab.lab().host("drone", {"nft", "add", "chain", "ip", "vlrr_lossy", "out", "{ type filter hook output priority 0; }"});
  lab.lab().host("drone", {"nft", "add", "chain", "ip", "vlrr_lossy", "in", "{ type filter hook input priority 0; }"});
  lab.lab().host("drone", {"nft", "add", "rule", "ip", "vlrr_lossy", "out", "ip", "daddr", server, "numgen", "random",
                           "mod", "100", "lt", "5", "counter", "drop"});
  lab.lab().host("drone", {"nft", "add", "rule", "ip", "vlrr_lossy", "in", "ip", "saddr", server, "numgen", "random",
                           "mod", "100", "lt", "5", "counter", "drop"});
  fly(lab);
  std::string rules;
  run(lab.lab().in("drone", {"nft", "list", "table", "ip", "vlrr_lossy"}), &rules);
  std::printf("%s\n", rules.c_str());
  // The rules did drop packets (counter packets N with N > 0 on both).
  EXPECT_EQ(rules.find("counter packets 0 "), std::string::npos) << rules;
}

// The drone's packets to and from the server held in the kernel's NFQUEUE by vlrr-netdelay
// (iptables in the drone's namespace, OUTPUT -d server and INPUT -s server): every packet
// of that link waits delay_ms each way, a share loss_percent is dropped.
class DelayedServerLink {
 public:
  static constexpr const char* kQueue = "7";  // queues are per namespace

  DelayedServerLink(const Lab& lab, double delay_ms, double loss_percent)
      : delayer_(lab.in("drone", {VLRR_NETDELAY, "--queue", kQueue, "--delay-ms", std::to_string(delay_ms),
                                  "--loss-percent", std::to_string(loss_percent), "--seed", "11"})) {
    const bool bound = testing::eventually(
        [&] { return delayer_.err().find("bound queue") != std::string::npos || !delayer_.running(); }, 10.0);
    if (!bound || !delayer_.running()) throw std::runtime_error("vlrr-netdelay did not start: " + delayer_.err());
    const std::string server = Lab::address("server");
    lab.host("drone", {"iptables", "-w", "-A", "OUTPUT", "-d", server, "-j", "NFQUEUE", "--queue-num", kQueue,
                       "--queue-bypass"});
    lab.host("drone", {"iptables", "-w", "-A", "INPUT", "-s", server, "-j", "NFQUEUE", "--queue-num", kQueue,
                       "--queue-bypass"});
  }
  // Stops the delayer (SIGTERM: held packets released) and returns its counts.
  nlohmann::json stop() {
    delayer_.signal(SIGTERM);
    EXPECT_TRUE(delayer_.wait(10.0)) << delayer_.err();
    EXPECT_EQ(delayer_.exit_code(), 0) << delayer_.err();
    const std::string out = delayer_.out();
    std::printf("vlrr-netdelay: %s", out.c_str());
    try {
      return nlohmann::json::parse(out.substr(0, out.find('\n')));
    } catch (const std::exception&) {
      ADD_FAILURE() << "no counts from vlrr-netdelay: " << out << delayer_.err();
      return nlohmann::json::object();
    }
  }

 private:
  Process delayer_;
};

struct Ping {
  int sent = 0, received = 0;
  double min_ms = 0, avg_ms = 0, max_ms = 0;
};
// ping's summary ("N packets transmitted, M received", "rtt min/avg/max/mdev = a/b/c/d ms").
Ping parse_ping(const std::string& out) {
  Ping p;
  const auto tx = out.find(" packets transmitted, ");
  if (tx != std::string::npos) {
    std::sscanf(out.c_str() + out.rfind('\n', tx) + 1, "%d packets transmitted, %d", &p.sent, &p.received);
  }
  const auto rtt = out.find("min/avg/max/mdev = ");
  if (rtt != std::string::npos) std::sscanf(out.c_str() + rtt + 19, "%lf/%lf/%lf", &p.min_ms, &p.avg_ms, &p.max_ms);
  return p;
}
// -U: user-to-user time, so the hold of the reply on the drone's INPUT counts too (ping's
// default takes the kernel's receive timestamp, before the netfilter hooks).
std::vector<std::string> ping_argv(const Lab& lab, int count, double interval_s) {
  return lab.in("drone", {"ping", "-n", "-q", "-U", "-c", std::to_string(count), "-i", std::to_string(interval_s), "-W",
                          "2", Lab::address("server")});
}
// A fresh lab's first packets wait for the links (about 1 s): one answered ping first.
void warm_up(const Lab& lab) {
  ASSERT_EQ(run(lab.in("drone", {"ping", "-n", "-q", "-c", "1", "-w", "10", Lab::address("server")})), 0);
}
Ping ping(const Lab& lab, int count) {
  std::string out;
  run(ping_argv(lab, count, 0.2), &out);
  std::printf("ping drone -> server:\n%s", out.c_str());
  return parse_ping(out);
}

// The delayer alone on an idle link: each of 10 pings and its reply held 50 ms (RTT >= 100
// ms), exactly those 20 packets counted; its queue taken twice or bad flags refused with the
// reason; stopped, the link works undelayed (bypass: a missing delayer never blackholes).
TEST(DeployNetns, NetDelayHoldsEveryPacket) {
  Lab lab;
  warm_up(lab);
  {
    DelayedServerLink link(lab, 50, 0);
    std::string out;
    EXPECT_EQ(run(lab.in("drone", {VLRR_NETDELAY, "--queue", DelayedServerLink::kQueue, "--delay-ms", "1"}), &out), 1);
    EXPECT_NE(out.find("cannot bind queue 7"), std::string::npos) << out;
    const Ping p = ping(lab, 10);
    EXPECT_EQ(p.received, 10);
    EXPECT_GE(p.min_ms, 100.0);
    EXPECT_LT(p.avg_ms, 115.0);
    const auto n = link.stop();
    EXPECT_EQ(n["packets"], 20) << n.dump();
    EXPECT_EQ(n["delayed"], 20) << n.dump();
    EXPECT_EQ(n["dropped"], 0) << n.dump();
    EXPECT_GE(n["hold_ms_min"].get<double>(), 50.0) << n.dump();
  }
  const Ping after = ping(lab, 3);
  EXPECT_EQ(after.received, 3);
  EXPECT_LT(after.max_ms, 20.0);
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--queue", "7"}, "--delay-ms"},
      {{"--queue", "7", "--delay-ms", "50", "--loss-percent", "150"}, "--loss-percent"},
      {{"--queue", "70000", "--delay-ms", "50"}, "--queue"}};
  for (const auto& [flags, named] : bad) {
    std::vector<std::string> argv = {VLRR_NETDELAY};
    argv.insert(argv.end(), flags.begin(), flags.end());
    std::string out;
    EXPECT_NE(run(argv, &out), 0) << out;
    EXPECT_NE(out.find(named), std::string::npos) << out;
  }
}

// Scenario (c): 50 ms delay each way and 5 % loss on the drone<->server link for the whole
// flight. The plan still arrives (reliable DDS over the slow lossy link), and the control
// loop never crosses it. The delayer's own counts and ping across the link prove the delay.
TEST(DeployNetns, DelayAndLossOnDroneServerLink) {
  Deployed lab("delay", "lab_unicast.xml", false);
  warm_up(lab.lab());
  const Ping before = ping(lab.lab(), 3);
  EXPECT_LT(before.max_ms, 20.0);
  DelayedServerLink link(lab.lab(), 50, 5);
  Process during(ping_argv(lab.lab(), 20, 0.5));  // 10 s of it while the flight begins
  fly(lab);
  ASSERT_TRUE(during.wait(30.0));
  const Ping p = parse_ping(during.out());
  std::printf("ping drone -> server during the flight:\n%s", during.out().c_str());
  EXPECT_GE(p.received, 12) << during.out();  // each ping crosses the 5 % loss twice
  EXPECT_GE(p.min_ms, 100.0) << during.out();
  EXPECT_LT(p.avg_ms, 125.0) << during.out();
  const auto n = link.stop();
  const double packets = n["packets"].get<double>();
  EXPECT_GT(packets, 400) << n.dump();
  EXPECT_GT(n["delayed"].get<double>(), 0.9 * packets) << n.dump();
  EXPECT_GE(n["hold_ms_min"].get<double>(), 50.0) << n.dump();
  EXPECT_LT(n["hold_ms_mean"].get<double>(), 55.0) << n.dump();
  const double loss = n["dropped"].get<double>() / packets;
  EXPECT_GT(loss, 0.02) << n.dump();
  EXPECT_LT(loss, 0.09) << n.dump();
  std::printf("server link: %.0f packets, %.1f %% dropped, hold %.2f ms mean (%.2f max); ping RTT %.1f ms avg "
              "(%.1f before the delay)\n",
              packets, 100 * loss, n["hold_ms_mean"].get<double>(), n["hold_ms_max"].get<double>(), p.avg_ms,
              before.avg_ms);
}

// The ground host cut off mid-flight: the drone finishes on its own; the operator, back
// on the network, sees the mission complete.
TEST(DeployNetns, GroundCutMidFlight) {
  Deployed lab("groundcut", "lab_unicast.xml", false);
  ASSERT_TRUE(testing::eventually([&] { return lab.drone_holding(); }, 30.0)) << lab.logs();
  lab.submit();
  ASSERT_TRUE(testing::eventually([&] { return lab.flight()["targets_reached"].get<int>() >= 1; }, 40.0)) << lab.logs();
  lab.lab().link("ground", false);
  const auto at_cut = lab.flight();
  ASSERT_FALSE(at_cut["mission_complete"].get<bool>()) << "cut too late: " << at_cut.dump(2);
  ASSERT_TRUE(testing::eventually([&] { return lab.flight()["mission_complete"] == true; }, 40.0)) << lab.logs();
  EXPECT_TRUE(lab.ground().running()) << "the operator should still wait, cut off: " << lab.logs();
  expect_flown(lab.flight(), lab.logs());
  lab.lab().link("ground", true);
  ASSERT_TRUE(lab.ground().wait(40.0)) << lab.logs();
  EXPECT_EQ(lab.ground().exit_code(), 0) << lab.logs();
  lab.stop_hosts();
}

// The server cut before the plan arrives: the drone holds where it is (safe, no
// collision), the operator reports the wait; the link back, the mission completes.
TEST(DeployNetns, ServerCutBeforePlan) {
  Deployed lab("servercut", "lab_unicast.xml", false);
  ASSERT_TRUE(testing::eventually([&] { return lab.drone_holding(); }, 30.0)) << lab.logs();
  lab.lab().link("server", false);
  lab.submit();
  auto waits = [&] {
    const std::string e = lab.ground().err();
    int n = 0;
    for (std::size_t at = e.find("waiting for plan"); at != std::string::npos; at = e.find("waiting for plan", at + 1)) ++n;
    return n;
  };
  ASSERT_TRUE(testing::eventually([&] { return waits() >= 4; }, 30.0)) << lab.logs();
  const auto held = lab.flight();
  EXPECT_FALSE(held["plan_received"].get<bool>()) << held.dump(2);
  EXPECT_EQ(held["safety_state"], "PASS") << held.dump(2);
  EXPECT_EQ(held["collisions"], 0) << held.dump(2);
  EXPECT_LT(held["max_drift_before_plan_m"].get<double>(), 0.10) << held.dump(2);
  EXPECT_TRUE(lab.ground().running()) << lab.logs();
  lab.lab().link("server", true);
  ASSERT_TRUE(lab.ground().wait(90.0)) << lab.logs();
  EXPECT_EQ(lab.ground().exit_code(), 0) << lab.logs();
  const auto o = outcome(lab.ground());
  EXPECT_GE(o["wait_reports"].get<int>(), 4) << o.dump();
  ASSERT_TRUE(testing::eventually([&] { return lab.flight()["mission_complete"] == true; }, 5.0)) << lab.logs();
  expect_flown(lab.flight(), lab.logs());
  std::printf("held %.3f m at most while waiting; %d wait reports\n", lab.flight()["max_drift_before_plan_m"].get<double>(),
              o["wait_reports"].get<int>());
  lab.stop_hosts();
}

}  // namespace
}  // namespace vlrr
