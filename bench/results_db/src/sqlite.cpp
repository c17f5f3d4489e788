#include "spot/results_db/sqlite.hpp"

#include <sqlite3.h>

namespace spot::results_db {

Database::~Database() { close(); }

bool Database::open(const std::string& path, std::string* error) {
  close();
  if (sqlite3_open_v2(path.c_str(), &db_, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE, nullptr) != SQLITE_OK) {
    *error = path + ": " + (db_ ? sqlite3_errmsg(db_) : "cannot open");
    close();
    return false;
  }
  return true;
}

void Database::close() {
  if (db_) sqlite3_close_v2(db_);
  db_ = nullptr;
}

bool Database::exec(const std::string& sql, std::string* error) {
  char* msg = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &msg) != SQLITE_OK) {
    *error = msg ? msg : "sqlite error";
    sqlite3_free(msg);
    return false;
  }
  return true;
}

bool Database::prepare(const std::string& sql, Statement* out, std::string* error) {
  if (out->stmt_) sqlite3_finalize(out->stmt_);
  out->stmt_ = nullptr;
  if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &out->stmt_, nullptr) != SQLITE_OK) {
    *error = sqlite3_errmsg(db_) + std::string(" in: ") + sql;
    return false;
  }
  return true;
}

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }
int Database::changes() const { return sqlite3_changes(db_); }
std::string Database::last_error() const { return db_ ? sqlite3_errmsg(db_) : "not open"; }

Statement::~Statement() {
  if (stmt_) sqlite3_finalize(stmt_);
}

void Statement::bind(int i, const std::string& v) {
  sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT);
}
void Statement::bind(int i, std::int64_t v) { sqlite3_bind_int64(stmt_, i, v); }
void Statement::bind(int i, double v) { sqlite3_bind_double(stmt_, i, v); }
void Statement::bind_null(int i) { sqlite3_bind_null(stmt_, i); }

bool Statement::step(bool* done) {
  const int rc = sqlite3_step(stmt_);
  *done = rc == SQLITE_DONE;
  return rc == SQLITE_ROW;
}

bool Statement::run() {
  bool done = false;
  while (step(&done)) {
  }
  reset();
  return done;
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Statement::text(int col) const {
  const unsigned char* t = sqlite3_column_text(stmt_, col);
  return t ? std::string(reinterpret_cast<const char*>(t), static_cast<std::size_t>(sqlite3_column_bytes(stmt_, col)))
           : std::string();
}
std::int64_t Statement::integer(int col) const { return sqlite3_column_int64(stmt_, col); }
double Statement::real(int col) const { return sqlite3_column_double(stmt_, col); }
bool Statement::is_null(int col) const { return sqlite3_column_type(stmt_, col) == SQLITE_NULL; }

}  // namespace spot::results_db
