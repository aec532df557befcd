// A thin RAII layer over the SQLite C API for the bag writer and reader: one connection,
// prepared statements, and errors as std::runtime_error naming the database file.
//
// Invariants: a Statement never outlives its Database; every failing call throws, so
// callers never check return codes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>

struct sqlite3;
struct sqlite3_stmt;

namespace vlrr::bag::sql {

class Database {
 public:
  enum class Mode { ReadOnly, Create };
  // Opens `path` read-only, or read-write creating it when missing. Read-only never
  // writes a file beside it (no -shm, no -wal) unless a writer's -wal is already there.
  Database(const std::string& path, Mode mode);
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Runs one or more statements without results.
  void exec(const std::string& sql);
  bool has_table(const std::string& table);
  bool has_column(const std::string& table, const std::string& column);
  // Pages in use times page size: the file's size once everything is checkpointed.
  uint64_t size_bytes();
  int64_t last_insert_id() const;

  const std::string& path() const { return path_; }
  sqlite3* raw() const { return db_; }
  // Throws "bag file PATH: WHAT: <sqlite message>" (with "disk full" spelled out).
  [[noreturn]] void fail(const std::string& what, int rc) const;

 private:
  std::string path_;
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement(Database& db, const std::string& sql);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binding indices count from 1, as in SQL.
  Statement& bind(int i, int64_t v);
  Statement& bind(int i, const std::string& v);
  Statement& bind_blob(int i, const uint8_t* data, std::size_t size);
  // Advances one row: true while a row is there, false when done.
  bool step();
  // Runs a statement without results to completion and resets it for the next bindings.
  void run();
  void reset();

  // Columns count from 0.
  bool is_null(int col) const;
  int64_t int64(int col) const;
  std::string text(int col) const;
  std::pair<const uint8_t*, std::size_t> blob(int col) const;

 private:
  Database& db_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace vlrr::bag::sql
