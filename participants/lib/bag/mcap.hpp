// MCAP files (https://mcap.dev/spec, major version 0), written and read against the
// published specification; Debian has no MCAP package. What rosbag2's MCAP storage writes:
// profile "ros2", one Schema per message type (encoding "ros2msg", the full .msg definition),
// one Channel per topic (message encoding "cdr", metadata offered_qos_profiles), Messages in
// Chunks (compressed with zstd or lz4, or not) each followed by its Message Index records,
// Metadata records, Data End with the data section's CRC-32, and a summary section (Schemas,
// Channels, Statistics, Chunk Indexes, Metadata Indexes), Summary Offsets and the Footer.
//
// The reader takes any valid MCAP file: chunked or not, indexed or not, schemas and channels
// in the data section or inside chunks. With a summary it reads the Chunk Indexes; without
// one (a recording cut off by a crash, a writer that writes none) it scans the data section
// and keeps every complete record before the damage. Messages come in log-time order (ties
// in file order), chunks read one at a time as the time order needs them.
//
// Bad input is a McapError naming the file, the byte offset and what was wrong: bad magic, a
// record running past the end, a CRC that does not match, an unknown compression, a chunk
// that decompresses to another size. Nothing is read past the file's end, and a declared
// size is checked against what the file holds before anything is allocated for it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace vlrr::bag::mcap {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class Compression { kNone, kZstd, kLz4 };
// "none" or "" -> kNone, "zstd", "lz4"; anything else is a McapError listing the three.
Compression parse_compression(const std::string& name);
// The chunk's compression field: "", "zstd", "lz4".
std::string compression_name(Compression c);

struct Schema {
  uint16_t id = 0;
  std::string name;      // "nav_msgs/msg/Odometry"
  std::string encoding;  // "ros2msg"
  std::string data;      // the full message definition
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;  // 0: no schema
  std::string topic;
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // ns
  uint64_t publish_time = 0;  // ns
  std::vector<uint8_t> data;
};

struct WriterOptions {
  Compression compression = Compression::kZstd;
  uint64_t chunk_size = 1 << 20;  // [bytes] a chunk is written once its records reach this
  std::string profile = "ros2";
  std::string library = "vlrr";
};

class FileWriter {
 public:
  // Creates `path` (it must not exist).
  FileWriter(const std::string& path, WriterOptions options);
  // close(), an error then swallowed.
  ~FileWriter();
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;

  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata);
  // Sequence numbers count per channel from 0.
  void write(uint16_t channel_id, uint64_t log_time, uint64_t publish_time, const uint8_t* data, std::size_t size);
  // A Metadata record (written at close, in the data section).
  void set_metadata(const std::string& name, const std::map<std::string, std::string>& metadata);
  // Writes the open chunk (if it holds anything) and flushes the file.
  void flush();
  uint64_t open_chunk_bytes() const { return chunk_.size(); }
  // Bytes in the file so far, the open chunk not counted.
  uint64_t size_bytes() const { return position_; }
  // Data End, summary, footer. Idempotent.
  void close();

 private:
  void put(const std::vector<uint8_t>& bytes);
  void write_chunk();

  struct ChunkIndex {
    uint64_t start = 0, end = 0, offset = 0, length = 0, index_length = 0, compressed = 0, uncompressed = 0;
    std::map<uint16_t, uint64_t> index_offsets;
  };
  std::string path_;
  WriterOptions options_;
  std::FILE* file_ = nullptr;
  uint64_t position_ = 0;
  uint32_t data_crc_ = 0;
  bool closed_ = false;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  std::map<uint16_t, uint32_t> sequence_;
  std::map<uint16_t, uint64_t> channel_counts_;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata_;
  std::vector<ChunkIndex> chunk_indexes_;
  uint64_t message_count_ = 0, start_ = 0, end_ = 0;
  // The open chunk: its uncompressed records, times, and per channel (log time, offset).
  std::vector<uint8_t> chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  bool chunk_has_messages_ = false;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;
};

struct Statistics {
  uint64_t message_count = 0;
  uint64_t start = 0, end = 0;  // log times; 0 without messages
  uint32_t chunk_count = 0;
  std::map<uint16_t, uint64_t> channel_message_counts;
};

class FileReader {
 public:
  // Reads the header and the summary (or scans the data section without one).
  explicit FileReader(const std::string& path);
  ~FileReader();
  FileReader(const FileReader&) = delete;
  FileReader& operator=(const FileReader&) = delete;

  const std::string& path() const { return path_; }
  const std::string& profile() const { return profile_; }
  const std::string& library() const { return library_; }
  const std::map<uint16_t, Schema>& schemas() const { return schemas_; }
  const std::map<uint16_t, Channel>& channels() const { return channels_; }
  const std::vector<std::pair<std::string, std::map<std::string, std::string>>>& metadata() const { return metadata_; }
  // True when the footer led to a summary with chunk indexes (or the file has no chunks).
  bool indexed() const { return indexed_; }
  // Non-empty when the data section ended in damage (the scan kept what came before).
  const std::string& damage() const { return damage_; }
  // Compressions the chunks use ("" none).
  const std::set<std::string>& compressions() const { return compressions_; }
  // From the Statistics record; without one, counted by reading every chunk.
  Statistics statistics();

  // (Re)starts reading the channels named (empty: all) from log time `start`.
  void open(const std::set<uint16_t>& channels = {}, uint64_t start = 0);
  // The next message in log-time order; false at the end. Without open(): all from the start.
  bool next(Message& message);

 private:
  struct ChunkRef {
    uint64_t offset = 0, start = 0, end = 0;
  };
  struct Pending;
  std::vector<uint8_t> read_at(uint64_t offset, uint64_t size) const;
  std::string where(uint64_t offset) const;
  void read_summary(uint64_t summary_start, uint64_t summary_end, uint64_t footer_offset, uint32_t crc);
  void scan_data_section();
  // The records of the chunk at `offset`, decompressed and CRC-checked.
  std::vector<uint8_t> chunk_records(uint64_t offset, uint64_t* start, uint64_t* end, std::string* compression) const;
  // Parses a run of records; messages go to `on_message` (with their offset in `base`).
  template <typename F>
  void parse_records(const uint8_t* p, std::size_t n, uint64_t base_offset, bool in_chunk, F&& on_message);
  void load_chunk(std::size_t index);

  std::string path_;
  std::FILE* file_ = nullptr;
  uint64_t size_ = 0;
  uint64_t data_start_ = 0;  // first record after the header
  std::string profile_, library_, damage_;
  bool indexed_ = false;
  bool has_statistics_ = false;
  Statistics statistics_;
  std::map<uint16_t, Schema> schemas_;
  std::map<uint16_t, Channel> channels_;
  std::vector<std::pair<std::string, std::map<std::string, std::string>>> metadata_;
  std::set<std::string> compressions_;
  std::vector<ChunkRef> chunks_;  // sorted by start time
  std::vector<Message> loose_;    // messages outside chunks (an unchunked file), in file order
  // Reading state.
  bool opened_ = false;
  std::set<uint16_t> selected_;
  uint64_t start_ = 0;
  std::size_t next_chunk_ = 0;
  uint64_t order_ = 0;
  std::unique_ptr<Pending> pending_;
};

}  // namespace vlrr::bag::mcap
