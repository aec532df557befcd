// End to end over real processes and sockets: the simulator's Vicon datagrams through
// vlrr-mocap-ingest give /vlrr/odom matching the simulator's ground truth.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <fstream>
#include <mutex>

#include "models/params.hpp"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "participants/lib/base/clock.hpp"
#include "participants/lib/dds/convert.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"

namespace vlrr {
namespace {

using testing::Process;

struct Stamped {
  int64_t t_ns;
  models::State x;
};

std::string write_file(const std::string& name, const std::string& text) {
  const std::string p = "/tmp/vlrr_test_" + std::to_string(getpid()) + "_" + name;
  std::ofstream(p) << text;
  return p;
}

// GIVEN simulator and ingest processes WHEN the vehicle climbs under a steady command
// THEN every odometry sample is within 1 cm of the truth at its stamp, and once the
// estimator has settled its velocity follows the truth within 0.1 m/s for 95 % of samples
// and within 0.2 m/s for all. (The simulator adds 0.5 mm position noise; on a loaded
// 2-core CI machine one sample in a few hundred reached 0.102 m/s, so the tail is bounded
// separately rather than every sample held to the typical figure.)
TEST(MocapEndToEnd, GivenSimulatorAndIngestThenOdomMatchesTruth) {
  const int port = 20000 + static_cast<int>(getpid() % 20000);
  const std::string qos = testing::local_qos();
  const std::map<std::string, std::string> env = {{"ROS_DOMAIN_ID", std::to_string(testing::test_domain())}};
  const std::string sim_cfg = write_file("sim.yaml", "mocap: {port: " + std::to_string(port) + ", latency_s: 0.002}\n");
  const std::string ing_cfg =
      write_file("ingest.yaml", "port: " + std::to_string(port) + "\nbind_address: 127.0.0.1\n"
                                "mocap: {stream_rate_hz: 200, latency_s: 0.002}\n");
  dds::QosOptions q;
  q.qos_file = qos;
  q.domain = testing::test_domain();
  std::mutex m;  // what the reader callbacks touch, declared before the participant (outlives it)
  std::vector<Stamped> odom, truth;
  dds::Participant p("test_mocap_e2e", q);
  p.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::odom(), [&](const auto& s, const dds::SampleMeta&) {
    std::lock_guard<std::mutex> l(m);
    odom.push_back({convert::from_time(s.header().stamp()), convert::from_odometry(s)});
  });
  p.reader<nav_msgs::msg::dds_::Odometry_PubSubType>(topics::sim_truth(), [&](const auto& s, const dds::SampleMeta&) {
    std::lock_guard<std::mutex> l(m);
    truth.push_back({convert::from_time(s.header().stamp()), convert::from_odometry(s)});
  });
  auto& cmd = p.writer<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(topics::control_approved());

  Process ingest({"vlrr-mocap-ingest", "--qos", qos, "--config", ing_cfg}, env);
  Process sim({"vlrr-simulator", "--qos", qos, "--config", sim_cfg}, env);
  ASSERT_TRUE(cmd.wait_for_matched(1, 30.0)) << sim.err();
  ASSERT_TRUE(testing::eventually(
      [&] {
        std::lock_guard<std::mutex> l(m);
        return !odom.empty() && !truth.empty();
      },
      30.0))
      << ingest.err() << sim.err();
  // climb: 8 % over hover thrust for 1.2 s (a = ~0.75 m/s² less drag), at 100 Hz
  const models::VehicleParams vp;
  const models::Input u = models::Input::Constant(vp.hover_force_N() * 1.08);
  const SystemClock clock;
  for (int i = 0; i < 120; ++i) {
    cmd.write(convert::to_motor_command(u, clock.now_ns(), static_cast<uint64_t>(i), "test"));
    usleep(10000);
  }
  sim.signal(SIGTERM);
  ingest.signal(SIGTERM);
  ASSERT_TRUE(sim.wait(5.0));
  ASSERT_TRUE(ingest.wait(5.0));
  EXPECT_EQ(sim.exit_code(), 0) << sim.err();
  EXPECT_EQ(ingest.exit_code(), 0) << ingest.err();

  std::lock_guard<std::mutex> l(m);
  ASSERT_GT(odom.size(), 150u);
  ASSERT_GT(truth.size(), 80u);
  const double climbed = truth.back().x[models::kP + 2] - truth.front().x[models::kP + 2];
  EXPECT_GT(climbed, 0.2) << "the vehicle must have moved for this test to mean something";
  // Truth is sampled when the simulator publishes it; interpolate it at each odom stamp.
  int compared = 0, vel_compared = 0, vel_over = 0;
  for (const auto& o : odom) {
    for (std::size_t k = 1; k < truth.size(); ++k) {
      if (truth[k - 1].t_ns <= o.t_ns && o.t_ns <= truth[k].t_ns) {
        const double span = static_cast<double>(truth[k].t_ns - truth[k - 1].t_ns);
        const double a = span > 0 ? static_cast<double>(o.t_ns - truth[k - 1].t_ns) / span : 0.0;
        const models::State xt = (1 - a) * truth[k - 1].x + a * truth[k].x;
        EXPECT_LT((o.x.segment<3>(models::kP) - xt.segment<3>(models::kP)).norm(), 0.01) << "at " << o.t_ns;
        ++compared;
        if (o.t_ns - odom.front().t_ns > 300'000'000) {  // estimator settled
          const double ev = (o.x.segment<3>(models::kV) - xt.segment<3>(models::kV)).norm();
          EXPECT_LT(ev, 0.2) << "at " << o.t_ns;
          if (ev >= 0.1) ++vel_over;
          ++vel_compared;
        }
        break;
      }
    }
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(vel_compared, 50);
  EXPECT_LE(vel_over, vel_compared / 20) << vel_over << " of " << vel_compared << " velocity samples off by >= 0.1 m/s";
}

}  // namespace
}  // namespace vlrr
