#include "participants/lib/bag/writer.hpp"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <stdexcept>
#include <system_error>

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

struct Writer::File {
  std::unique_ptr<sql::Database> db;
  std::unique_ptr<sql::Statement> insert_message;
  std::unique_ptr<sql::Statement> insert_topic;
  std::vector<int64_t> topic_ids;  // per writer topic index: its id in this file
  std::size_t index = 0;           // in files_
  bool in_transaction = false;
  std::size_t batch_messages = 0;
  int64_t batch_start_ns = 0;
  bool split_pending = false;
  int64_t last_timestamp_ns = 0;
};

Writer::Writer(WriterOptions options) : options_(std::move(options)) {
  options_.uri = strip_trailing_slashes(options_.uri);
  if (options_.uri.empty()) throw std::runtime_error("bag directory: empty path");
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
  FileInfo info;
  info.path = stem + "_" + std::to_string(files_.size()) + ".db3";
  const std::string path = options_.uri + "/" + info.path;
  auto f = std::make_unique<File>();
  f->db = std::make_unique<sql::Database>(path, sql::Database::Mode::Create);
  // WAL: a commit is an append, no fsync per batch; a crash keeps every committed batch.
  f->db->exec("PRAGMA journal_mode=WAL;");
  f->db->exec("PRAGMA synchronous=NORMAL;");
  for (const auto& p : options_.pragmas) f->db->exec("PRAGMA " + p + ";");
  f->db->exec(kCreateTables);
  sql::Statement schema(*f->db, "INSERT INTO schema (schema_version, ros_distro) VALUES (?, ?);");
  schema.bind(1, static_cast<int64_t>(kDbSchemaVersion)).bind(2, options_.ros_distro).run();
  f->insert_message = std::make_unique<sql::Statement>(
      *f->db, "INSERT INTO messages (timestamp, topic_id, data) VALUES (?, ?, ?);");
  f->insert_topic = std::make_unique<sql::Statement>(
      *f->db, "INSERT INTO topics (name, type, serialization_format, offered_qos_profiles) VALUES (?, ?, ?, ?);");
  f->index = files_.size();
  files_.push_back(info);
  file_ = std::move(f);
  for (const auto& t : topics_) {
    file_->insert_topic->bind(1, t.name).bind(2, t.type).bind(3, t.serialization_format).bind(4, t.offered_qos_profiles);
    file_->insert_topic->run();
    file_->topic_ids.push_back(file_->db->last_insert_id());
  }
}

std::size_t Writer::add_topic(const TopicInfo& topic) {
  if (closed_) throw std::runtime_error("bag " + options_.uri + ": add_topic after close");
  for (std::size_t i = 0; i < topics_.size(); ++i)
    if (topics_[i].name == topic.name) return i;
  TopicInfo t = topic;
  t.message_count = 0;
  file_->insert_topic->bind(1, t.name).bind(2, t.type).bind(3, t.serialization_format).bind(4, t.offered_qos_profiles);
  file_->insert_topic->run();
  file_->topic_ids.push_back(file_->db->last_insert_id());
  topics_.push_back(std::move(t));
  return topics_.size() - 1;
}

void Writer::begin_if_needed() {
  if (file_->in_transaction) return;
  file_->db->exec("BEGIN TRANSACTION;");
  file_->in_transaction = true;
  file_->batch_messages = 0;
  file_->batch_start_ns = now_ns();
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
  begin_if_needed();
  sql::Statement& ins = *file_->insert_message;
  ins.bind(1, timestamp_ns).bind(2, file_->topic_ids[topic]).bind_blob(3, data, size);
  ins.run();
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
  file_->db->exec("COMMIT;");
  if (options_.max_bagfile_size > 0 && file_->db->size_bytes() >= options_.max_bagfile_size)
    file_->split_pending = true;
}

void Writer::close_file() {
  if (!file_) return;
  std::unique_ptr<File> f = std::move(file_);
  std::string error;
  try {
    if (f->in_transaction) {
      f->in_transaction = false;
      f->db->exec("COMMIT;");
    }
  } catch (const std::exception& e) {
    error = e.what();
    try {
      f->db->exec("ROLLBACK;");
    } catch (const std::exception&) {
    }
  }
  try {
    sql::Statement meta(*f->db, "INSERT INTO metadata (metadata_version, metadata) VALUES (?, ?);");
    meta.bind(1, static_cast<int64_t>(kWrittenMetadataVersion)).bind(2, metadata_to_yaml(metadata(), false)).run();
    f->insert_message.reset();
    f->insert_topic.reset();
    // Back to a plain file: readers (ros2 bag, read-only media) need no -wal / -shm beside it.
    f->db->exec("PRAGMA journal_mode=DELETE;");
  } catch (const std::exception& e) {
    if (error.empty()) error = e.what();
  }
  f.reset();
  if (!error.empty()) throw std::runtime_error(error);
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
  m.storage_identifier = "sqlite3";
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
