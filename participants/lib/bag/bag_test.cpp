// vlrr_bag without DDS: writer/reader round trips, the exact layout ROS 2 Humble writes,
// transactions, splits, errors a user can act on, every real ROS 2 bag of
// ../shared/interop/ros2-bags, the offered-QoS YAML, and the record/play cores.
#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <algorithm>
#include <iterator>
#include <thread>

#include "participants/lib/bag/mcap.hpp"
#include "participants/lib/bag/player.hpp"
#include "participants/lib/bag/qos_yaml.hpp"
#include "participants/lib/bag/reader.hpp"
#include "participants/lib/bag/recorder.hpp"
#include "participants/lib/bag/writer.hpp"
#include "participants/lib/base/idl_schema.hpp"
#include "participants/lib/base/process.hpp"

#ifndef VLRR_ROS2_BAGS_DIR
#define VLRR_ROS2_BAGS_DIR "../shared/interop/ros2-bags"
#endif

namespace vlrr::bag {
namespace {

namespace fs = std::filesystem;

std::string ros2_bags() {
  const char* d = std::getenv("VLRR_ROS2_BAGS");
  return d && *d ? d : VLRR_ROS2_BAGS_DIR;
}

// A fresh path under /tmp, removed with the object.
class TempDir {
 public:
  TempDir() {
    static int n = 0;
    root_ = "/tmp/vlrr_bag_test_" + std::to_string(getpid()) + "_" + std::to_string(n++);
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  ~TempDir() { fs::remove_all(root_); }
  std::string path(const std::string& rel) const { return root_ + "/" + rel; }

 private:
  std::string root_;
};

// A std_msgs/String CDR payload, little-endian, header included.
std::vector<uint8_t> cdr_string(const std::string& s) {
  std::vector<uint8_t> b{0, 1, 0, 0};
  const auto n = static_cast<uint32_t>(s.size() + 1);
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(n >> (8 * i)));
  b.insert(b.end(), s.begin(), s.end());
  b.push_back(0);
  while (b.size() % 4) b.push_back(0);
  return b;
}

std::string decode_string(const std::vector<uint8_t>& bytes) {
  return idl::Schema::builtin().decode("std_msgs::msg::dds_::String_", bytes.data(), bytes.size())["data"].as<std::string>();
}

// Rows of one SQL query on a .db3, as text joined by '|'.
std::vector<std::string> query(const std::string& db3, const std::string& sql) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(db3.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* st = nullptr;
  EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  std::vector<std::string> rows;
  while (st && sqlite3_step(st) == SQLITE_ROW) {
    std::string row;
    for (int c = 0; c < sqlite3_column_count(st); ++c) {
      const auto* t = sqlite3_column_text(st, c);
      row += (c ? "|" : "") + std::string(t ? reinterpret_cast<const char*>(t) : "NULL");
    }
    rows.push_back(row);
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return rows;
}

WriterOptions at(const std::string& uri) {
  WriterOptions o;
  o.uri = uri;
  return o;
}

TopicInfo topic(const std::string& name, const std::string& type, const std::string& qos = "") {
  TopicInfo t;
  t.name = name;
  t.type = type;
  t.offered_qos_profiles = qos;
  return t;
}

QosProfile offered(Reliability r, Durability d) {
  QosProfile q;
  q.history = History::Unknown;
  q.depth = 0;
  q.reliability = r;
  q.durability = d;
  q.deadline_ns = kInfinite;
  q.lifespan_ns = kInfinite;
  q.liveliness_lease_ns = kInfinite;
  return q;
}

// ---------------------------------------------------------------- offered QoS YAML

// GIVEN a writer's offered QoS THEN the YAML string is rosbag2's, byte for byte (Humble:
// integers, infinite as {9223372036, 854775807}).
TEST(QosYaml, GivenOfferedQosThenHumbleStringExactly) {
  QosProfile q = offered(Reliability::BestEffort, Durability::Volatile);
  q.deadline_ns = 50'000'000;
  const std::string want =
      "- history: 3\n  depth: 0\n  reliability: 2\n  durability: 2\n  deadline:\n    sec: 0\n    nsec: 50000000\n"
      "  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n  liveliness: 1\n  liveliness_lease_duration:\n"
      "    sec: 9223372036\n    nsec: 854775807\n  avoid_ros_namespace_conventions: false";
  EXPECT_EQ(qos_profiles_to_yaml({q}), want);
  EXPECT_EQ(qos_profiles_from_yaml(want), std::vector<QosProfile>{q});
  EXPECT_EQ(qos_profiles_to_yaml({}), "");
}

// GIVEN the spellings bags hold (v9 names, Foxy's infinite, empty) THEN each parses.
TEST(QosYaml, GivenEverySpellingThenParses) {
  const auto v9 = qos_profiles_from_yaml(
      "- history: keep_last\n  depth: 7\n  reliability: best_effort\n  durability: transient_local\n"
      "  deadline:\n    sec: 1\n    nsec: 5\n  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: manual_by_topic\n"
      "  liveliness_lease_duration:\n    sec: 2147483647\n    nsec: 4294967295\n  avoid_ros_namespace_conventions: true");
  ASSERT_EQ(v9.size(), 1u);
  EXPECT_EQ(v9[0].history, History::KeepLast);
  EXPECT_EQ(v9[0].depth, 7u);
  EXPECT_EQ(v9[0].reliability, Reliability::BestEffort);
  EXPECT_EQ(v9[0].durability, Durability::TransientLocal);
  EXPECT_EQ(v9[0].deadline_ns, 1'000'000'005);
  EXPECT_EQ(v9[0].lifespan_ns, 0);
  EXPECT_EQ(v9[0].liveliness, Liveliness::ManualByTopic);
  EXPECT_EQ(v9[0].liveliness_lease_ns, kInfinite);
  EXPECT_TRUE(v9[0].avoid_ros_namespace_conventions);
  EXPECT_EQ(qos_profiles_to_yaml(v9, 9).substr(0, 36), "- history: keep_last\n  depth: 7\n  re");
  EXPECT_TRUE(qos_profiles_from_yaml("").empty());
  EXPECT_THROW(qos_profiles_from_yaml("- reliability: sometimes"), QosYamlError);
  EXPECT_THROW(qos_profiles_from_yaml("{a: 1}"), QosYamlError);
}

// GIVEN recorded offers THEN playback QoS follows rosbag2's rule.
TEST(QosYaml, GivenOffersThenPlaybackQosIsTheCompatibleOne) {
  const auto rel_tl = offered(Reliability::Reliable, Durability::TransientLocal);
  const auto be_vol = offered(Reliability::BestEffort, Durability::Volatile);
  QosProfile q = playback_qos({rel_tl});
  EXPECT_EQ(q.reliability, Reliability::Reliable);
  EXPECT_EQ(q.durability, Durability::TransientLocal);
  EXPECT_EQ(q.history, History::KeepLast);
  EXPECT_EQ(q.depth, 10u);  // history unknown from discovery
  q = playback_qos({rel_tl, be_vol});
  EXPECT_EQ(q.reliability, Reliability::BestEffort);
  EXPECT_EQ(q.durability, Durability::Volatile);
  auto deep = rel_tl;
  deep.history = History::KeepLast;
  deep.depth = 3;
  EXPECT_EQ(playback_qos({deep}).depth, 3u);
  EXPECT_EQ(playback_qos({}).reliability, Reliability::Reliable);
}

// ---------------------------------------------------------------- writer / reader

// GIVEN messages on three topics WHEN written and read back THEN every byte, stamp, topic,
// type, QoS and count comes back, in timestamp order.
TEST(BagWriter, GivenMessagesWhenRoundTrippedThenEverythingComesBack) {
  TempDir tmp;
  const std::string uri = tmp.path("bag");
  const std::string qos = qos_profiles_to_yaml({offered(Reliability::Reliable, Durability::Volatile)});
  std::vector<std::tuple<std::size_t, int64_t, std::vector<uint8_t>>> sent;
  {
    Writer w(at(uri));
    const auto a = w.add_topic(topic("/a", "std_msgs/msg/String", qos));
    const auto b = w.add_topic(topic("/b", "nav_msgs/msg/Odometry", ""));
    const auto c = w.add_topic(topic("/c", "unknown_pkg/msg/Opaque", qos));
    EXPECT_EQ(w.add_topic(topic("/a", "std_msgs/msg/String", qos)), a);
    for (int i = 0; i < 300; ++i) {
      const std::size_t t = i % 3 == 0 ? a : (i % 3 == 1 ? b : c);
      std::vector<uint8_t> data = t == a ? cdr_string("hello " + std::to_string(i))
                                         : std::vector<uint8_t>(static_cast<std::size_t>(4 + i), static_cast<uint8_t>(i));
      const int64_t ts = 1'700'000'000'000'000'000 + i * 1'000'000;
      w.write(t, ts, data);
      sent.emplace_back(t, ts, data);
    }
    w.close();
  }
  Reader r(uri);
  ASSERT_TRUE(r.has_metadata_file());
  ASSERT_EQ(r.topics().size(), 3u);
  EXPECT_EQ(r.topics()[0].name, "/a");
  EXPECT_EQ(r.topics()[1].type, "nav_msgs/msg/Odometry");
  EXPECT_EQ(r.topics()[2].offered_qos_profiles, qos);
  EXPECT_EQ(r.topics()[0].message_count, 100u);
  EXPECT_EQ(r.metadata().message_count, 300u);
  EXPECT_EQ(r.metadata().starting_time_ns, 1'700'000'000'000'000'000);
  EXPECT_EQ(r.metadata().duration_ns, 299'000'000);
  BagMessage m;
  std::size_t i = 0;
  while (r.next(m)) {
    ASSERT_LT(i, sent.size());
    EXPECT_EQ(m.topic, std::get<0>(sent[i]));
    EXPECT_EQ(m.timestamp_ns, std::get<1>(sent[i]));
    EXPECT_EQ(m.data, std::get<2>(sent[i]));
    ++i;
  }
  EXPECT_EQ(i, 300u);
  // The same from the .db3 alone (no metadata.yaml): the files say it all.
  fs::remove(uri + "/metadata.yaml");
  Reader bare(uri);
  EXPECT_FALSE(bare.has_metadata_file());
  EXPECT_EQ(bare.metadata().message_count, 300u);
  EXPECT_EQ(bare.topics()[2].message_count, 100u);
  bare.open({"/a"}, 1'700'000'000'000'000'000 + 150 * 1'000'000);
  ASSERT_TRUE(bare.next(m));
  EXPECT_EQ(decode_string(m.data), "hello 150");
}

// GIVEN a closed bag THEN its files are laid out as ROS 2 Humble's: the five tables, the
// index, schema (3, humble), the metadata row, metadata.yaml version 5 in Humble's order.
TEST(BagWriter, GivenClosedBagThenLayoutIsHumbles) {
  TempDir tmp;
  const std::string uri = tmp.path("run");
  {
    Writer w(at(uri));
    const auto t = w.add_topic(topic("/topic", "std_msgs/msg/String", "- history: 3"));
    w.write(t, 1000, cdr_string("x"));
    w.write(t, 3000, cdr_string("y"));
  }  // destructor closes
  const std::string db3 = uri + "/run_0.db3";
  ASSERT_TRUE(fs::exists(db3));
  EXPECT_FALSE(fs::exists(db3 + "-wal"));
  EXPECT_EQ(query(db3, "SELECT name FROM sqlite_master WHERE type='table' ORDER BY name"),
            (std::vector<std::string>{"messages", "metadata", "schema", "topics"}));
  EXPECT_EQ(query(db3, "SELECT name FROM sqlite_master WHERE type='index'"), std::vector<std::string>{"timestamp_idx"});
  EXPECT_EQ(query(db3, "SELECT name FROM pragma_table_info('topics')"),
            (std::vector<std::string>{"id", "name", "type", "serialization_format", "offered_qos_profiles"}));
  EXPECT_EQ(query(db3, "SELECT * FROM schema"), std::vector<std::string>{"3|humble"});
  EXPECT_EQ(query(db3, "SELECT * FROM topics"), std::vector<std::string>{"1|/topic|std_msgs/msg/String|cdr|- history: 3"});
  EXPECT_EQ(query(db3, "SELECT topic_id, timestamp, hex(data) FROM messages"),
            (std::vector<std::string>{"1|1000|000100000200000078000000", "1|3000|000100000200000079000000"}));
  EXPECT_EQ(query(db3, "PRAGMA journal_mode"), std::vector<std::string>{"delete"});
  const auto meta = query(db3, "SELECT metadata_version, metadata FROM metadata");
  ASSERT_EQ(meta.size(), 1u);
  EXPECT_EQ(meta[0].substr(0, 13), "5|version: 5\n");
  std::ifstream in(uri + "/metadata.yaml");
  const std::string yaml((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string want =
      "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  duration:\n    nanoseconds: 2000\n"
      "  starting_time:\n    nanoseconds_since_epoch: 1000\n  message_count: 2\n  topics_with_message_count:\n"
      "    - topic_metadata:\n        name: /topic\n        type: std_msgs/msg/String\n        serialization_format: cdr\n"
      "        offered_qos_profiles: \"- history: 3\"\n      message_count: 2\n  compression_format: \"\"\n"
      "  compression_mode: \"\"\n  relative_file_paths:\n    - run_0.db3\n  files:\n    - path: run_0.db3\n"
      "      starting_time:\n        nanoseconds_since_epoch: 1000\n      duration:\n        nanoseconds: 2000\n"
      "      message_count: 2\n";
  EXPECT_EQ(yaml, want);
}

// GIVEN fewer messages than a batch WHEN the batch is young THEN nothing is committed yet;
// WHEN 100 ms pass THEN flush_if_due() commits them (another connection sees them).
TEST(BagWriter, GivenBatchWhenOldEnoughThenCommitted) {
  TempDir tmp;
  std::atomic<int64_t> now{0};
  WriterOptions o = at(tmp.path("b"));
  o.max_batch_messages = 10;
  o.monotonic_ns = [&] { return now.load(); };
  Writer w(o);
  const auto t = w.add_topic(topic("/t", "std_msgs/msg/String", ""));
  const std::string db3 = tmp.path("b/b_0.db3");
  for (int i = 0; i < 5; ++i) w.write(t, i, cdr_string("m"));
  EXPECT_EQ(query(db3, "SELECT COUNT(*) FROM messages"), std::vector<std::string>{"0"});
  now = 99'000'000;
  w.flush_if_due();
  EXPECT_EQ(query(db3, "SELECT COUNT(*) FROM messages"), std::vector<std::string>{"0"});
  now = 100'000'000;
  w.flush_if_due();
  EXPECT_EQ(query(db3, "SELECT COUNT(*) FROM messages"), std::vector<std::string>{"5"});
  for (int i = 0; i < 10; ++i) w.write(t, 10 + i, cdr_string("m"));  // a full batch commits at once
  EXPECT_EQ(query(db3, "SELECT COUNT(*) FROM messages"), std::vector<std::string>{"15"});
}

// GIVEN split limits THEN the bag spans several .db3 (or .mcap) files, each listed with its
// counts, and reads back whole and in order.
TEST(BagWriter, GivenSplitBySizeOrDurationThenSeveralFilesReadBackWhole) {
  TempDir tmp;
  const std::vector<std::pair<std::string, bool>> cases = {{"sqlite3", true}, {"sqlite3", false}, {"mcap", true}, {"mcap", false}};
  for (const auto& [storage, by_size] : cases) {
    const std::string uri = tmp.path(storage + (by_size ? "_size" : "_duration"));
    WriterOptions o = at(uri);
    o.storage = storage;
    o.mcap_compression = "none";
    o.mcap_chunk_size = 16 * 1024;
    if (by_size) {
      o.max_bagfile_size = 64 * 1024;
    } else {
      o.max_bagfile_duration_ns = 1'000'000'000;
    }
    o.max_batch_messages = 20;
    {
      Writer w(o);
      const auto t = w.add_topic(topic("/big", "sensor_msgs/msg/Image", ""));
      for (int i = 0; i < 200; ++i) w.write(t, i * 25'000'000LL, std::vector<uint8_t>(2000, static_cast<uint8_t>(i)));
    }
    Reader r(uri);
    const auto& md = r.metadata();
    EXPECT_GT(md.files.size(), 2u) << uri;
    EXPECT_EQ(md.files.size(), md.relative_file_paths.size());
    uint64_t total = 0;
    for (const auto& f : md.files) total += f.message_count;
    EXPECT_EQ(total, 200u);
    if (!by_size) {
      EXPECT_EQ(md.files[0].message_count, 40u);  // 40 x 25 ms = 1 s per file
    }
    EXPECT_EQ(r.scan().message_count, 200u);
    BagMessage m;
    int i = 0;
    while (r.next(m)) {
      EXPECT_EQ(m.timestamp_ns, i * 25'000'000LL);
      EXPECT_EQ(m.data[0], static_cast<uint8_t>(i));
      ++i;
    }
    EXPECT_EQ(i, 200);
  }
}

// GIVEN an output that cannot be created, or exists already THEN a runtime_error naming it.
TEST(BagWriter, GivenUnwritableOrExistingDirectoryThenErrorNamesPath) {
  TempDir tmp;
  const std::string file = tmp.path("plain_file");
  std::ofstream(file) << "x";
  try {
    Writer w(at(file + "/bag"));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file + "/bag"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cannot create"), std::string::npos) << e.what();
  }
  try {
    Writer w(at(tmp.path("")));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("already exists"), std::string::npos) << e.what();
  }
}

// GIVEN a disk that fills up (SQLite's page limit stands in for it) THEN write fails with
// an error naming the file and saying why; what was committed before stays readable.
TEST(BagWriter, GivenDiskFullThenErrorNamesFileAndCommittedDataSurvives) {
  TempDir tmp;
  WriterOptions o = at(tmp.path("full"));
  o.pragmas = {"max_page_count=40"};
  o.max_batch_messages = 5;
  Writer w(o);
  const auto t = w.add_topic(topic("/t", "std_msgs/msg/String", ""));
  std::string error;
  int written = 0;
  try {
    for (; written < 10000; ++written) w.write(t, written, std::vector<uint8_t>(1000, 7));
  } catch (const std::runtime_error& e) {
    error = e.what();
  }
  EXPECT_NE(error.find(tmp.path("full/full_0.db3")), std::string::npos) << error;
  EXPECT_NE(error.find("disk full"), std::string::npos) << error;
  EXPECT_GT(written, 5);
  EXPECT_LT(written, 10000);
  EXPECT_THROW(w.close(), std::runtime_error);
  Reader r(tmp.path("full"));
  EXPECT_GE(r.scan().message_count, 5u);
}

// ---------------------------------------------------------------- real ROS 2 bags

struct Expected {
  std::string dir;
  std::map<std::string, std::pair<std::string, uint64_t>> topics;  // name -> type, count
};

// GIVEN every bag ROS 2 recorded (metadata v4, v5, v7; old layouts; pre-Foxy types) THEN
// the reader finds the topics, types and counts its metadata.yaml gives, and the files'
// contents agree.
TEST(Ros2Bags, GivenEveryRealBagThenTopicsTypesAndCountsAreTheMetadatas) {
  const std::vector<Expected> bags = {
      {"talker",
       {{"/topic", {"std_msgs/msg/String", 10}},
        {"/rosout", {"rcl_interfaces/msg/Log", 10}},
        {"/parameter_events", {"rcl_interfaces/msg/ParameterEvent", 0}}}},
      {"cdr_test", {{"/test_topic", {"test_msgs/msg/BasicTypes", 3}}, {"/array_topic", {"test_msgs/msg/Arrays", 4}}}},
      {"convert_a", {{"a_empty", {"test_msgs/msg/Empty", 100}}, {"b_basictypes", {"test_msgs/msg/BasicTypes", 50}}}},
      {"test_bag_for_seek", {{"topic1", {"test_msgs/BasicTypes", 5}}}},
  };
  for (const auto& want : bags) {
    const std::string dir = ros2_bags() + "/" + want.dir;
    ASSERT_TRUE(fs::is_directory(dir)) << dir << " missing (the shared ROS 2 bags)";
    Reader r(dir);
    EXPECT_TRUE(r.has_metadata_file());
    ASSERT_EQ(r.topics().size(), want.topics.size()) << dir;
    const BagMetadata scanned = r.scan();
    uint64_t total = 0;
    for (std::size_t i = 0; i < r.topics().size(); ++i) {
      const TopicInfo& t = r.topics()[i];
      ASSERT_TRUE(want.topics.count(t.name)) << dir << ": " << t.name;
      EXPECT_EQ(t.type, want.topics.at(t.name).first) << dir << ": " << t.name;
      EXPECT_EQ(t.serialization_format, "cdr");
      EXPECT_EQ(t.message_count, want.topics.at(t.name).second) << dir << ": " << t.name;
      EXPECT_EQ(scanned.topics[i].message_count, t.message_count) << dir << ": " << t.name << " (files vs metadata)";
      EXPECT_NO_THROW(qos_profiles_from_yaml(t.offered_qos_profiles)) << dir << ": " << t.name;
      total += t.message_count;
    }
    EXPECT_EQ(r.metadata().message_count, total) << dir;
    EXPECT_EQ(scanned.starting_time_ns, r.metadata().starting_time_ns) << dir;
    EXPECT_EQ(scanned.duration_ns, r.metadata().duration_ns) << dir;
    BagMessage m;
    uint64_t n = 0;
    int64_t last = std::numeric_limits<int64_t>::min();
    while (r.next(m)) {
      EXPECT_GE(m.timestamp_ns, last);
      EXPECT_GE(m.data.size(), 4u);
      last = m.timestamp_ns;
      ++n;
    }
    EXPECT_EQ(n, total) << dir;
  }
  EXPECT_EQ(canonical_type("test_msgs/BasicTypes"), "test_msgs/msg/BasicTypes");
  EXPECT_EQ(canonical_type("std_msgs/msg/String"), "std_msgs/msg/String");
}

// GIVEN the talker bag THEN its std_msgs/String messages decode to what ROS 2 published,
// and its QoS (metadata v4, integer enums, Foxy's infinite) parses.
TEST(Ros2Bags, GivenTalkerBagThenStringsAreWhatRos2Published) {
  Reader r(ros2_bags() + "/talker");
  r.open({"/topic"});
  BagMessage m;
  std::vector<std::string> texts;
  while (r.next(m)) texts.push_back(decode_string(m.data));
  ASSERT_EQ(texts.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(texts[static_cast<std::size_t>(i)], "Hello, world! " + std::to_string(i));
  const auto& topic = *std::find_if(r.topics().begin(), r.topics().end(), [](const TopicInfo& t) { return t.name == "/topic"; });
  const auto qos = qos_profiles_from_yaml(topic.offered_qos_profiles);
  ASSERT_EQ(qos.size(), 1u);
  EXPECT_EQ(qos[0].reliability, Reliability::Reliable);
  EXPECT_EQ(qos[0].durability, Durability::Volatile);
  EXPECT_EQ(qos[0].deadline_ns, kInfinite);
  EXPECT_THROW(r.open({"/no_such_topic"}), std::runtime_error);
}

// GIVEN a bag in Jazzy's layout (schema 4, message_definitions, topics.type_description_hash,
// metadata.yaml version 9 with the QoS as a YAML list of names) THEN it reads like any other.
TEST(Ros2Bags, GivenJazzyLayoutAndMetadataV9ThenReads) {
  TempDir tmp;
  const std::string dir = tmp.path("jazzy");
  fs::create_directories(dir);
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open((dir + "/jazzy_0.db3").c_str(), &db), SQLITE_OK);
  const std::string qos_v9 =
      "- history: keep_last\n  depth: 10\n  reliability: reliable\n  durability: transient_local\n  deadline:\n"
      "    sec: 9223372036\n    nsec: 854775807\n  lifespan:\n    sec: 9223372036\n    nsec: 854775807\n"
      "  liveliness: automatic\n  liveliness_lease_duration:\n    sec: 9223372036\n    nsec: 854775807\n"
      "  avoid_ros_namespace_conventions: false";
  const std::string sql =
      "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
      "INSERT INTO schema VALUES(4,'jazzy');"
      "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);"
      "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT NOT "
      "NULL,offered_qos_profiles TEXT NOT NULL,type_description_hash TEXT NOT NULL);"
      "CREATE TABLE message_definitions(id INTEGER PRIMARY KEY,topic_type TEXT NOT NULL,encoding TEXT NOT NULL,"
      "encoded_message_definition TEXT NOT NULL,type_description_hash TEXT NOT NULL);"
      "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT "
      "NULL);"
      "CREATE INDEX timestamp_idx ON messages (timestamp ASC);"
      "INSERT INTO topics VALUES(7,'/chatter','std_msgs/msg/String','cdr','" + qos_v9 + "','RIHS01_df66');"
      "INSERT INTO messages VALUES(1,7,2000,x'00010000060000006A617A7A7900000000');"
      "INSERT INTO messages VALUES(2,7,1000,x'000100000600000066697273740000000000');";
  ASSERT_EQ(sqlite3_exec(db, sql.c_str(), nullptr, nullptr, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  sqlite3_close(db);
  std::ofstream(dir + "/metadata.yaml")
      << "rosbag2_bagfile_information:\n  version: 9\n  storage_identifier: sqlite3\n  duration:\n    nanoseconds: 1000\n"
         "  starting_time:\n    nanoseconds_since_epoch: 1000\n  message_count: 2\n  topics_with_message_count:\n"
         "    - topic_metadata:\n        name: /chatter\n        type: std_msgs/msg/String\n"
         "        serialization_format: cdr\n        offered_qos_profiles:\n          - history: keep_last\n"
         "            depth: 10\n            reliability: reliable\n            durability: transient_local\n"
         "            deadline:\n              sec: 9223372036\n              nsec: 854775807\n"
         "            lifespan:\n              sec: 9223372036\n              nsec: 854775807\n"
         "            liveliness: automatic\n            liveliness_lease_duration:\n              sec: 9223372036\n"
         "              nsec: 854775807\n            avoid_ros_namespace_conventions: false\n"
         "        type_description_hash: RIHS01_df66\n      message_count: 2\n"
         "  compression_format: \"\"\n  compression_mode: \"\"\n  relative_file_paths:\n    - jazzy_0.db3\n"
         "  files:\n    - path: jazzy_0.db3\n      starting_time:\n        nanoseconds_since_epoch: 1000\n"
         "      duration:\n        nanoseconds: 1000\n      message_count: 2\n  custom_data: ~\n  ros_distro: jazzy\n";
  const BagMetadata md = read_metadata_file(dir);
  EXPECT_EQ(md.version, 9);
  EXPECT_EQ(md.ros_distro, "jazzy");
  ASSERT_EQ(md.topics.size(), 1u);
  EXPECT_EQ(md.topics[0].type_description_hash, "RIHS01_df66");
  const auto from_metadata = qos_profiles_from_yaml(md.topics[0].offered_qos_profiles);
  ASSERT_EQ(from_metadata.size(), 1u);
  EXPECT_EQ(from_metadata[0].durability, Durability::TransientLocal);
  Reader r(dir);
  ASSERT_EQ(r.topics().size(), 1u);
  EXPECT_EQ(r.topics()[0].message_count, 2u);
  EXPECT_EQ(qos_profiles_from_yaml(r.topics()[0].offered_qos_profiles), from_metadata);
  BagMessage m;
  ASSERT_TRUE(r.next(m));
  EXPECT_EQ(decode_string(m.data), "first");  // timestamp order, not insertion order
  ASSERT_TRUE(r.next(m));
  EXPECT_EQ(decode_string(m.data), "jazzy");
  EXPECT_FALSE(r.next(m));
}

// GIVEN bags this reader cannot read THEN a clear error, not a crash.
TEST(Ros2Bags, GivenUnknownStorageOrMissingBagThenClearError) {
  TempDir tmp;
  std::ofstream(tmp.path("metadata.yaml")) << "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: rosbag_v2\n";
  try {
    Reader r(tmp.path(""));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'rosbag_v2' is not supported"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Reader("/nonexistent/bag"), std::runtime_error);
  std::ofstream(tmp.path("metadata.yaml")) << "rosbag2_bagfile_information:\n  version: 42\n";
  try {
    Reader r(tmp.path(""));
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("metadata version 42"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- MCAP

// GIVEN the talker bag ROS 2 recorded in MCAP (schemas and channels inside a zstd chunk,
// written by the Go library) THEN its topics, types, QoS, definitions and strings are
// what ROS 2 published, exactly as from the sqlite3 copy of the same bag.
TEST(Mcap, GivenRos2TalkerMcapBagThenSameAsItsSqliteTwin) {
  Reader m(ros2_bags() + "/talker_mcap");
  Reader s(ros2_bags() + "/talker");
  EXPECT_EQ(m.metadata().storage_identifier, "mcap");
  ASSERT_EQ(m.topics().size(), 3u);
  for (const auto& t : m.topics()) {
    const auto twin = std::find_if(s.topics().begin(), s.topics().end(), [&](const TopicInfo& x) { return x.name == t.name; });
    ASSERT_NE(twin, s.topics().end()) << t.name;
    EXPECT_EQ(t.type, twin->type) << t.name;
    EXPECT_EQ(t.message_count, twin->message_count) << t.name;
    EXPECT_EQ(t.serialization_format, "cdr");
    EXPECT_NO_THROW(qos_profiles_from_yaml(t.offered_qos_profiles)) << t.name;
  }
  const auto str = std::find_if(m.topics().begin(), m.topics().end(), [](const TopicInfo& t) { return t.name == "/topic"; });
  EXPECT_NE(str->message_definition.find("string data"), std::string::npos) << str->message_definition;
  const BagMetadata scanned = m.scan();
  EXPECT_EQ(scanned.message_count, 20u);
  EXPECT_EQ(scanned.starting_time_ns, m.metadata().starting_time_ns);
  EXPECT_EQ(scanned.duration_ns, m.metadata().duration_ns);
  m.open({"/topic"});
  BagMessage msg;
  std::vector<std::string> texts;
  while (m.next(msg)) texts.push_back(decode_string(msg.data));
  ASSERT_EQ(texts.size(), 10u);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(texts[static_cast<std::size_t>(i)], "Hello, world! " + std::to_string(i));
  // The file alone, without metadata.yaml, says the same.
  Reader bare(ros2_bags() + "/talker_mcap/talker.mcap");
  EXPECT_EQ(bare.metadata().message_count, 20u);
  mcap::FileReader fr(ros2_bags() + "/talker_mcap/talker.mcap");
  EXPECT_EQ(fr.profile(), "ros2");
  EXPECT_TRUE(fr.indexed());
  EXPECT_EQ(fr.compressions(), std::set<std::string>{"zstd"});
}

// GIVEN messages of three topics written to MCAP with each compression, in small chunks and
// out of time order across topics THEN the bag reads back whole: topics, definitions, QoS,
// counts, and every message in timestamp order, byte for byte; the file holds what rosbag2's
// MCAP storage writes (profile ros2, ros2msg schemas, cdr channels, the rosbag2 metadata).
TEST(Mcap, GivenEachCompressionWhenRoundTrippedThenEverythingComesBackInTimeOrder) {
  for (const std::string compression : {"zstd", "lz4", "none"}) {
    TempDir tmp;
    const std::string uri = tmp.path("bag");
    const std::string qos = qos_profiles_to_yaml({offered(Reliability::Reliable, Durability::TransientLocal)});
    std::vector<std::tuple<std::size_t, int64_t, std::vector<uint8_t>>> sent;
    {
      WriterOptions o = at(uri);
      o.storage = "mcap";
      o.mcap_compression = compression;
      o.mcap_chunk_size = 4096;
      Writer w(o);
      TopicInfo a = topic("/a", "std_msgs/msg/String", qos);
      a.message_definition = "string data\n";
      const auto ia = w.add_topic(a);
      const auto ib = w.add_topic(topic("/b", "nav_msgs/msg/Odometry", ""));
      const auto ic = w.add_topic(topic("/c", "std_msgs/msg/String", qos));  // a second channel of one schema
      for (int i = 0; i < 600; ++i) {
        const std::size_t t = i % 3 == 0 ? ia : (i % 3 == 1 ? ib : ic);
        // /b runs 50 ms behind the others: chunks overlap in time.
        const int64_t ts = 1'700'000'000'000'000'000 + i * 1'000'000 - (t == ib ? 50'000'000 : 0);
        std::vector<uint8_t> data = t == ib ? std::vector<uint8_t>(static_cast<std::size_t>(8 + i % 50), static_cast<uint8_t>(i))
                                            : cdr_string("hello " + std::to_string(i));
        w.write(t, ts, data);
        sent.emplace_back(t, ts, data);
      }
    }
    std::stable_sort(sent.begin(), sent.end(), [](const auto& x, const auto& y) { return std::get<1>(x) < std::get<1>(y); });
    Reader r(uri);
    ASSERT_EQ(r.files().size(), 1u);
    EXPECT_EQ(fs::path(r.files()[0]).filename(), "bag_0.mcap");
    EXPECT_EQ(r.metadata().storage_identifier, "mcap");
    ASSERT_EQ(r.topics().size(), 3u);
    EXPECT_EQ(r.topics()[0].message_definition, "string data\n");
    EXPECT_EQ(r.topics()[2].type, "std_msgs/msg/String");
    EXPECT_EQ(r.topics()[2].offered_qos_profiles, qos);
    EXPECT_EQ(r.metadata().message_count, 600u);
    const BagMetadata scanned = r.scan();
    for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(scanned.topics[i].message_count, 200u) << compression;
    EXPECT_EQ(scanned.starting_time_ns, r.metadata().starting_time_ns);
    BagMessage m;
    std::size_t i = 0;
    while (r.next(m)) {
      ASSERT_LT(i, sent.size());
      EXPECT_EQ(m.timestamp_ns, std::get<1>(sent[i])) << compression << " message " << i;
      EXPECT_EQ(m.topic, std::get<0>(sent[i])) << compression << " message " << i;
      EXPECT_EQ(m.data, std::get<2>(sent[i])) << compression << " message " << i;
      ++i;
    }
    EXPECT_EQ(i, 600u) << compression;
    r.open({"/c"}, 1'700'000'000'000'000'000 + 300 * 1'000'000);
    ASSERT_TRUE(r.next(m));
    EXPECT_EQ(decode_string(m.data), "hello 302");
    mcap::FileReader fr(r.files()[0]);
    EXPECT_TRUE(fr.indexed());
    EXPECT_TRUE(fr.damage().empty());
    EXPECT_EQ(fr.profile(), "ros2");
    EXPECT_EQ(fr.schemas().size(), 2u);  // one per type
    EXPECT_EQ(fr.schemas().at(1).encoding, "ros2msg");
    EXPECT_EQ(fr.channels().at(1).message_encoding, "cdr");
    EXPECT_GT(fr.statistics().chunk_count, 5u) << compression;
    EXPECT_EQ(fr.compressions(), std::set<std::string>{compression == "none" ? "" : compression});
    ASSERT_EQ(fr.metadata().size(), 1u);
    EXPECT_EQ(fr.metadata()[0].first, "rosbag2");
    EXPECT_EQ(metadata_from_yaml(fr.metadata()[0].second.at("serialized_metadata"), "mcap").message_count, 600u);
  }
}

std::vector<uint8_t> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<uint8_t>(std::istreambuf_iterator<char>(in), {});
}

void put_bytes(const std::string& path, const std::vector<uint8_t>& b, std::size_t n) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(n));
}

// Reads every message of an MCAP file; false (with the error) when the reader refuses it.
bool read_all(const std::string& path, std::size_t* messages, std::string* error) {
  try {
    mcap::FileReader fr(path);
    mcap::Message m;
    *messages = 0;
    while (fr.next(m)) ++*messages;
    *error = fr.damage();
    return true;
  } catch (const mcap::McapError& e) {
    *error = e.what();
    return false;
  }
}

// An MCAP bag in tmp of `count` std_msgs/String messages "<prefix><i>" stamped 1000 + i; the
// path of its one .mcap file.
std::string small_mcap(const TempDir& tmp, const std::string& compression, uint64_t chunk_size, int count,
                       const std::string& prefix) {
  const std::string uri = tmp.path("small_" + compression);
  WriterOptions o = at(uri);
  o.storage = "mcap";
  o.mcap_compression = compression;
  o.mcap_chunk_size = chunk_size;
  Writer w(o);
  const auto t = w.add_topic(topic("/s", "std_msgs/msg/String", ""));
  for (int i = 0; i < count; ++i) w.write(t, 1000 + i, cdr_string(prefix + std::to_string(i)));
  w.close();
  return uri + "/small_" + compression + "_0.mcap";
}

// GIVEN a recording cut off at any byte (the recorder killed, the disk full) THEN the reader
// never crashes: it reads every message of the complete chunks before the cut and names the
// damage, or refuses with a McapError naming the file.
TEST(Mcap, GivenFileCutAtAnyByteThenCompleteChunksReadOrClearError) {
  TempDir tmp;
  const std::string path = small_mcap(tmp, "zstd", 1024, 100, "message number ");
  const std::vector<uint8_t> whole = file_bytes(path);
  std::size_t n = 0;
  std::string error;
  ASSERT_TRUE(read_all(path, &n, &error)) << error;
  EXPECT_EQ(n, 100u);
  const std::string cut = tmp.path("cut.mcap");
  std::size_t previous = 0;
  for (std::size_t len = 0; len < whole.size(); len += 7) {
    put_bytes(cut, whole, len);
    std::size_t got = 0;
    if (read_all(cut, &got, &error)) {
      EXPECT_LE(got, 100u);
      EXPECT_GE(got, previous) << "cut at " << len;  // more file, never fewer messages
      previous = got;
      if (got < 100u) {
        EXPECT_FALSE(error.empty()) << "cut at " << len << ": " << got << " messages and no damage named";
      }
    } else {
      EXPECT_NE(error.find(cut), std::string::npos) << error;
    }
  }
  EXPECT_GT(previous, 80u);  // a cut late in the file keeps nearly everything
  // The bag reader names the damage and reads the rest (what `vlrr bag info` prints).
  put_bytes(cut, whole, whole.size() / 2);
  Reader r(cut);
  ASSERT_FALSE(r.warnings().empty());
  EXPECT_NE(r.warnings()[0].find("cut off while recording"), std::string::npos) << r.warnings()[0];
  EXPECT_GT(r.metadata().message_count, 20u);
  EXPECT_TRUE(Reader(path).warnings().empty());
}

// GIVEN bit flips anywhere in an MCAP file THEN the reader reads it or refuses it with a
// McapError, never crashes; a flip inside a chunk is caught by its CRC.
TEST(Mcap, GivenCorruptBytesThenReadOrMcapErrorNeverACrash) {
  TempDir tmp;
  const std::string path = small_mcap(tmp, "none", 2048, 60, "payload ");
  const std::vector<uint8_t> whole = file_bytes(path);
  const std::string bad = tmp.path("bad.mcap");
  std::size_t refused = 0;
  for (std::size_t at = 0; at < whole.size(); at += 3) {
    std::vector<uint8_t> b = whole;
    b[at] ^= 0x5a;
    put_bytes(bad, b, b.size());
    std::size_t got = 0;
    std::string error;
    if (!read_all(bad, &got, &error)) ++refused;
  }
  EXPECT_GT(refused, 0u);
  // A flip in a message's payload, inside an uncompressed chunk: the chunk's CRC catches it.
  std::vector<uint8_t> b = whole;
  const std::string needle = "payload 30";
  const auto hit = std::search(b.begin(), b.end(), needle.begin(), needle.end());
  ASSERT_NE(hit, b.end());
  *(hit + 8) = '9';
  put_bytes(bad, b, b.size());
  std::size_t got = 0;
  std::string error;
  EXPECT_FALSE(read_all(bad, &got, &error));
  EXPECT_NE(error.find("CRC"), std::string::npos) << error;
  EXPECT_THROW(mcap::parse_compression("brotli"), mcap::McapError);
  WriterOptions wrong = at(tmp.path("wrong"));
  wrong.storage = "mcap";
  wrong.mcap_compression = "brotli";
  EXPECT_THROW(Writer{wrong}, std::runtime_error);
  std::ofstream(tmp.path("not.mcap")) << "PK\x03\x04 a zip file";
  try {
    mcap::FileReader fr(tmp.path("not.mcap"));
    FAIL() << "no error";
  } catch (const mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------- recorder and player cores

// GIVEN four threads pushing at once WHEN stopped THEN every message is in the bag, each
// thread's in its order, nothing dropped.
TEST(Recorder, GivenConcurrentPushesWhenStoppedThenNothingLost) {
  TempDir tmp;
  const std::string uri = tmp.path("rec");
  {
    Recorder rec(at(uri));
    std::vector<std::thread> threads;
    for (int k = 0; k < 4; ++k) {
      threads.emplace_back([&rec, k] {
        const auto t = rec.add_topic(topic("/t" + std::to_string(k), "std_msgs/msg/String", ""));
        for (int i = 0; i < 2500; ++i) rec.push(t, i, cdr_string(std::to_string(i)));
      });
    }
    for (auto& t : threads) t.join();
    rec.stop();
    EXPECT_EQ(rec.stats().received, 10000u);
    EXPECT_EQ(rec.stats().written, 10000u);
    EXPECT_EQ(rec.stats().dropped, 0u);
    EXPECT_EQ(rec.metadata().message_count, 10000u);
    EXPECT_TRUE(rec.error().empty());
  }
  Reader r(uri);
  EXPECT_EQ(r.metadata().message_count, 10000u);
  for (const auto& t : r.topics()) {
    EXPECT_EQ(t.message_count, 2500u) << t.name;
    r.open({t.name});
    BagMessage m;
    int i = 0;
    while (r.next(m)) EXPECT_EQ(decode_string(m.data), std::to_string(i++));
  }
}

// GIVEN a recorder whose disk fills THEN error() names the file, pushes report drops, stop() throws.
TEST(Recorder, GivenDiskFullThenErrorReportedAndStopThrows) {
  TempDir tmp;
  WriterOptions o = at(tmp.path("full"));
  o.pragmas = {"max_page_count=30"};
  Recorder rec(o);
  const auto t = rec.add_topic(topic("/t", "std_msgs/msg/String", ""));
  for (int i = 0; i < 5000 && rec.error().empty(); ++i) {
    rec.push(t, i, std::vector<uint8_t>(1000, 1));
    if (i % 100 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ASSERT_TRUE(vlrr::eventually([&] { return !rec.error().empty(); }, 10.0));
  EXPECT_NE(rec.error().find("full_0.db3"), std::string::npos) << rec.error();
  EXPECT_FALSE(rec.push(t, 1, {0, 1, 0, 0}));
  EXPECT_THROW(rec.stop(), std::runtime_error);
  EXPECT_GT(rec.stats().dropped, 0u);
}

// GIVEN a bag with 10 ms spacing WHEN played at rate 2 with a start offset and a topic
// filter THEN each message's playback offset is its spacing halved, from the offset on.
TEST(Player, GivenRateOffsetAndTopicsThenScheduleFollowsTheStamps) {
  TempDir tmp;
  const std::string uri = tmp.path("p");
  {
    Writer w(at(uri));
    const auto a = w.add_topic(topic("/a", "std_msgs/msg/String", ""));
    const auto b = w.add_topic(topic("/b", "std_msgs/msg/String", ""));
    for (int i = 0; i < 20; ++i) w.write(i % 2 ? b : a, 5'000'000'000 + i * 10'000'000LL, cdr_string(std::to_string(i)));
  }
  Reader r(uri);
  PlayOptions o;
  o.rate = 2.0;
  o.start_offset_s = 0.05;  // skips messages 0..4
  o.topics = {"/a"};
  std::vector<int64_t> offsets;
  std::vector<std::string> texts;
  const auto stats = play(
      r, o, [&](const TopicInfo& t, const BagMessage& m) {
        EXPECT_EQ(t.name, "/a");
        texts.push_back(decode_string(m.data));
      },
      [&](int64_t off) {
        offsets.push_back(off);
        return true;
      });
  EXPECT_EQ(stats.published, 7u);
  EXPECT_EQ(texts, (std::vector<std::string>{"6", "8", "10", "12", "14", "16", "18"}));
  EXPECT_EQ(offsets, (std::vector<int64_t>{0, 10'000'000, 20'000'000, 30'000'000, 40'000'000, 50'000'000, 60'000'000}));

  // Loop: passes follow each other; a false from wait_until stops at once.
  PlayOptions loop;
  loop.loop = true;
  offsets.clear();
  const auto ls = play(
      r, loop, [](const TopicInfo&, const BagMessage&) {},
      [&](int64_t off) {
        offsets.push_back(off);
        return offsets.size() <= 45;
      });
  EXPECT_EQ(ls.published, 45u);
  EXPECT_EQ(ls.loops, 2u);
  EXPECT_EQ(offsets[19], 190'000'000);
  EXPECT_EQ(offsets[20], 190'000'000);  // the second pass starts where the first ended
  EXPECT_EQ(offsets[21], 200'000'000);
  PlayOptions bad;
  bad.rate = 0;
  EXPECT_THROW(play(r, bad, [](const TopicInfo&, const BagMessage&) {}, [](int64_t) { return true; }),
               std::invalid_argument);
}

}  // namespace
}  // namespace vlrr::bag
