// The rosbag2 writer, producing what ROS 2's `ros2 bag record` produces, in either storage:
//
// sqlite3 (the default; what Humble writes):
//   DIR/DIR_0.db3 [DIR_1.db3 ...]  tables schema(schema_version 3, ros_distro 'humble'),
//                                  metadata(id, metadata_version, metadata), topics(id, name,
//                                  type, serialization_format, offered_qos_profiles),
//                                  messages(id, topic_id, timestamp, data) + timestamp_idx
//   DIR/metadata.yaml              version 5, written on close (and at each split)
//
// mcap (`storage = "mcap"`; what Iron and later write by default, and what Foxglove opens):
//   DIR/DIR_0.mcap [DIR_1.mcap ...]  profile ros2; per type a Schema (ros2msg, the topic's
//                                  message_definition), per topic a Channel (cdr, metadata
//                                  offered_qos_profiles), Messages (log and publish time: the
//                                  receive time) in chunks of mcap_chunk_size bytes compressed
//                                  with zstd, lz4 or not, a Metadata record "rosbag2"
//                                  (serialized_metadata, ROS_DISTRO), the summary (mcap.hpp)
//   DIR/metadata.yaml              as above, storage_identifier mcap
//
// `data` is the CDR payload with its 4-byte encapsulation header, `timestamp` the receive
// time in ns since the epoch. Messages go in transactions committed every
// max_batch_messages messages or when the open one is max_batch_ns old (flush_if_due()
// lets an idle caller keep that promise), so a crash loses at most one batch and
// throughput does not depend on fsync. While recording the database is in WAL mode;
// close() turns it back to a plain rollback-journal file. An MCAP chunk goes to the file
// once full or, at a batch's end, once it is mcap_chunk_max_ns old: a crash loses at most
// that much and the summary (the reader then scans the data section).
//
// Errors (directory exists or cannot be created, disk full, ...) are std::runtime_error
// naming the path. Not thread-safe: one thread writes (recorder.hpp queues for others).
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "participants/lib/bag/metadata.hpp"

namespace vlrr::bag {

namespace sql {
class Database;
class Statement;
}  // namespace sql

struct WriterOptions {
  std::string uri;                          // the bag directory; must not exist yet
  uint64_t max_bagfile_size = 0;            // [bytes] start a new .db3 beyond this; 0: never
  int64_t max_bagfile_duration_ns = 0;      // [ns] start a new .db3 after this span of stamps; 0: never
  std::size_t max_batch_messages = 1000;    // commit after this many messages ...
  int64_t max_batch_ns = 100'000'000;       // [ns] ... or once the open transaction is this old
  std::vector<std::string> pragmas;         // extra SQLite pragmas, "name=value" (as rosbag2's storage config)
  std::string ros_distro = "humble";
  std::string storage = "sqlite3";          // "sqlite3" or "mcap"
  std::string mcap_compression = "zstd";    // MCAP chunks: "zstd", "lz4" or "none"
  uint64_t mcap_chunk_size = 1 << 20;       // [bytes] uncompressed
  int64_t mcap_chunk_max_ns = 1'000'000'000;  // [ns] a chunk older than this is written at a batch's end
  // Monotonic time for the batch age; empty: std::chrono::steady_clock.
  std::function<int64_t()> monotonic_ns;
};

class Writer {
 public:
  explicit Writer(WriterOptions options);
  // Closes; an error then is swallowed (call close() to see it).
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  // Registers a topic (message_count ignored); returns its index for write(). A name
  // already registered returns the index it has.
  std::size_t add_topic(const TopicInfo& topic);
  void write(std::size_t topic, int64_t timestamp_ns, const uint8_t* data, std::size_t size);
  void write(std::size_t topic, int64_t timestamp_ns, const std::vector<uint8_t>& data) {
    write(topic, timestamp_ns, data.data(), data.size());
  }
  // Commits the open transaction when it is older than max_batch_ns.
  void flush_if_due();
  // Commits the open transaction now.
  void flush();
  // Commits, writes the metadata table and metadata.yaml. Idempotent.
  void close();

  // What metadata.yaml says (so far, before close()).
  BagMetadata metadata() const;
  const std::string& uri() const { return options_.uri; }

 private:
  void open_file();
  void close_file();
  void maybe_split(int64_t timestamp_ns);
  int64_t now_ns() const;

  class File;
  class SqliteFile;
  class McapFile;
  WriterOptions options_;
  std::vector<TopicInfo> topics_;  // message_count: whole bag
  std::vector<FileInfo> files_;
  std::unique_ptr<File> file_;     // the .db3 or .mcap being written
  bool closed_ = false;
};

}  // namespace vlrr::bag
