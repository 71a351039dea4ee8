// Thin RAII wrappers over SQLite's C API for database.cc. Private to
// colmap_bridge: SQLite never appears in a public header. Every failure
// becomes an ento3d error naming the database file.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

struct sqlite3;
struct sqlite3_stmt;

namespace ento3d::internal {

class SqliteConnection {
 public:
  // Opens `path` read-write (creating it when `create`), or read-only.
  // Throws FileError naming the file when it cannot be opened.
  SqliteConnection(const std::filesystem::path& path, bool create,
                   bool read_only);
  ~SqliteConnection();
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;

  // Runs one or more statements without results; throws FormatError with
  // SQLite's message and the file.
  void Execute(const std::string& sql);
  // Throws FormatError "<file>: <what>: <sqlite message>".
  [[noreturn]] void Fail(const std::string& what) const;

  // The rowid of the last INSERT on this connection.
  int64_t LastInsertRowId() const;

  sqlite3* handle() const { return db_; }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
};

class SqliteStatement {
 public:
  SqliteStatement(const SqliteConnection& connection, const std::string& sql);
  ~SqliteStatement();
  SqliteStatement(const SqliteStatement&) = delete;
  SqliteStatement& operator=(const SqliteStatement&) = delete;

  // Parameters are 1-based, as in SQLite.
  void BindInt64(int index, int64_t value);
  // NaN is bound as NULL (as SQLite itself would store it).
  void BindDouble(int index, double value);
  void BindNull(int index);
  void BindText(int index, const std::string& value);
  // The bytes are copied (SQLITE_TRANSIENT).
  void BindBlob(int index, const void* data, size_t num_bytes);

  // True when a row is available, false when done; throws on error.
  bool Step();
  // Runs a statement that returns no rows.
  void Run();
  void Reset();

  // Columns are 0-based, as in SQLite.
  bool IsNull(int column) const;
  int64_t ColumnInt64(int column) const;
  double ColumnDouble(int column) const;
  std::string ColumnText(int column) const;
  // The blob's bytes (empty for NULL).
  std::string ColumnBlob(int column) const;

 private:
  const SqliteConnection& connection_;
  sqlite3_stmt* stmt_ = nullptr;
};

}  // namespace ento3d::internal
