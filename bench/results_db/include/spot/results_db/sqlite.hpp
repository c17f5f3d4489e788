// A small RAII wrapper of the SQLite C API (libsqlite3): a connection, prepared statements with
// typed binds and reads. Errors are returned as text, never thrown.
#pragma once

#include <cstdint>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace spot::results_db {

class Statement;

class Database {
 public:
  Database() = default;
  ~Database();
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;

  // Open (create when missing) the file. False with *error.
  bool open(const std::string& path, std::string* error);
  void close();
  // Run SQL text without results (several statements allowed). False with *error.
  bool exec(const std::string& sql, std::string* error);
  // Prepare one statement. False with *error.
  bool prepare(const std::string& sql, Statement* out, std::string* error);
  std::int64_t last_insert_rowid() const;
  int changes() const;
  std::string last_error() const;

 private:
  sqlite3* db_ = nullptr;
};

class Statement {
 public:
  Statement() = default;
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  // Binds by 1-based index.
  void bind(int i, const std::string& v);
  void bind(int i, std::int64_t v);
  void bind(int i, int v) { bind(i, static_cast<std::int64_t>(v)); }
  void bind(int i, double v);
  void bind_null(int i);
  // One step: true while a row is available; *done when the statement finished; false and !*done
  // on an error.
  bool step(bool* done);
  // Run to completion (INSERT/UPDATE). False on an error.
  bool run();
  void reset();
  // Reads of the current row by 0-based column.
  std::string text(int col) const;
  std::int64_t integer(int col) const;
  double real(int col) const;
  bool is_null(int col) const;

 private:
  friend class Database;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace spot::results_db
