#include "participants/lib/bag/writer.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <stdexcept>
#include <system_error>

#include "participants/lib/bag/mcap.hpp"
#include "participants/lib/bag/sqlite.hpp"

namespace vlrr::bag {

namespace fs = std::filesystem;

namespace {

// The tables ROS 2 Humble's sqlite3 storage creates (schema version 3).
constexpr int kDbSchemaVersion = 3;
constexpr const char* kCreateTables =
    "CREATE TABLE schema(schema_version INTEGER PRIMARY KEY,ros_distro TEXT NOT NULL);"
    "CREATE TABLE metadata(id INTEGER PRIMARY KEY,metadata_version INTEGER NOT NULL,metadata TEXT NOT NULL);"
    "CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,"
    "serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);"
    "CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, "
    "data BLOB NOT NULL);"
    "CREATE INDEX timestamp_idx ON messages (timestamp ASC);";

std::string strip_trailing_slashes(std::string s) {
  while (s.size() > 1 && s.back() == '/') s.pop_back();
  return s;
}

}  // namespace

// One storage file of the bag. The Writer keeps the batch and split logic; a File stores.
class Writer::File {
 public:
  virtual ~File() = default;
  virtual void add_topic(const TopicInfo& t) = 0;  // its index: the order of the calls
  virtual void write(std::size_t topic, int64_t timestamp_ns, const uint8_t* data, std::size_t size) = 0;
  virtual void begin() = 0;
  virtual void commit(int64_t now_ns) = 0;
  virtual uint64_t size_bytes() const = 0;
  // Stores what is pending and finishes the file, `m` the bag's metadata so far.
  virtual void close(const BagMetadata& m) = 0;

  std::size_t index = 0;  // in files_
  bool in_transaction = false;
  std::size_t batch_messages = 0;
  int64_t batch_start_ns = 0;
  bool split_pending = false;
};

class Writer::SqliteFile : public Writer::File {
 public:
  SqliteFile(const std::string& path, const WriterOptions& o) {
    db_ = std::make_unique<sql::Database>(path, sql::Database::Mode::Create);
    // WAL: a commit is an append, no fsync per batch; a crash keeps every committed batch.
    db_->exec("PRAGMA journal_mode=WAL;");
    db_->exec("PRAGMA synchronous=NORMAL;");
    for (const auto& p : o.pragmas) db_->exec("PRAGMA " + p + ";");
    db_->exec(kCreateTables);
    sql::Statement schema(*db_, "INSERT INTO schema (schema_version, ros_distro) VALUES (?, ?);");
    schema.bind(1, static_cast<int64_t>(kDbSchemaVersion)).bind(2, o.ros_distro).run();
    insert_message_ = std::make_unique<sql::Statement>(
        *db_, "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);");
    insert_topic_ = std::make_unique<sql::Statement>(
        *db_, "INSERT INTO topics (name, type, serialization_format, offered_qos_profiles) VALUES (?, ?, ?, ?);");
  }
  void add_topic(const TopicInfo& t) override {
    insert_topic_->bind(1, t.name).bind(2, t.type).bind(3, t.serialization_format).bind(4, t.offered_qos_profiles);
    insert_topic_->run();
    topic_ids_.push_back(db_->last_insert_id());
  }
  void write(std::size_t topic, int64_t timestamp_ns, const uint8_t* data, std::size_t size) override {
    insert_message_->bind(1, timestamp_ns).bind(2, topic_ids_[topic]).bind_blob(3, data, size);
    insert_message_->run();
  }
  void begin() override { db_->exec("BEGIN TRANSACTION;"); }
  void commit(int64_t) override { db_->exec("COMMIT;"); }
  uint64_t size_bytes() const override { return db_->size_bytes(); }
  void close(const BagMetadata& m) override {
    std::string error;
    try {
      if (in_transaction) {
        in_transaction = false;
        db_->exec("COMMIT;");
      }
    } catch (const std::exception& e) {
      error = e.what();
      try {
        db_->exec("ROLLBACK;");
      } catch (const std::exception&) {
      }
    }
    try {
      sql::Statement meta(*db_, "INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?);");
      meta.bind(1, static_cast<int64_t>(kWrittenMetadataVersion)).bind(2, metadata_to_yaml(m, false)).run();
      insert_message_.reset();
      insert_topic_.reset();
      // Back to a plain file: readers (ros2 bag, read-only media) need no -wal / -shm beside it.
      db_->exec("PRAGMA journal_mode=DELETE;");
    } catch (const std::exception& e) {
      if (error.empty()) error = e.what();
    }
    db_.reset();
    if (!error.empty()) throw std::runtime_error(error);
  }

 private:
  std::unique_ptr<sql::Database> db_;
  std::unique_ptr<sql::Statement> insert_message_;
  std::unique_ptr<sql::Statement> insert_topic_;
  std::vector<int64_t> topic_ids_;  // per writer topic index: its id in this file
};

class Writer::McapFile : public Writer::File {
 public:
  McapFile(const std::string& path, const WriterOptions& o) : chunk_max_ns_(o.mcap_chunk_max_ns) {
    mcap::WriterOptions mo;
    mo.compression = mcap::parse_compression(o.mcap_compression);
    mo.chunk_size = o.mcap_chunk_size;
    mo.profile = "ros2";
    mo.library = "vlrr bag (rosbag2 layout)";
    writer_ = std::make_unique<mcap::FileWriter>(path, mo);
    distro_ = o.ros_distro;
  }
  void add_topic(const TopicInfo& t) override {
    auto it = schema_ids_.find(t.type);
    if (it == schema_ids_.end())
      it = schema_ids_.emplace(t.type, writer_->add_schema(t.type, "ros2msg", t.message_definition)).first;
    std::map<std::string, std::string> meta{{"offered_qos_profiles", t.offered_qos_profiles}};
    if (!t.type_description_hash.empty()) meta["topic_type_hash"] = t.type_description_hash;
    channel_ids_.push_back(writer_->add_channel(it->second, t.name, t.serialization_format, meta));
  }
  void write(std::size_t topic, int64_t timestamp_ns, const uint8_t* data, std::size_t size) override {
    const auto t = static_cast<uint64_t>(std::max<int64_t>(0, timestamp_ns));
    writer_->write(channel_ids_[topic], t, t, data, size);
  }
  void begin() override {}
  // The open chunk's age counts from the first batch end that saw it.
  void commit(int64_t now_ns) override {
    if (writer_->open_chunk_bytes() == 0) {
      chunk_seen_ns_ = -1;
    } else if (chunk_seen_ns_ < 0) {
      chunk_seen_ns_ = now_ns;
    } else if (now_ns - chunk_seen_ns_ >= chunk_max_ns_) {
      writer_->flush();
      chunk_seen_ns_ = -1;
    }
  }
  uint64_t size_bytes() const override { return writer_->size_bytes() + writer_->open_chunk_bytes(); }
  void close(const BagMetadata& m) override {
    writer_->set_metadata("rosbag2", {{"serialized_metadata", metadata_to_yaml(m)}, {"ROS_DISTRO", distro_}});
    writer_->close();
  }

 private:
  std::unique_ptr<mcap::FileWriter> writer_;
  std::map<std::string, uint16_t> schema_ids_;  // per type
  std::vector<uint16_t> channel_ids_;           // per writer topic index
  std::string distro_;
  int64_t chunk_max_ns_;
  int64_t chunk_seen_ns_ = -1;
};

Writer::Writer(WriterOptions options) : options_(std::move(options)) {
  options_.uri = strip_trailing_slashes(options_.uri);
  if (options_.uri.empty()) throw std::runtime_error("bag directory: empty path");
  if (options_.storage != "sqlite3" && options_.storage != "mcap")
    throw std::runtime_error("bag storage '" + options_.storage + "': expected sqlite3 or mcap");
  if (options_.storage == "mcap") mcap::parse_compression(options_.mcap_compression);  // names a bad one now
  if (options_.max_batch_messages == 0) options_.max_batch_messages = 1;
  std::error_code ec;
  if (fs::exists(options_.uri, ec))
    throw std::runtime_error("bag directory " + options_.uri + ": already exists; choose another output directory");
  if (!fs::create_directories(options_.uri, ec) || ec)
    throw std::runtime_error("bag directory " + options_.uri + ": cannot create (" +
                             (ec ? ec.message() : std::string("unknown error")) + ")");
  open_file();
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception&) {
    // close() reports to callers that want to know; a destructor must not throw.
  }
}

int64_t Writer::now_ns() const {
  if (options_.monotonic_ns) return options_.monotonic_ns();
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void Writer::open_file() {
  const std::string stem = fs::path(options_.uri).filename().string();
  const bool mcap = options_.storage == "mcap";
  FileInfo info;
  info.path = stem + "_" + std::to_string(files_.size()) + (mcap ? ".mcap" : ".db3");
  const std::string path = options_.uri + "/" + info.path;
  std::unique_ptr<File> f;
  if (mcap) {
    f = std::make_unique<McapFile>(path, options_);
  } else {
    f = std::make_unique<SqliteFile>(path, options_);
  }
  f->index = files_.size();
  files_.push_back(info);
  file_ = std::move(f);
  for (const auto& t : topics_) file_->add_topic(t);
}

std::size_t Writer::add_topic(const TopicInfo& topic) {
  if (closed_) throw std::runtime_error("bag " + options_.uri + ": add_topic after close");
  for (std::size_t i = 0; i < topics_.size(); ++i)
    if (topics_[i].name == topic.name) return i;
  TopicInfo t = topic;
  t.message_count = 0;
  file_->add_topic(t);
  topics_.push_back(std::move(t));
  return topics_.size() - 1;
}

void Writer::maybe_split(int64_t timestamp_ns) {
  const FileInfo& info = files_[file_->index];
  bool split = file_->split_pending;
  if (options_.max_bagfile_duration_ns > 0 && info.message_count > 0 &&
      timestamp_ns - info.starting_time_ns >= options_.max_bagfile_duration_ns)
    split = true;
  if (!split || info.message_count == 0) return;
  close_file();
  open_file();
  // metadata.yaml at each split, so that a crash leaves the finished files described.
  write_metadata_file(options_.uri, metadata());
}

void Writer::write(std::size_t topic, int64_t timestamp_ns, const uint8_t* data, std::size_t size) {
  if (closed_) throw std::runtime_error("bag " + options_.uri + ": write after close");
  if (topic >= topics_.size()) throw std::logic_error("bag writer: unknown topic index " + std::to_string(topic));
  maybe_split(timestamp_ns);
  if (!file_->in_transaction) {
    file_->begin();
    file_->in_transaction = true;
    file_->batch_messages = 0;
    file_->batch_start_ns = now_ns();
  }
  file_->write(topic, timestamp_ns, data, size);
  FileInfo& info = files_[file_->index];
  if (info.message_count == 0 || timestamp_ns < info.starting_time_ns) {
    const int64_t end = info.message_count == 0 ? timestamp_ns : info.starting_time_ns + info.duration_ns;
    info.starting_time_ns = timestamp_ns;
    info.duration_ns = end - timestamp_ns;
  } else if (timestamp_ns - info.starting_time_ns > info.duration_ns) {
    info.duration_ns = timestamp_ns - info.starting_time_ns;
  }
  ++info.message_count;
  ++topics_[topic].message_count;
  if (++file_->batch_messages >= options_.max_batch_messages) flush();
  else flush_if_due();
}

void Writer::flush_if_due() {
  if (file_ && file_->in_transaction && now_ns() - file_->batch_start_ns >= options_.max_batch_ns) flush();
}

void Writer::flush() {
  if (!file_ || !file_->in_transaction) return;
  file_->in_transaction = false;
  file_->commit(now_ns());
  if (options_.max_bagfile_size > 0 && file_->size_bytes() >= options_.max_bagfile_size) file_->split_pending = true;
}

void Writer::close_file() {
  if (!file_) return;
  std::unique_ptr<File> f = std::move(file_);
  f->close(metadata());
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  std::string error;
  try {
    close_file();
  } catch (const std::exception& e) {
    error = e.what();
  }
  try {
    write_metadata_file(options_.uri, metadata());
  } catch (const std::exception& e) {
    if (error.empty()) error = e.what();
  }
  if (!error.empty()) throw std::runtime_error(error);
}

BagMetadata Writer::metadata() const {
  BagMetadata m;
  m.version = kWrittenMetadataVersion;
  m.storage_identifier = options_.storage;
  m.topics = topics_;
  m.files = files_;
  int64_t start = kNoStartingTime, end = 0;
  for (const auto& f : files_) {
    m.relative_file_paths.push_back(f.path);
    m.message_count += f.message_count;
    if (f.message_count == 0) continue;
    start = std::min(start, f.starting_time_ns);
    end = std::max(end, f.starting_time_ns + f.duration_ns);
  }
  m.starting_time_ns = start;
  m.duration_ns = start == kNoStartingTime ? 0 : end - start;
  m.ros_distro = options_.ros_distro;
  return m;
}

}  // namespace vlrr::bag
