// vlrr bench operator: the latency of the operator's commands, from `hold` written on
// /vlrr/operator/command to the first approved output that obeys it (the fallback's, not the
// proposal's), through a real vlrr-safety-monitor child over loopback DDS, while a feeder
// publishes a hovering vehicle's odometry and hover proposals at 100 Hz. Each hold is
// followed by a resume (the proposals pass again after the monitor's short hysteresis);
// the last round is a kill, timed the same way (motors at their minimum).
// Goal (issue 21): p99 <= 50 ms on loopback.
#include <nlohmann/json.hpp>

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <iostream>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "models/params.hpp"
#include "models/quadrotor.hpp"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "participants/cli/child_bench.hpp"
#include "participants/cli/commands.hpp"
#include "participants/cli/synthetic_load.hpp"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/base/process.hpp"
#include "participants/lib/base/topics.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/dds/dds.hpp"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/OperatorCommandPubSubTypes.h"

namespace vlrr::cli {

namespace {

struct OperatorBenchArgs {
  ChildBenchOptions bench;  // --qos, --domain, --json
  int rounds = 50;
};

int do_bench_operator(OperatorBenchArgs& a, Shutdown& sd) {
  a.bench.resolve();
  const std::string log = "/tmp/vlrr_bench_operator_" + std::to_string(getpid()) + ".log";
  ChildProcess mon(a.bench.child_argv("vlrr-safety-monitor"), log, log);
  const dds::QosOptions q = a.bench.qos();
  dds::Participant p("bench_operator", q);
  auto& odom = p.writer<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom());
  auto& proposed = p.writer<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(topics::control_proposed());
  auto& op = p.writer<vlrr_msgs::msg::dds_::OperatorCommand_PubSubType>(topics::operator_command());
  const models::VehicleParams vp;
  const SystemClock clock;
  std::mutex m;
  std::string last_source;
  double last_min_force = 0.0;
  int64_t last_at_ns = 0;
  std::condition_variable cv;
  p.reader<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(
      topics::control_approved(), [&](const vlrr_msgs::msg::dds_::MotorCommand_& c, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(m);
        last_source = c.source();
        last_min_force = *std::max_element(c.force_newton().begin(), c.force_newton().end());
        last_at_ns = clock.now_ns();
        cv.notify_all();
      });
  std::atomic<bool> stop{false};
  std::thread feeder([&] {
    uint64_t seq = 0;
    const models::State x = models::hover_state(Eigen::Vector3d(0, 0, 1));
    while (!stop) {
      const int64_t now = clock.now_ns();
      odom.write(convert::to_odometry(x, now));
      proposed.write(convert::to_motor_command(models::hover_input(vp), now, seq++, "bench"));
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  });
  struct StopFeeder {
    std::atomic<bool>& stop;
    std::thread& t;
    ~StopFeeder() {
      stop = true;
      t.join();
    }
  } stop_feeder{stop, feeder};
  // Waits until pred(source, max force) holds for an output received after t0; its time.
  auto wait_for = [&](int64_t t0, auto pred, double timeout_s) -> int64_t {
    std::unique_lock<std::mutex> l(m);
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (!(last_at_ns >= t0 && pred(last_source, last_min_force))) {
      if (sd.requested() || cv.wait_until(l, until) == std::cv_status::timeout) return -1;
    }
    return last_at_ns;
  };
  auto send = [&](std::uint8_t code, uint32_t seq) {
    const int64_t now = clock.now_ns();
    op.write(convert::to_operator_command(code, now, "vlrr bench operator", seq));
    return now;
  };
  const auto proposal = [](const std::string& s, double) { return s == "bench"; };
  const auto fallback = [](const std::string& s, double) { return s.rfind("fallback", 0) == 0; };
  if (wait_for(0, proposal, 30.0) < 0 || !op.wait_for_matched(1, 10.0))
    throw std::runtime_error("the safety monitor did not pass the proposals in 30 s; see " + log);
  std::vector<double> hold_ms;
  uint32_t seq = 0;
  for (int r = 0; r < a.rounds && !sd.requested(); ++r) {
    const int64_t t0 = send(1, ++seq);
    const int64_t t1 = wait_for(t0, fallback, 5.0);
    if (t1 < 0) throw std::runtime_error("hold " + std::to_string(r) + ": not obeyed in 5 s; see " + log);
    hold_ms.push_back(1e-6 * static_cast<double>(t1 - t0));
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    const int64_t t2 = send(2, ++seq);
    if (wait_for(t2, proposal, 5.0) < 0) throw std::runtime_error("resume " + std::to_string(r) + ": no proposal passed in 5 s");
  }
  const double min_f = vp.motor_force_min_N;
  const int64_t tk = send(4, ++seq);
  const int64_t tk1 = wait_for(tk, [min_f](const std::string&, double f) { return f <= min_f + 1e-9; }, 5.0);
  const double kill_ms = tk1 < 0 ? -1.0 : 1e-6 * static_cast<double>(tk1 - tk);
  mon.signal(SIGTERM);
  mon.wait(5.0);
  nlohmann::json j{{"rounds", hold_ms.size()},
                   {"hold_ms", {{"p50", nearest_rank_quantile(hold_ms, 0.5)}, {"p99", nearest_rank_quantile(hold_ms, 0.99)},
                                {"max", hold_ms.empty() ? 0.0 : *std::max_element(hold_ms.begin(), hold_ms.end())}}},
                   {"kill_ms", kill_ms},
                   {"goal_p99_ms", 50.0}};
  if (a.bench.json) {
    std::cout << j.dump() << std::endl;
  } else {
    std::printf("operator command -> first obeying approved output, %zu holds: p50 %.2f ms, p99 %.2f ms, max %.2f ms; "
                "kill %.2f ms (goal p99 <= 50 ms)\n",
                hold_ms.size(), j["hold_ms"]["p50"].get<double>(), j["hold_ms"]["p99"].get<double>(),
                j["hold_ms"]["max"].get<double>(), kill_ms);
  }
  return kill_ms >= 0 ? 0 : 1;
}

}  // namespace

void add_bench_operator_command(CLI::App* bench, Context& ctx) {
  auto a = std::make_shared<OperatorBenchArgs>();
  CLI::App* c = bench->add_subcommand(
      "operator", "latency of hold and kill through a vlrr-safety-monitor child: command to first obeying output");
  c->add_option("--rounds", a->rounds, "hold/resume rounds")->check(CLI::Range(1, 100000))->capture_default_str();
  a->bench.add_to(c);
  c->callback([&ctx, a] { guarded(ctx, "vlrr bench operator", [&] { return do_bench_operator(*a, ctx.shutdown); }); });
}

}  // namespace vlrr::cli
