#include "colmap_bridge/sqlite_util.h"

#include <sqlite3.h>

#include <cmath>

#include "core/error.h"

namespace ento3d::internal {

SqliteConnection::SqliteConnection(const std::filesystem::path& path,
                                   bool create, bool read_only)
    : path_(path) {
  int flags = read_only ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE;
  if (create && !read_only) flags |= SQLITE_OPEN_CREATE;
  const int rc = sqlite3_open_v2(path.c_str(), &db_, flags, nullptr);
  if (rc != SQLITE_OK) {
    const std::string message =
        db_ != nullptr ? sqlite3_errmsg(db_) : sqlite3_errstr(rc);
    sqlite3_close_v2(db_);
    db_ = nullptr;
    throw FileError(
        StrCat(path.string(), ": cannot open SQLite database (", message, ")"));
  }
  sqlite3_extended_result_codes(db_, 1);
}

SqliteConnection::~SqliteConnection() {
  if (db_ != nullptr) sqlite3_close_v2(db_);
}

void SqliteConnection::Execute(const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    const std::string text = message != nullptr ? message : "unknown error";
    sqlite3_free(message);
    throw FormatError(StrCat(path_.string(), ": SQL failed (", text,
                             ") while running: ", sql.substr(0, 80)));
  }
}

void SqliteConnection::Fail(const std::string& what) const {
  throw FormatError(
      StrCat(path_.string(), ": ", what, " (", sqlite3_errmsg(db_), ")"));
}

int64_t SqliteConnection::LastInsertRowId() const {
  return sqlite3_last_insert_rowid(db_);
}

SqliteStatement::SqliteStatement(const SqliteConnection& connection,
                                 const std::string& sql)
    : connection_(connection) {
  if (sqlite3_prepare_v2(connection.handle(), sql.c_str(), -1, &stmt_,
                         nullptr) != SQLITE_OK) {
    connection.Fail(StrCat("cannot prepare \"", sql.substr(0, 80), "\""));
  }
}

SqliteStatement::~SqliteStatement() { sqlite3_finalize(stmt_); }

void SqliteStatement::BindInt64(int index, int64_t value) {
  if (sqlite3_bind_int64(stmt_, index, value) != SQLITE_OK)
    connection_.Fail("cannot bind an integer");
}

void SqliteStatement::BindDouble(int index, double value) {
  if (std::isnan(value)) return BindNull(index);
  if (sqlite3_bind_double(stmt_, index, value) != SQLITE_OK)
    connection_.Fail("cannot bind a real");
}

void SqliteStatement::BindNull(int index) {
  if (sqlite3_bind_null(stmt_, index) != SQLITE_OK)
    connection_.Fail("cannot bind NULL");
}

void SqliteStatement::BindText(int index, const std::string& value) {
  if (sqlite3_bind_text(stmt_, index, value.data(),
                        static_cast<int>(value.size()),
                        SQLITE_TRANSIENT) != SQLITE_OK)
    connection_.Fail("cannot bind text");
}

void SqliteStatement::BindBlob(int index, const void* data, size_t num_bytes) {
  // A zero-length blob from a null pointer would be stored as NULL.
  static const char kEmpty = 0;
  if (sqlite3_bind_blob64(stmt_, index, num_bytes == 0 ? &kEmpty : data,
                          num_bytes, SQLITE_TRANSIENT) != SQLITE_OK)
    connection_.Fail("cannot bind a blob");
}

bool SqliteStatement::Step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  connection_.Fail(StrCat("cannot run \"",
                          std::string(sqlite3_sql(stmt_)).substr(0, 80), "\""));
}

void SqliteStatement::Run() {
  Step();
  Reset();
}

void SqliteStatement::Reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

bool SqliteStatement::IsNull(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

int64_t SqliteStatement::ColumnInt64(int column) const {
  return sqlite3_column_int64(stmt_, column);
}

double SqliteStatement::ColumnDouble(int column) const {
  return sqlite3_column_double(stmt_, column);
}

std::string SqliteStatement::ColumnText(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return std::string();
  return std::string(reinterpret_cast<const char*>(text),
                     static_cast<size_t>(sqlite3_column_bytes(stmt_, column)));
}

std::string SqliteStatement::ColumnBlob(int column) const {
  const void* data = sqlite3_column_blob(stmt_, column);
  const int num_bytes = sqlite3_column_bytes(stmt_, column);
  if (data == nullptr || num_bytes <= 0) return std::string();
  return std::string(static_cast<const char*>(data),
                     static_cast<size_t>(num_bytes));
}

}  // namespace ento3d::internal
