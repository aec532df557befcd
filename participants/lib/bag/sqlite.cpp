#include "participants/lib/bag/sqlite.hpp"

#include <sqlite3.h>
#include <sys/stat.h>

#include <cctype>

namespace vlrr::bag::sql {

namespace {

// A file: URI for `path` (RFC 3986: every byte but the unreserved ones and '/' escaped).
std::string file_uri(const std::string& path, const std::string& query) {
  static const char* hex = "0123456789ABCDEF";
  std::string uri = "file:";
  for (const unsigned char c : path) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '.' || c == '_' || c == '~') {
      uri += static_cast<char>(c);
    } else {
      uri += '%';
      uri += hex[c >> 4];
      uri += hex[c & 15];
    }
  }
  return uri + "?" + query;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

}  // namespace

Database::Database(const std::string& path, Mode mode) : path_(path) {
  int flags = mode == Mode::ReadOnly ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE);
  std::string name = path;
  // Reading never writes beside the bag: a WAL-mode file (as ROS 2 writes them) opened
  // plainly read-only still creates -shm (and fails in a read-only folder). With no -wal
  // or -journal beside it, no writer is at work, so the file is opened immutable: no
  // lock, no -shm, nothing written. A bag being recorded (or left by a writer that died)
  // has its -wal: that one is read as SQLite reads a live database, to see its frames.
  if (mode == Mode::ReadOnly && !exists(path + "-wal") && !exists(path + "-journal")) {
    name = file_uri(path, "immutable=1");
    flags |= SQLITE_OPEN_URI;
  }
  const int rc = sqlite3_open_v2(name.c_str(), &db_, flags | SQLITE_OPEN_NOMUTEX, nullptr);
  if (rc != SQLITE_OK) {
    const std::string msg = db_ ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close(db_);
    db_ = nullptr;
    throw std::runtime_error("bag file " + path + ": cannot open (" + msg + ")");
  }
  sqlite3_extended_result_codes(db_, 1);
  // A busy database (a reader during a recording) waits a little instead of failing at once.
  sqlite3_busy_timeout(db_, 2000);
}

Database::~Database() { sqlite3_close(db_); }

void Database::fail(const std::string& what, int rc) const {
  std::string msg = sqlite3_errmsg(db_);
  if ((rc & 0xff) == SQLITE_FULL) msg = "disk full or size limit reached: " + msg;
  throw std::runtime_error("bag file " + path_ + ": " + what + " (" + msg + ")");
}

void Database::exec(const std::string& sql) {
  char* err = nullptr;
  const int rc = sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err);
  sqlite3_free(err);
  if (rc != SQLITE_OK) fail("cannot run '" + sql.substr(0, 60) + "'", rc);
}

bool Database::has_table(const std::string& table) {
  Statement s(*this, "SELECT 1 FROM sqlite_master WHERE type='table' AND name=?;");
  s.bind(1, table);
  return s.step();
}

bool Database::has_column(const std::string& table, const std::string& column) {
  Statement s(*this, "SELECT 1 FROM pragma_table_info(?) WHERE name=?;");
  s.bind(1, table).bind(2, column);
  return s.step();
}

uint64_t Database::size_bytes() {
  Statement count(*this, "PRAGMA page_count;");
  Statement size(*this, "PRAGMA page_size;");
  count.step();
  size.step();
  return static_cast<uint64_t>(count.int64(0)) * static_cast<uint64_t>(size.int64(0));
}

int64_t Database::last_insert_id() const { return sqlite3_last_insert_rowid(db_); }

Statement::Statement(Database& db, const std::string& sql) : db_(db) {
  const int rc = sqlite3_prepare_v2(db.raw(), sql.c_str(), -1, &stmt_, nullptr);
  if (rc != SQLITE_OK) db.fail("cannot prepare '" + sql.substr(0, 60) + "'", rc);
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Statement& Statement::bind(int i, int64_t v) {
  const int rc = sqlite3_bind_int64(stmt_, i, v);
  if (rc != SQLITE_OK) db_.fail("cannot bind", rc);
  return *this;
}

Statement& Statement::bind(int i, const std::string& v) {
  const int rc = sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
  if (rc != SQLITE_OK) db_.fail("cannot bind", rc);
  return *this;
}

Statement& Statement::bind_blob(int i, const uint8_t* data, std::size_t size) {
  // SQLITE_STATIC: the caller keeps the bytes alive until run() returns.
  const int rc = sqlite3_bind_blob64(stmt_, i, size ? data : reinterpret_cast<const uint8_t*>(""), size, SQLITE_STATIC);
  if (rc != SQLITE_OK) db_.fail("cannot bind", rc);
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string sql = sqlite3_sql(stmt_) ? sqlite3_sql(stmt_) : "";
  sqlite3_reset(stmt_);
  db_.fail("cannot " + std::string(sqlite3_stmt_readonly(stmt_) ? "read" : "write") + " ('" + sql.substr(0, 40) + "')",
           rc);
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool Statement::is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

int64_t Statement::int64(int col) const { return sqlite3_column_int64(stmt_, col); }

std::string Statement::text(int col) const {
  const auto* p = sqlite3_column_text(stmt_, col);
  const int n = sqlite3_column_bytes(stmt_, col);
  return p ? std::string(reinterpret_cast<const char*>(p), static_cast<std::size_t>(n)) : std::string();
}

std::pair<const uint8_t*, std::size_t> Statement::blob(int col) const {
  const auto* p = static_cast<const uint8_t*>(sqlite3_column_blob(stmt_, col));
  const int n = sqlite3_column_bytes(stmt_, col);
  return {p, static_cast<std::size_t>(n)};
}

}  // namespace vlrr::bag::sql
