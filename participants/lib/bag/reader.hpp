// The rosbag2 reader: sqlite3 in every layout rosbag2 has written, from the oldest (only the
// topics and messages tables, no offered_qos_profiles column, "pkg/Name" types) to Jazzy
// (schema, metadata, message_definitions, topics.type_description_hash), and MCAP (mcap.hpp:
// channels as topics, their schema as type and message definition); with metadata.yaml of
// versions 1 to 9, or no metadata.yaml at all (then the .db3 or .mcap files of the
// directory, in split order, are the bag). Files opened read-only; nothing is written.
//
// Messages come in timestamp order within each file, files in order (a split bag's files
// follow each other in time). Errors are std::runtime_error naming the path: a missing
// bag, a storage other than sqlite3 and mcap, a compressed bag, a file that is not a bag,
// a damaged MCAP file (a CRC that does not match, a record running past its end).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "participants/lib/bag/metadata.hpp"

namespace vlrr::bag {

struct BagMessage {
  std::size_t topic = 0;       // index in Reader::topics()
  int64_t timestamp_ns = 0;    // receive time, ns since the epoch
  std::vector<uint8_t> data;   // CDR payload with its encapsulation header
};

class Reader {
 public:
  // A bag directory, or one .db3 or .mcap file.
  explicit Reader(const std::string& uri);
  ~Reader();
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  const std::string& uri() const { return uri_; }
  bool has_metadata_file() const { return has_metadata_file_; }
  // metadata.yaml as written; without one, what scan() finds.
  const BagMetadata& metadata() const { return metadata_; }
  // Every topic: metadata.yaml's in its order, then any other the files hold. Name, type
  // and QoS from the files' topics table (QoS from metadata.yaml where the table has
  // none); counts from metadata.yaml (from the files without one).
  const std::vector<TopicInfo>& topics() const { return topics_; }
  // Counts and times from the files' contents, whatever metadata.yaml says.
  BagMetadata scan() const;
  // What is wrong with the files but did not stop the reading: an MCAP file cut off while
  // recording (its complete records are read), or without a summary (read by scanning).
  const std::vector<std::string>& warnings() const { return warnings_; }
  // Absolute paths of the .db3 / .mcap files, in order.
  const std::vector<std::string>& files() const { return files_; }
  uint64_t size_bytes() const;

  // (Re)starts reading: the topics named (empty: all), messages stamped start_ns or later.
  // An unknown topic name is a std::runtime_error.
  void open(const std::vector<std::string>& topic_names = {},
            int64_t start_ns = std::numeric_limits<int64_t>::min());
  // The next message; false at the end. Without open(): every topic from the start.
  bool next(BagMessage& message);

 private:
  struct Cursor;
  void read_topics_of(std::size_t file);
  std::size_t merge_topic(const TopicInfo& t);  // index of t.name in topics_ (added when new)
  bool open_file(std::size_t file);

  std::string uri_, dir_;
  bool has_metadata_file_ = false;
  BagMetadata metadata_;
  std::vector<TopicInfo> topics_;
  std::vector<std::string> files_;
  std::vector<std::string> warnings_;
  std::vector<std::vector<std::pair<int64_t, std::size_t>>> topic_ids_;  // per file: db / channel id -> topic index
  std::vector<std::size_t> selected_;  // topic indices to read; empty: all
  int64_t start_ns_ = std::numeric_limits<int64_t>::min();
  bool opened_ = false;
  std::size_t file_ = 0;
  std::unique_ptr<Cursor> cursor_;
};

// "pkg/msg/Name" for the pre-Foxy "pkg/Name"; other names as they are.
std::string canonical_type(const std::string& type);

}  // namespace vlrr::bag
