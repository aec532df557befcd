// `vlrr bag` across processes: record what other processes publish, stop on SIGINT with
// nothing lost, play back byte for byte (also a bag ROS 2 recorded), and fail clearly on
// an unwritable output. Each test process uses its own DDS domain; bags go under /tmp.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <nlohmann/json.hpp>

#include "participants/lib/bag/reader.hpp"
#include "participants/lib/dds/dds.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/topics.hpp"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "tests/support/process.hpp"
#include "tests/support/dds_options.hpp"

namespace vlrr {
namespace {

namespace fs = std::filesystem;
using testing::Process;

using testing::local_qos;
std::map<std::string, std::string> test_env() {
  return {{"ROS_DOMAIN_ID", std::to_string(testing::test_domain())}, {"VLRR_QOS_DIR", testing::source_dir() + "/qos"}};
}
// The real ROS 2 bags: $VLRR_ROS2_BAGS, else ../shared/interop/ros2-bags beside the source tree.
std::string ros2_bags() {
  const char* d = std::getenv("VLRR_ROS2_BAGS");
  return d && *d ? d : testing::source_dir() + "/../shared/interop/ros2-bags";
}
dds::QosOptions qos() { return testing::local_qos_options(); }

class TempDir {
 public:
  TempDir() : root_("/tmp/vlrr_bag_process_" + std::to_string(getpid()) + "_" + std::to_string(serial_++)) {
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  ~TempDir() { fs::remove_all(root_); }
  std::string path(const std::string& rel) const { return root_ + "/" + rel; }

 private:
  static inline int serial_ = 0;
  std::string root_;
};

// `vlrr bag record --all -o dir [extra...]`, up once its bag file exists (its DDS participant
// follows); `extension` the storage's (.db3, .mcap).
std::unique_ptr<Process> start_recorder(const std::string& dir, const std::vector<std::string>& extra = {},
                                        const std::string& extension = ".db3") {
  std::vector<std::string> argv{"vlrr", "bag", "record", "--all", "-o", dir, "--qos", local_qos()};
  argv.insert(argv.end(), extra.begin(), extra.end());
  auto p = std::make_unique<Process>(argv, test_env());
  const std::string stem = fs::path(dir).filename().string();
  EXPECT_TRUE(testing::eventually([&] { return fs::exists(dir + "/" + stem + "_0" + extension) || !p->running(); }, 20.0))
      << p->err();
  return p;
}

// `vlrr bag info --json` of a bag, written to `json_path`; the parsed object.
nlohmann::json bag_info(const std::string& dir, const std::string& json_path) {
  Process info({"vlrr", "bag", "info", dir, "--json"}, test_env());
  EXPECT_TRUE(info.wait(15.0));
  EXPECT_EQ(info.exit_code(), 0) << info.err();
  std::ofstream(json_path) << info.out();
  return nlohmann::json::parse(info.out());
}

// tests/npm/mcap_check.mjs on a bag: the official MCAP reader's verdict; the decoded
// messages per topic (count, first, last) from its output file.
nlohmann::json mcap_check(const std::string& dir, const std::string& info_json, const std::string& out_json) {
  Process node({VLRR_NODE, testing::source_dir() + "/tests/npm/mcap_check.mjs", dir, info_json, out_json}, test_env());
  EXPECT_TRUE(node.wait(60.0)) << "node did not finish";
  EXPECT_EQ(node.exit_code(), 0) << node.out() << node.err();
  std::ifstream in(out_json);
  if (!in) return nlohmann::json::object();
  return nlohmann::json::parse(in);
}

void stop(Process& p, const char* what) {
  p.signal(SIGINT);
  ASSERT_TRUE(p.wait(15.0)) << what << " did not stop on SIGINT";
  EXPECT_EQ(p.exit_code(), 0) << what << ": " << p.err();
}

// `vlrr topic pub` of 20 NmpcStatus (iterations 7, "recorded") and 20 Odometry (`odom_yaml`)
// at 20 Hz, both to their end; then 0.3 s for the last samples to arrive.
void publish_samples(const std::string& odom_yaml) {
  Process status({"vlrr", "topic", "pub", "/vlrr/nmpc/status", "{iterations: 7, status_text: recorded}", "--qos",
                  local_qos(), "-r", "20", "-t", "20", "--wait", "20"},
                 test_env());
  Process odom({"vlrr", "topic", "pub", "/vlrr/odom", odom_yaml, "--qos", local_qos(), "-r", "20", "-t", "20", "--wait", "20"},
               test_env());
  ASSERT_TRUE(status.wait(30.0));
  ASSERT_TRUE(odom.wait(30.0));
  EXPECT_EQ(status.exit_code(), 0) << status.err();
  EXPECT_EQ(odom.exit_code(), 0) << odom.err();
  usleep(300 * 1000);
}

// Payloads per topic name, in order.
std::map<std::string, std::vector<std::vector<uint8_t>>> payloads(const std::string& dir) {
  bag::Reader r(dir);
  std::map<std::string, std::vector<std::vector<uint8_t>>> out;
  bag::BagMessage m;
  while (r.next(m)) out[r.topics()[m.topic].name].push_back(m.data);
  return out;
}

// GIVEN `vlrr bag record --all` WHEN `vlrr topic pub` sends 20 reliable and 20 best-effort
// samples and the recorder gets SIGINT THEN it exits 0 and `vlrr bag info --json` shows the
// topics with their types and counts (the reliable one exactly), the samples decodable.
TEST(BagProcess, GivenTopicPubWhenRecordedAndInterruptedThenInfoShowsCounts) {
  TempDir tmp;
  const std::string dir = tmp.path("rec");
  auto rec = start_recorder(dir);
  ASSERT_TRUE(rec->running()) << rec->err();
  publish_samples("{child_frame_id: base_link}");
  stop(*rec, "vlrr bag record");

  Process info({"vlrr", "bag", "info", dir, "--json"}, test_env());
  ASSERT_TRUE(info.wait(15.0));
  ASSERT_EQ(info.exit_code(), 0) << info.err();
  const auto j = nlohmann::json::parse(info.out());
  std::map<std::string, nlohmann::json> by_name;
  for (const auto& t : j["topics"]) by_name[t["name"].get<std::string>()] = t;
  ASSERT_TRUE(by_name.count("/vlrr/nmpc/status")) << j.dump();
  ASSERT_TRUE(by_name.count("/vlrr/odom")) << j.dump();
  EXPECT_EQ(by_name["/vlrr/nmpc/status"]["type"], "vlrr_msgs/msg/NmpcStatus");
  EXPECT_EQ(by_name["/vlrr/nmpc/status"]["message_count"], 20);
  EXPECT_EQ(by_name["/vlrr/odom"]["type"], "nav_msgs/msg/Odometry");
  EXPECT_GE(by_name["/vlrr/odom"]["message_count"].get<int>(), 15);  // best effort: on shared memory, all or nearly
  EXPECT_LE(by_name["/vlrr/odom"]["message_count"].get<int>(), 20);
  EXPECT_EQ(j["storage_identifier"], "sqlite3");
  EXPECT_EQ(j["version"], 5);

  const auto p = payloads(dir);
  const idl::Schema& schema = idl::Schema::builtin();
  for (const auto& bytes : p.at("/vlrr/nmpc/status")) {
    const YAML::Node s = schema.decode("vlrr_msgs::msg::dds_::NmpcStatus_", bytes.data(), bytes.size());
    EXPECT_EQ(s["iterations"].as<int>(), 7);
    EXPECT_EQ(s["status_text"].as<std::string>(), "recorded");
  }
}

// GIVEN a bag recorded from a writer here (a registry topic and one of a type no program
// knows) WHEN played into a second recorder THEN the second bag has the same topics, types
// and counts, and byte-identical payloads in the same order.
TEST(BagProcess, GivenRecordedBagWhenPlayedAndRecordedAgainThenPayloadsIdentical) {
  TempDir tmp;
  const std::string first = tmp.path("first"), second = tmp.path("second");
  const topics::TopicSpec opaque{"/test/opaque", "test_pkg/msg/Opaque", "reliable_volatile", 0, "test", {}};
  {
    auto rec = start_recorder(first);
    dds::Participant p("test_bag_writer", qos());
    auto& status = p.raw_writer(topics::nmpc_status());
    auto& blob = p.raw_writer(opaque);
    ASSERT_TRUE(status.wait_for_matched(1, 20.0)) << rec->err();
    ASSERT_TRUE(blob.wait_for_matched(1, 20.0)) << rec->err();
    const idl::Schema& schema = idl::Schema::builtin();
    for (int i = 0; i < 40; ++i) {
      YAML::Node v;
      v["iterations"] = i;
      v["status_text"] = "sample " + std::to_string(i);
      v["cost"] = 0.5 * i;
      dds::RawSample s;
      s.bytes = schema.encode("vlrr_msgs::msg::dds_::NmpcStatus_", v);
      ASSERT_TRUE(status.write(s));
      dds::RawSample o;
      o.bytes = {0, 1, 0, 0};
      for (int k = 0; k < 8 + i; ++k) o.bytes.push_back(static_cast<uint8_t>(i * 31 + k));
      ASSERT_TRUE(blob.write(o));
      usleep(25 * 1000);
    }
    ASSERT_TRUE(status.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)) ==
                ReturnCode_t::RETCODE_OK);
    ASSERT_TRUE(blob.raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0)) == ReturnCode_t::RETCODE_OK);
    stop(*rec, "first vlrr bag record");
  }
  const auto want = payloads(first);
  ASSERT_EQ(want.at("/vlrr/nmpc/status").size(), 40u);
  ASSERT_EQ(want.at("/test/opaque").size(), 40u);

  auto rec2 = start_recorder(second);
  Process play({"vlrr", "bag", "play", first, "--qos", local_qos(), "--rate", "2", "--wait-for-readers", "20"},
               test_env());
  ASSERT_TRUE(play.wait(40.0)) << play.err();
  EXPECT_EQ(play.exit_code(), 0) << play.err();
  usleep(300 * 1000);
  stop(*rec2, "second vlrr bag record");

  const auto got = payloads(second);
  EXPECT_EQ(got, want);
  bag::Reader r1(first), r2(second);
  ASSERT_EQ(r2.topics().size(), r1.topics().size());
  for (const auto& t : r1.topics()) {
    auto it = std::find_if(r2.topics().begin(), r2.topics().end(), [&](const bag::TopicInfo& x) { return x.name == t.name; });
    ASSERT_NE(it, r2.topics().end()) << t.name;
    EXPECT_EQ(it->type, t.type);
    EXPECT_EQ(it->message_count, t.message_count);
  }
  // Played with half the spacing: 40 messages 25 ms apart take about 0.5 s, not 1 s.
  EXPECT_LT(r2.metadata().duration_ns, r1.metadata().duration_ns);
}

// GIVEN the talker bag ROS 2 recorded, in sqlite3 and in MCAP, WHEN `vlrr bag play` plays its
// /topic THEN a typed std_msgs/String reader here receives the ten texts ROS 2 published, in order.
TEST(BagProcess, GivenRos2TalkerBagWhenPlayedThenTypedReaderGetsPublishedText) {
  for (const char* name : {"talker", "talker_mcap"}) {
    const std::string talker = ros2_bags() + "/" + name;
    ASSERT_TRUE(fs::is_directory(talker)) << talker << " missing (the shared ROS 2 bags)";
    dds::Participant p(std::string("test_listener_") + name, qos());
    std::mutex m;
    std::vector<std::string> texts;
    const topics::TopicSpec spec{"/topic", "std_msgs/msg/String", "reliable_volatile", 0, "test", {}};
    p.reader<std_msgs::msg::dds_::String_PubSubType>(spec, [&](const std_msgs::msg::dds_::String_& s, const dds::SampleMeta&) {
      std::lock_guard<std::mutex> l(m);
      texts.push_back(s.data());
    });
    Process play({"vlrr", "bag", "play", talker, "--topics", "/topic", "--rate", "2", "--qos", local_qos(),
                  "--wait-for-readers", "20"},
                 test_env());
    ASSERT_TRUE(play.wait(40.0)) << play.err();
    EXPECT_EQ(play.exit_code(), 0) << play.err();
    ASSERT_TRUE(testing::eventually(
        [&] {
          std::lock_guard<std::mutex> l(m);
          return texts.size() >= 10;
        },
        5.0))
        << name;
    std::vector<std::string> want;
    for (int i = 0; i < 10; ++i) want.push_back("Hello, world! " + std::to_string(i));
    std::lock_guard<std::mutex> l(m);
    EXPECT_EQ(texts, want) << name;
  }
}

// GIVEN `vlrr bag record --all --storage mcap` with zstd, then lz4, chunks WHEN `vlrr topic pub`
// sends 20 NmpcStatus and 20 Odometry and the recorder gets SIGINT; and GIVEN the MCAP talker
// bag ROS 2 recorded, converted by `vlrr bag convert` THEN the official MCAP reader (@mcap/core,
// tests/npm/mcap_check.mjs) opens each file from its summary, every CRC holds, the index and
// a linear read agree, every message decodes with the ros2msg schema the file holds
// (Foxglove's decoders), the counts equal `vlrr bag info --json`, and the values are what was
// published; the sqlite3 talker converted to MCAP and back holds the same payloads.
TEST(BagProcess, GivenMcapBagsThenOfficialMcapReaderValidatesAndDecodesEveryMessage) {
  TempDir tmp;
  for (const std::string compression : {"zstd", "lz4"}) {
    const std::string dir = tmp.path("rec_" + compression);
    auto rec = start_recorder(dir, {"--storage", "mcap", "--chunk-compression", compression}, ".mcap");
    ASSERT_TRUE(rec->running()) << rec->err();
    publish_samples("{child_frame_id: base_link, pose: {pose: {position: {x: 1.5}}}}");
    stop(*rec, "vlrr bag record --storage mcap");
    const auto info = bag_info(dir, tmp.path("info_" + compression + ".json"));
    EXPECT_EQ(info["storage_identifier"], "mcap");
    const auto got = mcap_check(dir, tmp.path("info_" + compression + ".json"), tmp.path("out_" + compression + ".json"));
    ASSERT_TRUE(got.contains("/vlrr/nmpc/status")) << got.dump();
    EXPECT_EQ(got["/vlrr/nmpc/status"]["count"], 20);
    EXPECT_EQ(got["/vlrr/nmpc/status"]["first"]["iterations"], 7);
    EXPECT_EQ(got["/vlrr/nmpc/status"]["last"]["status_text"], "recorded");
    ASSERT_TRUE(got.contains("/vlrr/odom")) << got.dump();
    EXPECT_GE(got["/vlrr/odom"]["count"].get<int>(), 15);
    EXPECT_EQ(got["/vlrr/odom"]["first"]["child_frame_id"], "base_link");
    EXPECT_DOUBLE_EQ(got["/vlrr/odom"]["last"]["pose"]["pose"]["position"]["x"].get<double>(), 1.5);
  }
  // The MCAP bag ROS 2 recorded (its schemas carry the full definitions) through `vlrr bag
  // convert` into one of ours: every message decodes with the definitions carried over.
  const std::string converted = tmp.path("talker_mcap");
  Process convert({"vlrr", "bag", "convert", ros2_bags() + "/talker_mcap", "-o", converted, "--chunk-compression", "lz4"},
                  test_env());
  ASSERT_TRUE(convert.wait(30.0));
  ASSERT_EQ(convert.exit_code(), 0) << convert.err();
  bag_info(converted, tmp.path("info_talker.json"));
  const auto got = mcap_check(converted, tmp.path("info_talker.json"), tmp.path("out_talker.json"));
  ASSERT_TRUE(got.contains("/topic")) << got.dump();
  EXPECT_EQ(got["/topic"]["count"], 10);
  EXPECT_EQ(got["/topic"]["first"]["data"], "Hello, world! 0");
  EXPECT_EQ(got["/topic"]["last"]["data"], "Hello, world! 9");
  ASSERT_TRUE(got.contains("/rosout")) << got.dump();
  EXPECT_EQ(got["/rosout"]["count"], 10);
  EXPECT_EQ(got["/rosout"]["first"]["name"], "minimal_publisher");
  EXPECT_EQ(got["/rosout"]["last"]["msg"], "Publishing: 'Hello, world! 9'");
  // The sqlite3 talker into MCAP and back into sqlite3: the same payloads, stamps and topics.
  const std::string there = tmp.path("talker_there"), back = tmp.path("talker_back");
  Process to_mcap({"vlrr", "bag", "convert", ros2_bags() + "/talker", "-o", there}, test_env());
  ASSERT_TRUE(to_mcap.wait(30.0));
  ASSERT_EQ(to_mcap.exit_code(), 0) << to_mcap.err();
  Process to_sqlite({"vlrr", "bag", "convert", there, "-o", back, "--storage", "sqlite3"}, test_env());
  ASSERT_TRUE(to_sqlite.wait(30.0));
  ASSERT_EQ(to_sqlite.exit_code(), 0) << to_sqlite.err();
  EXPECT_EQ(bag::Reader(there).metadata().storage_identifier, "mcap");
  EXPECT_EQ(bag::Reader(back).metadata().storage_identifier, "sqlite3");
  EXPECT_EQ(payloads(back), payloads(ros2_bags() + "/talker"));
  EXPECT_EQ(payloads(there), payloads(ros2_bags() + "/talker"));
}

// What a folder holds: each file's name, size, modification time and bytes.
std::map<std::string, std::string> snapshot(const std::string& dir) {
  std::map<std::string, std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::stringstream b;
    b << in.rdbuf();
    out[e.path().filename().string()] = std::to_string(fs::file_size(e.path())) + "@" +
                                        std::to_string(fs::last_write_time(e.path()).time_since_epoch().count()) +
                                        ":" + b.str();
  }
  return out;
}

// The talker bag's metadata.yaml and .db3, and nothing else, copied into tmp/talker.
std::string copy_talker(const TempDir& tmp) {
  const std::string talker = ros2_bags() + "/talker";
  EXPECT_TRUE(fs::is_directory(talker)) << talker << " missing (the shared ROS 2 bags)";
  const std::string bag = tmp.path("talker");
  fs::create_directories(bag);
  for (const char* f : {"metadata.yaml", "talker.db3"}) fs::copy_file(talker + "/" + f, bag + "/" + f);
  return bag;
}

// GIVEN the talker bag ROS 2 wrote in WAL mode, copied (metadata.yaml and .db3 only) into a
// folder nobody may write WHEN an unprivileged user runs `vlrr bag info` on it (root ignores
// permissions, so setpriv drops them) THEN it shows the bag's counts and exits 0, and no file
// in the folder appeared or changed (no -shm, no -wal).
TEST(BagProcess, GivenReadOnlyWalBagWhenInfoAsUnprivilegedUserThenReadsAndWritesNothing) {
  TempDir tmp;
  const std::string bag = copy_talker(tmp);
  {
    std::ifstream db(bag + "/talker.db3", std::ios::binary);
    char header[20];
    db.read(header, sizeof header);
    ASSERT_EQ(header[18], 2) << "talker.db3 should be a WAL-mode database (write version 2)";
  }
  // The program too, so that an unprivileged user can run it wherever the build tree lives.
  const std::string prog = tmp.path("vlrr");
  fs::copy_file(testing::bin("vlrr"), prog);
  fs::permissions(tmp.path(""), fs::perms::owner_all | fs::perms::group_read | fs::perms::group_exec |
                                    fs::perms::others_read | fs::perms::others_exec);
  fs::permissions(bag, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                           fs::perms::group_exec | fs::perms::others_read | fs::perms::others_exec);
  const auto before = snapshot(bag);
  Process info({"/usr/bin/setpriv", "--reuid=65534", "--regid=65534", "--clear-groups", prog, "bag", "info", bag,
                "--json"},
               test_env());
  ASSERT_TRUE(info.wait(20.0));
  EXPECT_EQ(info.exit_code(), 0) << info.err();
  const auto j = nlohmann::json::parse(info.out(), nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << info.out() << info.err();
  EXPECT_EQ(j["message_count"], 20);
  EXPECT_EQ(snapshot(bag), before) << "reading the bag wrote beside it";
  fs::permissions(bag, fs::perms::owner_all);
}

// GIVEN the talker bag in a folder root may write WHEN `vlrr bag info` reads it THEN it
// leaves the folder as it was (opened immutable: no -shm or -wal is created).
TEST(BagProcess, GivenWritableFolderWhenInfoThenNoShmOrWalLeft) {
  TempDir tmp;
  const std::string bag = copy_talker(tmp);
  const auto before = snapshot(bag);
  Process info({"vlrr", "bag", "info", bag}, test_env());
  ASSERT_TRUE(info.wait(20.0));
  EXPECT_EQ(info.exit_code(), 0) << info.err();
  EXPECT_NE(info.out().find("Messages:"), std::string::npos) << info.out();
  EXPECT_EQ(snapshot(bag), before);
  EXPECT_FALSE(fs::exists(bag + "/talker.db3-shm"));
  EXPECT_FALSE(fs::exists(bag + "/talker.db3-wal"));
}

// GIVEN an output directory that cannot be created, or one that exists THEN `vlrr bag
// record` exits non-zero at once, its message naming the path; a missing bag likewise.
TEST(BagProcess, GivenUnwritableOutputThenNonZeroExitAndClearMessage) {
  TempDir tmp;
  const std::string file = tmp.path("not_a_dir");
  std::ofstream(file) << "x";
  Process bad({"vlrr", "bag", "record", "--all", "-o", file + "/bag", "--qos", local_qos()}, test_env());
  ASSERT_TRUE(bad.wait(15.0));
  EXPECT_NE(bad.exit_code(), 0);
  EXPECT_NE(bad.err().find(file + "/bag"), std::string::npos) << bad.err();
  EXPECT_NE(bad.err().find("cannot create"), std::string::npos) << bad.err();

  Process exists({"vlrr", "bag", "record", "--all", "-o", tmp.path(""), "--qos", local_qos()}, test_env());
  ASSERT_TRUE(exists.wait(15.0));
  EXPECT_NE(exists.exit_code(), 0);
  EXPECT_NE(exists.err().find("already exists"), std::string::npos) << exists.err();

  Process missing({"vlrr", "bag", "info", tmp.path("no_such_bag")}, test_env());
  ASSERT_TRUE(missing.wait(15.0));
  EXPECT_NE(missing.exit_code(), 0);
  EXPECT_NE(missing.err().find(tmp.path("no_such_bag")), std::string::npos) << missing.err();
}

}  // namespace
}  // namespace vlrr
