// Recorded-topic playback tests (issue 9, part 4 a-c). The test records real scene-1
// missions over DDS with `vlrr bag record --all` beside `vlrr mission run`: one with the
// `default` NMPC preset, which over DDS gets vetoed often, so the recording holds
// approvals and vetoes; one with the `paper` preset (the mission's own). Then it replays parts of that bag into one participant at a time,
// each started with --use-sim-time and fed /clock by `vlrr bag play --clock`, so the
// recorded stamps are fresh to it exactly as they were in flight:
//   (a) odometry, plan, proposals and predicted paths into the safety monitor alone: its
//       approvals and vetoes match the recording;
//   (b) odometry and plan into the NMPC alone: its commands match the recorded ones;
//   (c) the same as (a) with odometry cut out of the bag twice: the monitor brakes on the
//       short dropout and comes back, lands on the long one, and never stops commanding.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <thread>

#include "participants/lib/bag/reader.hpp"
#include "participants/lib/bag/writer.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/topics.hpp"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"
#include "vlrr_msgs/msg/MotorCommandPubSubTypes.h"
#include "vlrr_msgs/msg/SafetyStatusPubSubTypes.h"

namespace vlrr {
namespace {

namespace fs = std::filesystem;
using testing::Process;
using Forces = std::array<double, 4>;
namespace SafetyConst = vlrr_msgs::msg::SafetyStatus_Constants;

constexpr int64_t kSec = 1'000'000'000;

using testing::local_qos;
std::map<std::string, std::string> test_env() {
  return {{"ROS_DOMAIN_ID", std::to_string(testing::test_domain())}, {"VLRR_QOS_DIR", testing::source_dir() + "/qos"}};
}

int64_t stamp_ns(const builtin_interfaces::msg::dds_::Time_& t) {
  return static_cast<int64_t>(t.sec()) * kSec + static_cast<int64_t>(t.nanosec());
}

template <class PST>
typename PST::type decode(const std::vector<uint8_t>& bytes) {
  PST pst;
  typename PST::type out;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<uint32_t>(bytes.size()));
  std::memcpy(payload.data, bytes.data(), bytes.size());
  payload.length = static_cast<uint32_t>(bytes.size());
  if (!pst.deserialize(&payload, &out)) throw std::runtime_error(std::string("undecodable ") + pst.getName() + " in the bag");
  return out;
}

struct Command {
  int64_t stamp_ns = 0;  // the sender's stamp (in a replay: sim time, the recording's)
  std::string source;
  Forces force_N{};
  int64_t received_ns = 0;  // wall time it arrived here (replays only)
};

Command to_command(const vlrr_msgs::msg::dds_::MotorCommand_& m) {
  return {stamp_ns(m.stamp()), m.source(), m.force_newton()};
}

std::vector<Command> bag_commands(const std::string& dir, const std::string& topic) {
  bag::Reader r(dir);
  r.open({topic});
  std::vector<Command> out;
  bag::BagMessage m;
  while (r.next(m)) out.push_back(to_command(decode<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(m.data)));
  return out;
}

// Copies a bag without the messages of `topic` stamped inside any of `cuts` ([from, to) ns).
void copy_without(const std::string& from, const std::string& to, const std::string& topic,
                  const std::vector<std::pair<int64_t, int64_t>>& cuts) {
  bag::Reader r(from);
  bag::WriterOptions wo;
  wo.uri = to;
  bag::Writer w(wo);
  std::vector<std::size_t> index;
  for (const auto& t : r.topics()) index.push_back(w.add_topic(t));
  bag::BagMessage m;
  while (r.next(m)) {
    const bool cut = r.topics()[m.topic].name == topic &&
                     std::any_of(cuts.begin(), cuts.end(), [&](const auto& c) {
                       return m.timestamp_ns >= c.first && m.timestamp_ns < c.second;
                     });
    if (!cut) w.write(index[m.topic], m.timestamp_ns, m.data);
  }
  w.close();
}

// A recorded flight: one per preset per test program, shared by the tests.
struct Recording {
  std::string root, bag, out;
  bool ok = false;
  std::string why;
};

// Vetoes the recorded monitor reported last (its SafetyStatus counter).
uint64_t recorded_vetoes(const std::string& bag_dir) {
  bag::Reader r(bag_dir);
  r.open({"/vlrr/safety/status"});
  bag::BagMessage m;
  uint64_t vetoed = 0;
  while (r.next(m)) vetoed = decode<vlrr_msgs::msg::dds_::SafetyStatus_PubSubType>(m.data).vetoed();
  return vetoed;
}

// `preset`: the NMPC preset flown. `deterministic`: the NMPC's solves capped by iterations
// only (CPU-time cap 0.5 s), so a replay can compute what the flight computed: a solve
// capped by CPU time ends where the machine's load says, and the next solve warm-starts
// from it, so a replay on another machine, or the same one busier, takes another path.
// min_vetoes: the flight must hold at least this many vetoes for the test to mean
// something; the default preset usually gets 100-270 over DDS but a calm flight can get
// none. The recording is the tests' precondition, not their check (mission_e2e_test checks
// flights), so up to three flights are recorded to get one that finished, was heard by the
// recorder (over 200 proposals) and has enough vetoes (the default preset is not yet robust
// over DDS: issue 4).
Recording& recording(const std::string& preset, bool deterministic = false, uint64_t min_vetoes = 0) {
  static std::map<std::string, Recording> recs;
  const std::string key = preset + (deterministic ? "_iter" : "");
  if (auto it = recs.find(key); it != recs.end()) return it->second;
  Recording& rec = recs[key];
  for (int attempt = 0; attempt < 3; ++attempt) {
    rec = [&] {
      Recording r;
      r.root = "/tmp/vlrr_replay_" + std::to_string(getpid()) + "_" + key;
      fs::remove_all(r.root);
      fs::create_directories(r.root);
      r.bag = r.root + "/flight";
      r.out = r.root + "/mission";
      Process recorder({"vlrr", "bag", "record", "--all", "-o", r.bag, "--qos", local_qos()}, test_env());
      if (!testing::eventually([&] { return fs::exists(r.bag + "/flight_0.db3") || !recorder.running(); }, 20.0)) {
        r.why = "the recorder did not start: " + recorder.err();
        return r;
      }
      std::vector<std::string> args = {"vlrr", "mission", "run", "--scene", testing::source_dir() + "/scenes/scene1.yaml",
                                       "--preset", preset, "--out", r.out, "--domain",
                                       std::to_string(testing::test_domain()), "--timeout", "40", "--no-plots", "--quiet",
                                       "--json"};
      if (deterministic) {
        fs::create_directories(r.root + "/config_dir");
        std::ofstream(r.root + "/config_dir/nmpc.yaml") << "nmpc:\n  solver:\n    max_cpu_time_s: 0.5\n";
        args.insert(args.end(), {"--config-dir", r.root + "/config_dir"});
      }
      Process mission(args);
      const bool finished = mission.wait(150.0);
      recorder.signal(SIGINT);
      const bool rec_stopped = recorder.wait(15.0);
      if (!finished || mission.exit_code() != 0) {
        r.why = "the mission to record failed: " + mission.out() + mission.err();
        return r;
      }
      if (!rec_stopped || recorder.exit_code() != 0) {
        r.why = "the recorder did not stop cleanly: " + recorder.err();
        return r;
      }
      r.ok = true;
      // The recorder must have heard the flight: under load its readers can match the NMPC's
      // writer seconds late (discovery's second round), and a bag missing most proposals
      // cannot be compared (measured once: 183 of ~440).
      uint64_t proposals = 0;
      const bag::Reader heard(r.bag);
      for (const auto& t : heard.topics())
        if (t.name == "/vlrr/control/proposed") proposals = t.message_count;
      if (proposals <= 200) {
        r.ok = false;
        r.why = "the recorder heard only " + std::to_string(proposals) + " proposals of the flight";
        return r;
      }
      const uint64_t vetoes = recorded_vetoes(r.bag);
      if (vetoes < min_vetoes) {
        r.ok = false;
        r.why = "the recorded flight had fewer than " + std::to_string(min_vetoes) + " vetoes (" +
                std::to_string(vetoes) + ")";
      }
      return r;
    }();
    if (rec.ok) break;
    rec.why = "attempt " + std::to_string(attempt + 1) + " of 3: " + rec.why;
  }
  return rec;
}

// Removes the recordings when the program ends.
class RemoveRecordings : public ::testing::Environment {
 public:
  void TearDown() override {
    if (std::getenv("VLRR_KEEP_RECORDINGS")) return;  // to look into a failure
    for (const char* preset : {"default", "paper_iter"})
      fs::remove_all("/tmp/vlrr_replay_" + std::to_string(getpid()) + "_" + preset);
  }
};
const auto* const kRemoveRecordings = ::testing::AddGlobalTestEnvironment(new RemoveRecordings);

// What a replay into one participant produced, heard by this test's own participant.
struct Heard {
  std::mutex mutex;
  std::vector<Command> approved, proposed;
  std::vector<vlrr_msgs::msg::dds_::SafetyStatus_> status;
  std::string log;  // the replayed participant's event lines (config dump left out)
};

// Starts `participant` (with --use-sim-time and its mission config), plays `topics` of
// `bag_dir` into it with /clock, and collects what it publishes.
void replay(const std::string& exe, const std::string& config, const std::string& bag_dir,
            const std::vector<std::string>& topics, Heard& heard) {
  dds::Participant p("test_replay", testing::local_qos_options());
  p.reader<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(
      topics::control_approved(), [&](const auto& m, const dds::SampleMeta& meta) {
        std::lock_guard<std::mutex> l(heard.mutex);
        heard.approved.push_back(to_command(m));
        heard.approved.back().received_ns = meta.reception_time_ns;
      });
  p.reader<vlrr_msgs::msg::dds_::MotorCommand_PubSubType>(
      topics::control_proposed(), [&](const auto& m, const dds::SampleMeta&) {
        std::lock_guard<std::mutex> l(heard.mutex);
        heard.proposed.push_back(to_command(m));
      });
  p.reader<vlrr_msgs::msg::dds_::SafetyStatus_PubSubType>(topics::safety_status(),
                                                           [&](const auto& m, const dds::SampleMeta&) {
                                                             std::lock_guard<std::mutex> l(heard.mutex);
                                                             heard.status.push_back(m);
                                                           });
  Process node({exe, "--qos", local_qos(), "--use-sim-time", "--config", config}, test_env());
  std::vector<std::string> play = {"vlrr", "bag", "play", bag_dir, "--qos", local_qos(), "--clock", "100",
                                   "--wait-for-readers", "30", "--topics"};
  play.insert(play.end(), topics.begin(), topics.end());
  Process player(play, test_env());
  ASSERT_TRUE(player.wait(90.0)) << "vlrr bag play did not finish";
  EXPECT_EQ(player.exit_code(), 0) << player.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  node.signal(SIGTERM);
  ASSERT_TRUE(node.wait(10.0)) << exe << " did not stop on SIGTERM";
  EXPECT_EQ(node.exit_code(), 0) << node.err();
  std::istringstream lines(node.err() + node.out());
  std::lock_guard<std::mutex> l(heard.mutex);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] == '[') heard.log += line.substr(0, 200) + "\n";
}

const std::vector<std::string> kMonitorInputs = {"/vlrr/odom", "/vlrr/mission/plan", "/vlrr/control/proposed",
                                                 "/vlrr/nmpc/path"};

// Which recorded proposals a monitor passed: approvals that pass a proposal carry its
// forces exactly; proposals whose forces another proposal repeats are left out.
struct Verdicts {
  std::vector<int64_t> proposal_stamps;  // the unambiguous proposals
  std::set<int64_t> approved;            // ... of which passed
};

Verdicts verdicts(const std::vector<Command>& proposals, const std::vector<Command>& approved) {
  std::map<Forces, int> uses;
  for (const auto& p : proposals) ++uses[p.force_N];
  std::map<Forces, int64_t> stamp_of;
  Verdicts v;
  for (const auto& p : proposals) {
    if (uses[p.force_N] != 1) continue;
    stamp_of[p.force_N] = p.stamp_ns;
    v.proposal_stamps.push_back(p.stamp_ns);
  }
  for (const auto& a : approved) {
    if (a.source.rfind("fallback", 0) == 0) continue;
    if (auto it = stamp_of.find(a.force_N); it != stamp_of.end()) v.approved.insert(it->second);
  }
  return v;
}

// (a) GIVEN a recorded flight with approvals and vetoes WHEN its odometry, plan, proposals
// and predicted paths are replayed into a fresh safety monitor THEN the monitor passes
// the proposals the recorded one passed and vetoes the ones it vetoed. The replay itself
// is repeatable (two replays of one bag gave the same verdicts); against the flight it
// differs where a rollout sat at the keep-out margin and the odometry's age at the
// decision differed by a sample: one flip there holds for the hysteresis time, and the
// monitor predicts the vehicle forward with the commands it sent itself, so a flip can
// carry into the next decisions: a whole veto episode (~0.4 s, ~45 proposals) or two can
// come or go. Measured over eight replays: 80-99.7 % of approvals and 76-100 % of vetoes
// again. The bounds catch a monitor that passes or vetoes wholesale, or a changed rule
// that moves many decisions; a margin shift of a few centimetres may stay inside them.
TEST(Replay, GivenRecordedFlightWhenReplayedIntoMonitorThenVerdictsMatch) {
  Recording& r = recording("default", false, 20);
  ASSERT_TRUE(r.ok) << r.why;
  const auto proposals = bag_commands(r.bag, "/vlrr/control/proposed");
  const Verdicts recorded = verdicts(proposals, bag_commands(r.bag, "/vlrr/control/approved"));
  const std::size_t rec_vetoed = recorded.proposal_stamps.size() - recorded.approved.size();
  ASSERT_GT(recorded.proposal_stamps.size(), 200u);
  ASSERT_GE(rec_vetoed, 10u) << "the recorded flight had too few vetoes for this test to mean something";

  Heard heard;
  replay(testing::bin("vlrr-safety-monitor"), r.out + "/config/safety_monitor.yaml", r.bag, kMonitorInputs, heard);
  std::lock_guard<std::mutex> l(heard.mutex);
  const Verdicts replayed = verdicts(proposals, heard.approved);
  std::size_t pass_kept = 0, veto_kept = 0;
  for (const int64_t s : recorded.proposal_stamps) {
    const bool was = recorded.approved.count(s) > 0, is = replayed.approved.count(s) > 0;
    if (was && is) ++pass_kept;
    if (!was && !is) ++veto_kept;
  }
  const double pass_rate = static_cast<double>(pass_kept) / static_cast<double>(recorded.approved.size());
  const double veto_rate = static_cast<double>(veto_kept) / static_cast<double>(rec_vetoed);
  std::printf("replayed monitor: %zu of %zu recorded approvals passed again (%.1f %%), %zu of %zu vetoes vetoed again "
              "(%.1f %%)\n",
              pass_kept, recorded.approved.size(), 100 * pass_rate, veto_kept, rec_vetoed, 100 * veto_rate);
  EXPECT_GE(pass_rate, 0.7);
  EXPECT_GE(veto_rate, 0.6);
  EXPECT_GE(static_cast<double>(pass_kept + veto_kept) / static_cast<double>(recorded.proposal_stamps.size()), 0.75);
}

// (b) GIVEN the recorded paper-preset flight WHEN its odometry and plan are replayed into a
// fresh NMPC THEN its commands follow the recorded ones: the same at the same (recorded)
// time for most of the flight (measured: median 0.035-0.13 N, 62-88 % within 0.2 N; since
// the node keeps a plan that comes before the first odometry: 0.002 N, 98 %. Perception
// answering in 10 ms put the plan ahead of the odometry in the bag, and the replayed NMPC
// dropped it: median 2.0 N, as against a wrong target).
// The flight is recorded with solves capped by iterations only (see recording()); what
// is left is which odometry sample each 100 Hz tick saw. With CPU-time caps (the mission
// default) the same replay measured median 0.11-2.0 N: a capped solve warm-starts the next
// from wherever the load stopped it, and around an obstacle one branch taken differently
// stays different, since the replayed NMPC does not fly the vehicle.
TEST(Replay, GivenRecordedFlightWhenReplayedIntoNmpcThenCommandsMatch) {
  Recording& r = recording("paper", true);
  ASSERT_TRUE(r.ok) << r.why;
  auto recorded = bag_commands(r.bag, "/vlrr/control/proposed");
  ASSERT_GT(recorded.size(), 200u);
  std::sort(recorded.begin(), recorded.end(), [](const Command& a, const Command& b) { return a.stamp_ns < b.stamp_ns; });

  Heard heard;
  replay(testing::bin("vlrr-nmpc"), r.out + "/config/nmpc.yaml", r.bag, {"/vlrr/odom", "/vlrr/mission/plan"}, heard);
  std::lock_guard<std::mutex> l(heard.mutex);
  std::vector<double> err_N;
  for (const auto& c : heard.proposed) {
    auto it = std::lower_bound(recorded.begin(), recorded.end(), c.stamp_ns,
                               [](const Command& a, int64_t t) { return a.stamp_ns < t; });
    const Command* best = nullptr;
    for (auto j : {it, it == recorded.begin() ? it : it - 1})
      if (j != recorded.end() && (!best || std::llabs(j->stamp_ns - c.stamp_ns) < std::llabs(best->stamp_ns - c.stamp_ns)))
        best = &*j;
    if (!best || std::llabs(best->stamp_ns - c.stamp_ns) > 20'000'000) continue;  // outside the recorded flight
    double e = 0;
    for (int k = 0; k < 4; ++k) e = std::max(e, std::abs(c.force_N[k] - best->force_N[k]));
    err_N.push_back(e);
  }
  ASSERT_GT(err_N.size(), recorded.size() * 8 / 10) << "the replayed NMPC commanded over too little of the flight";
  std::sort(err_N.begin(), err_N.end());
  const double median = err_N[err_N.size() / 2];
  const double within =
      static_cast<double>(std::lower_bound(err_N.begin(), err_N.end(), 0.2) - err_N.begin()) / static_cast<double>(err_N.size());
  std::printf("replayed NMPC: %zu commands compared, largest motor difference median %.4f N, %.1f %% within 0.2 N\n",
              err_N.size(), median, 100 * within);
  // Against a wrong model, frame or target the same comparison gives a median of 2-3 N and
  // 3-9 % within 0.2 N.
  EXPECT_LT(median, 0.25) << "replayed NMPC's log:\n" << heard.log << "recorded mission: " << r.out;
  EXPECT_GE(within, 0.45);
}

// (c) GIVEN the recorded flight with odometry cut for 0.3 s mid-flight and for good 1.6 s
// before the end WHEN replayed into a fresh safety monitor THEN it brakes with ODOM_STALE
// during the short cut and passes proposals again after it, lands on the long one once
// odometry has been lost for odom_lost_land_s (1 s), and commands without a gap throughout.
TEST(Replay, GivenMocapDropoutsWhenReplayedIntoMonitorThenBrakesRecoversAndLands) {
  Recording& r = recording("default", false, 20);
  ASSERT_TRUE(r.ok) << r.why;
  bag::Reader odom(r.bag);
  odom.open({"/vlrr/odom"});
  bag::BagMessage m;
  int64_t first = 0, last = 0;
  std::vector<std::pair<int64_t, int64_t>> stamps;  // (bag time, header stamp) of each odometry sample
  for (bool any = false; odom.next(m); any = true) {
    if (!any) first = m.timestamp_ns;
    last = m.timestamp_ns;
    const YAML::Node o = idl::Schema::builtin().decode("nav_msgs::msg::dds_::Odometry_", m.data.data(), m.data.size());
    stamps.emplace_back(m.timestamp_ns, o["header"]["stamp"]["sec"].as<int64_t>() * kSec +
                                            o["header"]["stamp"]["nanosec"].as<int64_t>());
  }
  ASSERT_GT(last - first, 3 * kSec) << "the recorded flight is too short";
  const int64_t short_from = first + (last - first) * 3 / 10, short_to = short_from + 3 * kSec / 10;
  const int64_t long_from = last - 16 * kSec / 10;
  // The monitor counts the loss from the stamp of the last odometry it had, which on a loaded
  // machine the recorder heard up to a few hundred ms after it was stamped (measured: 0.33 s):
  // the landing is due odom_lost_land_s after that stamp, not after the cut in bag time.
  int64_t last_kept_stamp = first;
  for (const auto& [t, stamp] : stamps)
    if (t < long_from) last_kept_stamp = stamp;
  const std::string cut = r.root + "/dropout";
  fs::remove_all(cut);
  copy_without(r.bag, cut, "/vlrr/odom", {{short_from, short_to}, {long_from, last + kSec}});

  Heard heard;
  replay(testing::bin("vlrr-safety-monitor"), r.out + "/config/safety_monitor.yaml", cut, kMonitorInputs, heard);
  std::lock_guard<std::mutex> l(heard.mutex);
  ASSERT_FALSE(heard.status.empty());
  bool stale_in_short = false, pass_after_short = false, land_too_early = false, landed = false;
  for (const auto& s : heard.status) {
    const int64_t t = stamp_ns(s.stamp());
    const bool stale = (s.reasons() & SafetyConst::REASON_ODOM_STALE) != 0;
    if (t >= short_from && t <= short_to + kSec / 10 && stale && s.state() == SafetyConst::STATE_BRAKE)
      stale_in_short = true;
    if (t > short_to && t < long_from && s.state() == SafetyConst::STATE_PASS) pass_after_short = true;
    const bool landing = s.state() == SafetyConst::STATE_LAND || s.state() == SafetyConst::STATE_LANDED;
    if (landing && t < last_kept_stamp + 9 * kSec / 10) land_too_early = true;
    if (landing && t >= long_from + kSec) landed = true;
  }
  EXPECT_TRUE(stale_in_short) << "no BRAKE with ODOM_STALE during the short dropout";
  EXPECT_TRUE(pass_after_short) << "never back to PASS after the short dropout";
  EXPECT_FALSE(land_too_early) << "landed before odometry had been lost for 1 s";
  EXPECT_TRUE(landed) << "did not land on the long dropout";

  // Commands never stop (on the wall clock: what a vehicle would feel), and inside the
  // short cut they come from the fallback.
  std::vector<Command> in_short;
  int64_t worst_gap = 0, prev = 0;
  for (const auto& c : heard.approved) {
    if (c.stamp_ns < first + kSec / 2 || c.stamp_ns > last) continue;  // from steady flight to the bag's end
    if (prev) worst_gap = std::max(worst_gap, c.received_ns - prev);
    prev = c.received_ns;
    if (c.stamp_ns >= short_from + kSec / 10 && c.stamp_ns < short_to) in_short.push_back(c);
  }
  EXPECT_LT(worst_gap, 50'000'000) << "a " << worst_gap / 1e6 << " ms gap in approved commands";
  ASSERT_GT(in_short.size(), 10u);
  for (const auto& c : in_short) EXPECT_EQ(c.source.rfind("fallback", 0), 0u) << c.source << " passed with stale odometry";
}

}  // namespace
}  // namespace vlrr
