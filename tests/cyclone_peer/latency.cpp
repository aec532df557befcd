// Cross-vendor latency of /vlrr/odom on loopback: a Fast DDS writer here (qos/udp_only.xml,
// the odometry profile) and a Cyclone DDS reader in its own process (vlrr_cyclone_peer
// --latency N), which takes each sample and measures CLOCK_REALTIME minus header.stamp.
// Run by hand, not a test:
//   build/tests/vlrr_cyclone_latency [--samples 2000] [--rate 200] [--domain D] [--json]
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/base/topics.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Fast DDS -> Cyclone DDS latency of /vlrr/odom on loopback"};
  int samples = 2000;
  double rate_hz = 200;
  int domain = 1 + static_cast<int>(getpid() % 200);
  bool as_json = false;
  app.add_option("--samples", samples, "samples the Cyclone reader must take")->check(CLI::Range(10, 1000000));
  app.add_option("--rate", rate_hz, "publication rate [Hz]")->check(CLI::Range(1.0, 20000.0));
  app.add_option("--domain", domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_flag("--json", as_json, "print the result as one JSON object");
  CLI11_PARSE(app, argc, argv);

  vlrr::dds::QosOptions q;
  q.qos_file = std::string(VLRR_SOURCE_DIR) + "/qos/udp_only.xml";
  q.domain = domain;
  q.ros_graph = "off";
  vlrr::dds::Participant p("latency_writer", q);
  auto& w = p.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(vlrr::topics::odom());

  const std::string out = "/tmp/vlrr_cyclone_latency_" + std::to_string(getpid()) + ".out";
  vlrr::ChildProcess peer({VLRR_CYCLONE_PEER, "--config", VLRR_CYCLONE_CONFIG, "--domain", std::to_string(domain),
                           "--latency", std::to_string(samples)},
                          out, "");
  if (!w.wait_for_matched(1, 30.0)) {
    std::cerr << "the Cyclone reader did not match within 30 s\n";
    return 1;
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // let discovery settle both ways

  nav_msgs::msg::dds_::Odometry_ odom;
  odom.header().frame_id("world");
  odom.child_frame_id("base_link");
  odom.pose().pose().orientation().w(1.0);
  const auto period = std::chrono::duration<double>(1.0 / rate_hz);
  auto next = std::chrono::steady_clock::now();
  const auto give_up = next + std::chrono::duration<double>(3.0 * samples / rate_hz + 30.0);
  uint64_t sent = 0;
  while (peer.running() && std::chrono::steady_clock::now() < give_up) {
    const auto now = std::chrono::system_clock::now().time_since_epoch();
    const auto ns = std::chrono::duration_cast<std::chrono::nanoseconds>(now).count();
    odom.header().stamp().sec(static_cast<int32_t>(ns / 1000000000));
    odom.header().stamp().nanosec(static_cast<uint32_t>(ns % 1000000000));
    odom.pose().pose().position().x(static_cast<double>(sent));
    w.write(odom);
    ++sent;
    next += std::chrono::duration_cast<std::chrono::steady_clock::duration>(period);
    std::this_thread::sleep_until(next);
  }
  if (!peer.wait(5.0) || peer.exit_code() != 0) {
    std::cerr << "the Cyclone reader did not finish (exit " << peer.exit_code() << ")\n";
    return 1;
  }
  std::ifstream in(out);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  std::remove(out.c_str());
  const auto j = nlohmann::json::parse(last, nullptr, false);
  if (j.is_discarded() || !j.contains("latency")) {
    std::cerr << "no latency result from the Cyclone reader: '" << last << "'\n";
    return 1;
  }
  auto r = j.at("latency");
  r["sent"] = sent;
  r["rate_hz"] = rate_hz;
  if (as_json) {
    std::cout << r.dump() << "\n";
  } else {
    std::cout << "Fast DDS -> Cyclone DDS, /vlrr/odom (nav_msgs/Odometry, " << samples << " samples at " << rate_hz
              << " Hz, UDP loopback)\n"
              << "  p50 " << r["p50_us"].get<double>() << " us   p90 " << r["p90_us"].get<double>() << " us   p99 "
              << r["p99_us"].get<double>() << " us   min " << r["min_us"].get<double>() << " us   max "
              << r["max_us"].get<double>() << " us   (sent " << sent << ", taken " << r["n"].get<int>() << ")\n";
  }
  return 0;
}
