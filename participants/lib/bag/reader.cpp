#include "participants/lib/bag/reader.hpp"

#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <stdexcept>
#include <system_error>

#include "participants/lib/bag/mcap.hpp"
#include "participants/lib/bag/sqlite.hpp"

namespace vlrr::bag {

namespace fs = std::filesystem;

namespace {

// The split index of "name_12.db3" (12), or -1.
long split_index(const std::string& filename) {
  const auto dot = filename.rfind('.');
  const auto us = filename.rfind('_', dot);
  if (dot == std::string::npos || us == std::string::npos || us + 1 >= dot) return -1;
  long v = 0;
  for (std::size_t i = us + 1; i < dot; ++i) {
    if (filename[i] < '0' || filename[i] > '9') return -1;
    v = v * 10 + (filename[i] - '0');
  }
  return v;
}

bool is_mcap_path(const std::string& path) { return fs::path(path).extension() == ".mcap"; }

bool is_bag_file(const fs::path& p) { return p.extension() == ".db3" || p.extension() == ".mcap"; }

}  // namespace

std::string canonical_type(const std::string& type) {
  const auto a = type.find('/');
  if (a == std::string::npos || type.find('/', a + 1) != std::string::npos) return type;
  return type.substr(0, a) + "/msg/" + type.substr(a + 1);
}

struct Reader::Cursor {
  std::unique_ptr<sql::Database> db;
  std::unique_ptr<sql::Statement> select;
  std::unique_ptr<mcap::FileReader> mcap;
  std::map<int64_t, std::size_t> ids;  // db topic id -> topic index
};

Reader::Reader(const std::string& uri) : uri_(uri) {
  std::error_code ec;
  if (fs::is_regular_file(uri, ec)) {
    files_.push_back(fs::absolute(uri).string());
    dir_ = fs::absolute(uri).parent_path().string();
  } else if (fs::is_directory(uri, ec)) {
    dir_ = fs::absolute(uri).string();
    has_metadata_file_ = fs::exists(dir_ + "/metadata.yaml", ec);
    if (has_metadata_file_) {
      metadata_ = read_metadata_file(dir_);
      if (!metadata_.storage_identifier.empty() && metadata_.storage_identifier != "sqlite3" &&
          metadata_.storage_identifier != "mcap")
        throw std::runtime_error("bag " + uri + ": storage '" + metadata_.storage_identifier +
                                 "' is not supported (sqlite3 and mcap are)");
      if (!metadata_.compression_format.empty())
        throw std::runtime_error("bag " + uri + ": compressed bags (" + metadata_.compression_format +
                                 ") are not supported");
      for (const auto& rel : metadata_.relative_file_paths) {
        // Old bags name files relative to the bag's parent ("bag/bag_0.db3").
        std::string found;
        for (const fs::path& p : {fs::path(dir_) / rel, fs::path(dir_).parent_path() / rel,
                                  fs::path(dir_) / fs::path(rel).filename()})
          if (fs::is_regular_file(p, ec)) {
            found = p.lexically_normal().string();
            break;
          }
        if (found.empty()) throw std::runtime_error("bag " + uri + ": file " + rel + " of metadata.yaml is missing");
        files_.push_back(found);
      }
    } else {
      for (const auto& e : fs::directory_iterator(dir_, ec))
        if (e.is_regular_file() && is_bag_file(e.path())) files_.push_back(e.path().string());
      std::sort(files_.begin(), files_.end(), [](const std::string& a, const std::string& b) {
        const long ia = split_index(fs::path(a).filename().string()), ib = split_index(fs::path(b).filename().string());
        return ia != ib ? ia < ib : a < b;
      });
    }
    if (files_.empty()) throw std::runtime_error("bag " + uri + ": no .db3 or .mcap file");
  } else {
    throw std::runtime_error("bag " + uri + ": no such directory or file");
  }
  topics_ = metadata_.topics;
  for (std::size_t f = 0; f < files_.size(); ++f) read_topics_of(f);
  if (!has_metadata_file_) {
    metadata_ = scan();
    for (std::size_t i = 0; i < topics_.size(); ++i) topics_[i].message_count = metadata_.topics[i].message_count;
  }
}

Reader::~Reader() = default;

std::size_t Reader::merge_topic(const TopicInfo& t) {
  auto it = std::find_if(topics_.begin(), topics_.end(), [&](const TopicInfo& x) { return x.name == t.name; });
  if (it == topics_.end()) {
    topics_.push_back(t);
    topics_.back().message_count = 0;
    return topics_.size() - 1;
  }
  if (!t.type.empty()) it->type = t.type;
  if (!t.serialization_format.empty()) it->serialization_format = t.serialization_format;
  if (!t.offered_qos_profiles.empty()) it->offered_qos_profiles = t.offered_qos_profiles;
  if (!t.type_description_hash.empty()) it->type_description_hash = t.type_description_hash;
  if (!t.message_definition.empty()) it->message_definition = t.message_definition;
  return static_cast<std::size_t>(it - topics_.begin());
}

void Reader::read_topics_of(std::size_t file) {
  topic_ids_.emplace_back();
  if (is_mcap_path(files_[file])) {
    mcap::FileReader fr(files_[file]);
    if (!fr.damage().empty()) warnings_.push_back(fr.damage());
    if (!fr.indexed()) warnings_.push_back("MCAP file " + files_[file] + ": no summary; read by scanning its data section");
    for (const auto& [id, ch] : fr.channels()) {
      TopicInfo t;
      t.name = ch.topic;
      t.serialization_format = ch.message_encoding;
      const auto s = fr.schemas().find(ch.schema_id);
      if (s != fr.schemas().end()) {
        t.type = s->second.name;
        if (s->second.encoding == "ros2msg") t.message_definition = s->second.data;
      }
      if (auto q = ch.metadata.find("offered_qos_profiles"); q != ch.metadata.end()) t.offered_qos_profiles = q->second;
      if (auto h = ch.metadata.find("topic_type_hash"); h != ch.metadata.end()) t.type_description_hash = h->second;
      topic_ids_.back().emplace_back(id, merge_topic(t));
    }
    return;
  }
  sql::Database db(files_[file], sql::Database::Mode::ReadOnly);
  if (!db.has_table("topics") || !db.has_table("messages"))
    throw std::runtime_error("bag file " + files_[file] + ": not a rosbag2 sqlite3 file (no topics/messages table)");
  // Iron and later keep each type's full definition beside the topics.
  std::map<std::string, std::string> definitions;
  if (db.has_table("message_definitions") && db.has_column("message_definitions", "encoded_message_definition")) {
    sql::Statement d(db, "SELECT topic_type, encoding, encoded_message_definition FROM message_definitions;");
    while (d.step())
      if (d.text(1) == "ros2msg") definitions[d.text(0)] = d.text(2);
  }
  const bool has_qos = db.has_column("topics", "offered_qos_profiles");
  const bool has_hash = db.has_column("topics", "type_description_hash");
  std::string q = "SELECT id, name, type, serialization_format";
  q += has_qos ? ", offered_qos_profiles" : ", ''";
  q += has_hash ? ", type_description_hash" : ", ''";
  q += " FROM topics ORDER BY id;";
  sql::Statement s(db, q);
  while (s.step()) {
    TopicInfo t;
    t.name = s.text(1);
    t.type = s.text(2);
    t.serialization_format = s.text(3);
    t.offered_qos_profiles = s.text(4);
    t.type_description_hash = s.text(5);
    if (auto d = definitions.find(t.type); d != definitions.end()) t.message_definition = d->second;
    topic_ids_.back().emplace_back(s.int64(0), merge_topic(t));
  }
}

BagMetadata Reader::scan() const {
  BagMetadata m;
  m.version = has_metadata_file_ ? metadata_.version : kWrittenMetadataVersion;
  m.storage_identifier = !files_.empty() && is_mcap_path(files_.front()) ? "mcap" : "sqlite3";
  m.ros_distro = metadata_.ros_distro;
  m.topics = topics_;
  for (auto& t : m.topics) t.message_count = 0;
  int64_t start = kNoStartingTime, end = std::numeric_limits<int64_t>::min();
  for (std::size_t f = 0; f < files_.size(); ++f) {
    FileInfo fi;
    fi.path = fs::path(files_[f]).lexically_relative(dir_).string();
    int64_t fstart = kNoStartingTime, fend = std::numeric_limits<int64_t>::min();
    auto add = [&](int64_t id, uint64_t n, int64_t first, int64_t last) {
      for (const auto& [db_id, index] : topic_ids_[f])
        if (db_id == id) m.topics[index].message_count += n;
      fi.message_count += n;
      fstart = std::min(fstart, first);
      fend = std::max(fend, last);
    };
    if (is_mcap_path(files_[f])) {
      mcap::FileReader fr(files_[f]);
      const mcap::Statistics st = fr.statistics();
      // Per channel only the counts are known: the file's first and last stamps stand for each.
      for (const auto& [id, n] : st.channel_message_counts)
        add(id, n, static_cast<int64_t>(st.start), static_cast<int64_t>(st.end));
    } else {
      sql::Database db(files_[f], sql::Database::Mode::ReadOnly);
      sql::Statement s(db, "SELECT topic_id, COUNT(*), MIN(timestamp), MAX(timestamp) FROM messages GROUP BY topic_id;");
      while (s.step()) add(s.int64(0), static_cast<uint64_t>(s.int64(1)), s.int64(2), s.int64(3));
    }
    if (fi.message_count > 0) {
      fi.starting_time_ns = fstart;
      fi.duration_ns = fend - fstart;
      start = std::min(start, fstart);
      end = std::max(end, fend);
    }
    m.message_count += fi.message_count;
    m.relative_file_paths.push_back(fi.path);
    m.files.push_back(fi);
  }
  m.starting_time_ns = start;
  m.duration_ns = start == kNoStartingTime ? 0 : end - start;
  return m;
}

uint64_t Reader::size_bytes() const {
  uint64_t n = 0;
  std::error_code ec;
  for (const auto& f : files_) {
    const auto s = fs::file_size(f, ec);
    if (!ec) n += s;
  }
  return n;
}

void Reader::open(const std::vector<std::string>& topic_names, int64_t start_ns) {
  selected_.clear();
  for (const auto& name : topic_names) {
    auto it = std::find_if(topics_.begin(), topics_.end(), [&](const TopicInfo& t) { return t.name == name; });
    if (it == topics_.end()) throw std::runtime_error("bag " + uri_ + ": no topic " + name);
    selected_.push_back(static_cast<std::size_t>(it - topics_.begin()));
  }
  start_ns_ = start_ns;
  opened_ = true;
  file_ = 0;
  cursor_.reset();
  open_file(0);
}

bool Reader::open_file(std::size_t file) {
  cursor_.reset();
  if (file >= files_.size()) return false;
  auto c = std::make_unique<Cursor>();
  std::string ids;
  std::set<uint16_t> channels;
  for (const auto& [db_id, index] : topic_ids_[file]) {
    c->ids[db_id] = index;
    if (std::find(selected_.begin(), selected_.end(), index) != selected_.end()) {
      ids += (ids.empty() ? "" : ",") + std::to_string(db_id);
      channels.insert(static_cast<uint16_t>(db_id));
    }
  }
  if (is_mcap_path(files_[file])) {
    c->mcap = std::make_unique<mcap::FileReader>(files_[file]);
    c->mcap->open(channels, static_cast<uint64_t>(std::max<int64_t>(0, start_ns_)));
    cursor_ = std::move(c);
    return true;
  }
  c->db = std::make_unique<sql::Database>(files_[file], sql::Database::Mode::ReadOnly);
  std::string q = "SELECT topic_id, timestamp, data FROM messages WHERE timestamp >= ?";
  if (!selected_.empty()) q += " AND topic_id IN (" + ids + ")";
  q += " ORDER BY timestamp, id;";
  c->select = std::make_unique<sql::Statement>(*c->db, q);
  c->select->bind(1, start_ns_);
  cursor_ = std::move(c);
  return true;
}

bool Reader::next(BagMessage& m) {
  if (!opened_) open();
  while (cursor_) {
    if (cursor_->mcap) {
      mcap::Message mm;
      bool got = false;
      while (cursor_->mcap->next(mm)) {
        auto it = cursor_->ids.find(mm.channel_id);
        if (it == cursor_->ids.end()) continue;  // a message of no channel: skip
        if (!selected_.empty() && std::find(selected_.begin(), selected_.end(), it->second) == selected_.end()) continue;
        m.topic = it->second;
        m.timestamp_ns = static_cast<int64_t>(mm.log_time);
        m.data = std::move(mm.data);
        got = true;
        break;
      }
      if (got) return true;
    } else if (cursor_->select->step()) {
      const int64_t id = cursor_->select->int64(0);
      auto it = cursor_->ids.find(id);
      if (it == cursor_->ids.end()) continue;  // a message of no topic: skip, as rosbag2 does
      m.topic = it->second;
      m.timestamp_ns = cursor_->select->int64(1);
      const auto [p, n] = cursor_->select->blob(2);
      m.data.assign(p, p + n);
      return true;
    }
    ++file_;
    open_file(file_);
  }
  return false;
}

}  // namespace vlrr::bag
