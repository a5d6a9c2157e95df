#pragma once
// The shape index's SQLite store, internal to conformod::shape: a statement wrapper over the C API, the schema and
// the rows <-> IndexEntry mapping, and the connection (ShapeIndex::Impl) that shape_index.cpp (adding, listing)
// and nearest_neighbours.cpp (k-NN, classify, the distance matrix) share.

#include <sqlite3.h>

#include <cmath>
#include <cstring>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "conformod/errors.h"
#include "conformod/shape/shape_index.h"

#ifndef CONFORMOD_VERSION
#define CONFORMOD_VERSION "unknown"
#endif

namespace conformod {

namespace detail {

/// The library version stored with every row (a row of another version is recomputed).
inline const std::string kIndexVersion = CONFORMOD_VERSION;

/// The current time as ISO 8601 UTC, "2026-01-31T12:00:00Z".
std::string utcNow();

/// \throw InvalidInputError "<path>: shape index: <what>: <SQLite's message>".
[[noreturn]] void failSqlite(sqlite3* db, const std::string& path, const std::string& what);

/// One prepared statement; every failure throws InvalidInputError naming the index file.
class Statement {
 public:
  Statement(sqlite3* db, const std::string& dbPath, const std::string& sql) : db_(db), dbPath_(dbPath) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) failSqlite(db, dbPath, "preparing '" + sql + "'");
  }
  ~Statement() { sqlite3_finalize(stmt_); }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int i, const std::string& s) {
    check(sqlite3_bind_text(stmt_, i, s.data(), static_cast<int>(s.size()), SQLITE_TRANSIENT));
    return *this;
  }
  Statement& bind(int i, const char* s) { return bind(i, std::string(s)); }
  Statement& bind(int i, long long v) {
    check(sqlite3_bind_int64(stmt_, i, v));
    return *this;
  }
  Statement& bind(int i, int v) { return bind(i, static_cast<long long>(v)); }
  Statement& bind(int i, double v) {
    check(std::isfinite(v) ? sqlite3_bind_double(stmt_, i, v) : sqlite3_bind_null(stmt_, i));
    return *this;
  }
  Statement& bindNull(int i) {
    check(sqlite3_bind_null(stmt_, i));
    return *this;
  }
  Statement& bindDoubles(int i, const std::vector<double>& v) {
    // Raw IEEE-754 doubles in host byte order (little-endian on every supported platform): exact round trip.
    check(sqlite3_bind_blob(stmt_, i, v.data(), static_cast<int>(v.size() * sizeof(double)), SQLITE_TRANSIENT));
    return *this;
  }
  /// true: a row is available; false: done.
  bool step() {
    const int rc = sqlite3_step(stmt_);
    if (rc == SQLITE_ROW) return true;
    if (rc == SQLITE_DONE) return false;
    failSqlite(db_, dbPath_, "query");
  }
  void reset() {
    sqlite3_reset(stmt_);
    sqlite3_clear_bindings(stmt_);
  }
  bool isNull(int c) const { return sqlite3_column_type(stmt_, c) == SQLITE_NULL; }
  long long integer(int c) const { return sqlite3_column_int64(stmt_, c); }
  double real(int c, double ifNull = 0) const { return isNull(c) ? ifNull : sqlite3_column_double(stmt_, c); }
  std::string text(int c) const {
    const auto* p = sqlite3_column_text(stmt_, c);
    return p ? std::string(reinterpret_cast<const char*>(p), sqlite3_column_bytes(stmt_, c)) : std::string();
  }
  void doubles(int c, std::vector<double>& out) const {
    const void* p = sqlite3_column_blob(stmt_, c);
    const int n = sqlite3_column_bytes(stmt_, c);
    if (n % static_cast<int>(sizeof(double)) != 0) throw InvalidInputError(dbPath_ + ": shape index: corrupt vector");
    out.resize(n / sizeof(double));
    if (n > 0) std::memcpy(out.data(), p, n);
  }

 private:
  void check(int rc) {
    if (rc != SQLITE_OK) failSqlite(db_, dbPath_, "binding a value");
  }
  sqlite3* db_;
  std::string dbPath_;
  sqlite3_stmt* stmt_ = nullptr;
};

/// The columns of a row, in the order readEntry reads them.
inline constexpr const char* kColumns =
    "id, content_hash, file_bytes, path, request, label, status, error_kind, error_message, kind, loops, "
    "invariants, uncertainty, bounds_lo, bounds_hi, quality, labelling, vertices, faces, read_s, solve_s, total_s, "
    "version, added_at";

/// Inserts a row: every column but id, bound by bindEntry.
inline constexpr const char* kInsert =
    "INSERT INTO entries(content_hash, file_bytes, path, request, label, status, error_kind, error_message, kind, "
    "loops, invariants, uncertainty, bounds_lo, bounds_hi, quality, labelling, vertices, faces, read_s, solve_s, "
    "total_s, version, added_at) VALUES(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,?21,"
    "?22,?23)";

IndexEntry readEntry(const Statement& s);
/// Binds every column but id (parameters 1..23 in kColumns order without id).
void bindEntry(Statement& s, const IndexEntry& e);

/// WHERE clause and its bindings for a filter.
struct Where {
  std::string sql;
  std::vector<std::string> texts;  ///< bound in order as ?1, ?2, ...
};
Where whereOf(const EntryFilter& f);

}  // namespace detail

/// The index's connection; every use of `db` holds `lock`.
struct ShapeIndex::Impl {
  sqlite3* db = nullptr;
  std::string path;
  mutable std::mutex lock;  ///< serializes every use of `db`

  ~Impl() {
    if (db) sqlite3_close_v2(db);
  }
  /// Opens `path` (read-only, or read-write creating it), checks that it is a conformod shape index of the
  /// supported schema version, and creates the schema in an empty read-write database.
  void open(bool readOnly);
  void exec(const std::string& sql) const {
    char* err = nullptr;
    if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : sqlite3_errmsg(db);
      sqlite3_free(err);
      throw InvalidInputError(path + ": shape index: " + msg);
    }
  }
  /// Commits on success, rolls back when an exception leaves the scope.
  struct Transaction {
    const Impl& impl;
    bool done = false;
    explicit Transaction(const Impl& i) : impl(i) { impl.exec("BEGIN IMMEDIATE"); }
    void commit() {
      impl.exec("COMMIT");
      done = true;
    }
    ~Transaction() {
      if (!done) sqlite3_exec(impl.db, "ROLLBACK", nullptr, nullptr, nullptr);
    }
  };

  std::optional<IndexEntry> findLocked(const std::string& hash, const std::string& request) const {
    detail::Statement s(db, path, std::string("SELECT ") + detail::kColumns + " FROM entries WHERE content_hash=?1 AND request=?2");
    s.bind(1, hash).bind(2, request);
    if (!s.step()) return std::nullopt;
    return detail::readEntry(s);
  }
  std::optional<IndexEntry> byPathLocked(const std::string& p, const std::string& request) const {
    detail::Statement s(db, path, std::string("SELECT ") + detail::kColumns + " FROM entries WHERE path=?1 AND request=?2");
    s.bind(1, p).bind(2, request);
    if (!s.step()) return std::nullopt;
    return detail::readEntry(s);
  }
  /// The outcome for a file whose (hash, request) is already indexed as `existing`; applies a new label.
  IndexAddOutcome unchangedLocked(const std::string& given, const std::string& absolute, const IndexEntry& existing,
                                  const IndexAddOptions& options) const {
    IndexAddOutcome out;
    out.path = given;
    out.id = existing.id;
    if (options.label && *options.label != existing.label) {
      detail::Statement s(db, path, "UPDATE entries SET label=?1 WHERE id=?2");
      s.bind(1, *options.label).bind(2, existing.id);
      s.step();
      out.status = AddStatus::Relabelled;
    } else {
      out.status = AddStatus::Unchanged;
    }
    if (!existing.ok) out.message = "previously failed: " + existing.errorMessage;
    else if (existing.path != absolute) out.message = "same content as " + existing.path;
    return out;
  }
  long long insertLocked(const IndexEntry& e) const {
    detail::Statement s(db, path, detail::kInsert);
    detail::bindEntry(s, e);
    s.step();
    return sqlite3_last_insert_rowid(db);
  }
};

}  // namespace conformod
