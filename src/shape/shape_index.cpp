#include "conformod/shape/shape_index.h"

#include <sqlite3.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>
#include <exception>
#include <filesystem>
#include <functional>
#include <limits>
#include <mutex>
#include <new>
#include <queue>
#include <sstream>
#include <thread>

#include "conformod/errors.h"
#include "conformod/mesh/load_mesh.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/shape/content_hash.h"
#include "../elapsed.h"

#ifndef CONFORMOD_VERSION
#define CONFORMOD_VERSION "unknown"
#endif

namespace conformod {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
using detail::secondsSince;

constexpr const char* kFormat = "conformod-shape-index";
constexpr const char* kSchemaVersion = "1";
const std::string kVersion = CONFORMOD_VERSION;

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

std::string absolutePath(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(path, ec);
  return (ec ? fs::path(path) : p).lexically_normal().string();
}

std::string errorKindName(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::InvalidValue: return "usage";
    case ErrorKind::InvalidInput: return "invalid_input";
    case ErrorKind::Topology:
    case ErrorKind::InvalidRequest: return "topology";  // one kind in rows: the CLI's exit code 4
    case ErrorKind::Numerical: return "numerical";
  }
  return "internal";
}

// ---- minimal RAII over the SQLite C API --------------------------------------------------------------------

[[noreturn]] void fail(sqlite3* db, const std::string& path, const std::string& what) {
  throw InvalidInputError(path + ": shape index: " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
}

class Statement {
 public:
  Statement(sqlite3* db, const std::string& dbPath, const std::string& sql) : db_(db), dbPath_(dbPath) {
    if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) fail(db, dbPath, "preparing '" + sql + "'");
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
    fail(db_, dbPath_, "query");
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
    if (rc != SQLITE_OK) fail(db_, dbPath_, "binding a value");
  }
  sqlite3* db_;
  std::string dbPath_;
  sqlite3_stmt* stmt_ = nullptr;
};

constexpr const char* kColumns =
    "id, content_hash, file_bytes, path, request, label, status, error_kind, error_message, kind, loops, "
    "invariants, uncertainty, bounds_lo, bounds_hi, quality, labelling, vertices, faces, read_s, solve_s, total_s, "
    "version, added_at";

IndexEntry readEntry(const Statement& s) {
  IndexEntry e;
  e.id = s.integer(0);
  e.contentHash = s.text(1);
  e.fileBytes = s.integer(2);
  e.path = s.text(3);
  e.request = s.text(4);
  e.label = s.text(5);
  e.ok = s.text(6) == "ok";
  e.errorKind = s.text(7);
  e.errorMessage = s.text(8);
  if (e.ok) {
    ShapeDescriptor& d = e.descriptor;
    d.kind = moduleKindFromString(s.text(9));
    d.loopCount = static_cast<int>(s.integer(10));
    s.doubles(11, d.invariants);
    s.doubles(12, d.uncertainty);
    if (!s.isNull(13)) d.bounds = Interval{s.real(13), s.real(14)};
    d.quality = s.real(15, std::numeric_limits<double>::infinity());
    labellingFromJson(s.text(16), d);
  }
  e.vertices = s.integer(17);
  e.faces = s.integer(18);
  e.readSeconds = s.real(19);
  e.solveSeconds = s.real(20);
  e.totalSeconds = s.real(21);
  e.version = s.text(22);
  e.addedAt = s.text(23);
  return e;
}

/// Binds every column but id (parameters 1..23 in kColumns order without id).
void bindEntry(Statement& s, const IndexEntry& e) {
  if (e.contentHash.empty()) s.bindNull(1);
  else s.bind(1, e.contentHash);
  s.bind(2, e.fileBytes).bind(3, e.path).bind(4, e.request).bind(5, e.label).bind(6, e.ok ? "ok" : "error");
  if (e.ok) {
    s.bindNull(7).bindNull(8);
    const ShapeDescriptor& d = e.descriptor;
    s.bind(9, toString(d.kind)).bind(10, d.loopCount).bindDoubles(11, d.invariants).bindDoubles(12, d.uncertainty);
    if (d.bounds) s.bind(13, d.bounds->lo).bind(14, d.bounds->hi);
    else s.bindNull(13).bindNull(14);
    s.bind(15, d.quality).bind(16, labellingToJson(d));
  } else {
    s.bind(7, e.errorKind).bind(8, e.errorMessage);
    for (int i = 9; i <= 16; ++i) s.bindNull(i);
  }
  s.bind(17, e.vertices).bind(18, e.faces).bind(19, e.readSeconds).bind(20, e.solveSeconds).bind(21, e.totalSeconds);
  s.bind(22, e.version.empty() ? kVersion : e.version).bind(23, e.addedAt.empty() ? utcNow() : e.addedAt);
}

constexpr const char* kInsert =
    "INSERT INTO entries(content_hash, file_bytes, path, request, label, status, error_kind, error_message, kind, "
    "loops, invariants, uncertainty, bounds_lo, bounds_hi, quality, labelling, vertices, faces, read_s, solve_s, "
    "total_s, version, added_at) VALUES(?1,?2,?3,?4,?5,?6,?7,?8,?9,?10,?11,?12,?13,?14,?15,?16,?17,?18,?19,?20,?21,"
    "?22,?23)";

/// Whether an existing row can stand for a new computation: same library version, not a circle-domain row from
/// before the error estimate (whose uncertainty is unknown, shape_descriptor.h), and not a row from before the
/// sampling uncertainty (the smooth verdict needs it; rows computed without an error estimate have none to add).
bool isCurrent(const IndexEntry& e) {
  return e.version == kVersion && !(e.ok && e.descriptor.uncertaintySource == "roundness") &&
         !(e.ok && e.descriptor.samplingUncertainty.empty() && e.descriptor.uncertaintySource != "none");
}

/// Fills everything describeFile computes after the hash; throws conformod errors.
void computeEntry(IndexEntry& e, const std::string& path, const std::optional<CornerIds>& corners,
                  double refineTolerance, int maxVertices, bool errorEstimate, WeldMode weld,
                  bool samplingUncertainty = true) {
  const auto t0 = Clock::now();
  const LoadedMesh loaded = loadMesh(path, CleanOptions{weld});
  e.vertices = loaded.mesh.nInputVertices;
  e.faces = loaded.mesh.nInputFaces;
  e.readSeconds = secondsSince(t0);
  ModuleRequest request;
  request.corners = corners;
  request.refineTolerance = refineTolerance;
  request.maxVertices = maxVertices;
  request.errorEstimate = errorEstimate;
  const auto t1 = Clock::now();
  const ModuleReport report = computeModule(loaded.mesh, *loaded.conn, loaded.topology, request);
  e.descriptor = samplingUncertainty ? describeWithSampling(report, loaded.mesh, *loaded.conn) : describe(report);
  e.solveSeconds = secondsSince(t1);
  e.ok = true;
}

/// computeEntry that records a failure as an error row (message naming `given`) instead of throwing.
void computeOrRecordError(IndexEntry& e, const std::string& given, const std::optional<CornerIds>& corners,
                          double refineTolerance, int maxVertices, bool errorEstimate, WeldMode weld) {
  try {
    computeEntry(e, given, corners, refineTolerance, maxVertices, errorEstimate, weld);
  } catch (const Error& err) {
    e.ok = false;
    e.errorKind = errorKindName(err.kind());
    const std::string what = err.what();
    e.errorMessage = validUtf8(what.rfind(given, 0) == 0 ? what : given + ": " + what);
  } catch (const std::bad_alloc&) {
    e.ok = false;
    e.errorKind = "numerical";
    e.errorMessage = given + ": out of memory";
  } catch (const std::exception& err) {
    e.ok = false;
    e.errorKind = "internal";
    e.errorMessage = validUtf8(given + ": internal error: " + err.what());
  }
}

/// Hashes `given` into e; false (error kind and message set) if it cannot be read.
bool hashInto(IndexEntry& e, const std::string& given) {
  try {
    const ContentHash h = hashFile(given);
    e.contentHash = h.hex();
    e.fileBytes = static_cast<long long>(h.bytes);
    return true;
  } catch (const Error& err) {
    e.errorKind = errorKindName(err.kind());
    e.errorMessage = validUtf8(err.what());
    return false;
  }
}

}  // namespace

IndexEntry computeIndexEntry(const std::string& path, const std::optional<CornerIds>& corners,
                             double refineTolerance, int maxVertices, bool errorEstimate, WeldMode weld) {
  const auto t0 = Clock::now();
  IndexEntry e;
  e.path = absolutePath(path);
  e.request = indexRequestKey(corners, refineTolerance, errorEstimate, weld);
  e.version = kVersion;
  if (hashInto(e, path)) computeOrRecordError(e, path, corners, refineTolerance, maxVertices, errorEstimate, weld);
  e.totalSeconds = secondsSince(t0);
  e.addedAt = utcNow();
  return e;
}

std::string indexRequestKey(const std::optional<CornerIds>& corners, double refineTolerance, bool errorEstimate,
                            WeldMode weld) {
  std::string key = "corners=" + cornerListToString(corners);
  if (!errorEstimate) key += ";no-estimate";
  if (weld == WeldMode::Exact) key += ";weld=exact";
  if (refineTolerance > 0) {
    std::ostringstream s;
    s.precision(17);
    s << refineTolerance;
    key += ";refine=" + s.str();
  }
  return key;
}

IndexEntry describeFile(const std::string& path, const std::optional<CornerIds>& corners, double refineTolerance,
                        int maxVertices, bool errorEstimate, WeldMode weld, bool samplingUncertainty) {
  const auto t0 = Clock::now();
  IndexEntry e;
  e.path = absolutePath(path);
  e.request = indexRequestKey(corners, refineTolerance, errorEstimate, weld);
  const ContentHash h = hashFile(path);
  e.contentHash = h.hex();
  e.fileBytes = static_cast<long long>(h.bytes);
  computeEntry(e, path, corners, refineTolerance, maxVertices, errorEstimate, weld, samplingUncertainty);
  e.totalSeconds = secondsSince(t0);
  e.version = kVersion;
  e.addedAt = utcNow();
  return e;
}

std::string toString(AddStatus s) {
  switch (s) {
    case AddStatus::Added: return "added";
    case AddStatus::Updated: return "updated";
    case AddStatus::Unchanged: return "unchanged";
    case AddStatus::Relabelled: return "relabelled";
    case AddStatus::Failed: return "failed";
  }
  return "unknown";
}

// ---- ShapeIndex ---------------------------------------------------------------------------------------------

struct ShapeIndex::Impl {
  sqlite3* db = nullptr;
  std::string path;
  mutable std::mutex lock;  ///< serializes every use of `db`

  ~Impl() {
    if (db) sqlite3_close_v2(db);
  }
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
    Statement s(db, path, std::string("SELECT ") + kColumns + " FROM entries WHERE content_hash=?1 AND request=?2");
    s.bind(1, hash).bind(2, request);
    if (!s.step()) return std::nullopt;
    return readEntry(s);
  }
  std::optional<IndexEntry> byPathLocked(const std::string& p, const std::string& request) const {
    Statement s(db, path, std::string("SELECT ") + kColumns + " FROM entries WHERE path=?1 AND request=?2");
    s.bind(1, p).bind(2, request);
    if (!s.step()) return std::nullopt;
    return readEntry(s);
  }
  /// The outcome for a file whose (hash, request) is already indexed as `existing`; applies a new label.
  IndexAddOutcome unchangedLocked(const std::string& given, const std::string& absolute, const IndexEntry& existing,
                                  const IndexAddOptions& options) const {
    IndexAddOutcome out;
    out.path = given;
    out.id = existing.id;
    if (options.label && *options.label != existing.label) {
      Statement s(db, path, "UPDATE entries SET label=?1 WHERE id=?2");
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
    Statement s(db, path, kInsert);
    bindEntry(s, e);
    s.step();
    return sqlite3_last_insert_rowid(db);
  }
};

namespace {

/// `path` as an SQLite URI file name (file:...), its reserved characters percent-encoded.
std::string sqliteUri(const std::string& path, const char* query) {
  std::string uri = "file:";
  for (unsigned char c : fs::absolute(path).string()) {
    if (c == '%' || c == '?' || c == '#' || c < 0x21 || c >= 0x7f) {
      static const char* digits = "0123456789ABCDEF";
      uri += {'%', digits[c >> 4], digits[c & 15]};
    } else {
      uri += static_cast<char>(c);
    }
  }
  return uri + "?" + query;
}

/// A read-only connection that never writes, also where nothing can be written: `mode=ro`, and when SQLite cannot
/// create the WAL index beside the file (a read-only folder or file system) and no write-ahead log is pending,
/// `immutable=1` (read without locks or a WAL index; the file is not changing, as nothing can write there).
sqlite3* openReadOnly(const std::string& path) {
  for (const char* query : {"mode=ro", "mode=ro&immutable=1"}) {
    sqlite3* db = nullptr;
    if (sqlite3_open_v2(sqliteUri(path, query).c_str(), &db, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI | SQLITE_OPEN_NOMUTEX,
                        nullptr) != SQLITE_OK) {
      const std::string message = db ? sqlite3_errmsg(db) : "out of memory";
      sqlite3_close(db);
      throw InvalidInputError(path + ": shape index: cannot open: " + message);
    }
    const int rc = sqlite3_exec(db, "SELECT count(*) FROM sqlite_master", nullptr, nullptr, nullptr);
    const int primary = rc & 0xff;
    std::error_code ec;
    const bool walPending = fs::file_size(path + "-wal", ec) > 0 && !ec;
    if (rc == SQLITE_OK || std::string(query) != "mode=ro" || walPending ||
        (primary != SQLITE_CANTOPEN && primary != SQLITE_READONLY))
      return db;  // errors other than "cannot make the WAL index" surface at the first query, as before
    sqlite3_close(db);
  }
  return nullptr;
}

}  // namespace

ShapeIndex::ShapeIndex(const std::string& path, Mode mode) : impl_(std::make_unique<Impl>()), path_(path) {
  impl_->path = path;
  std::error_code ec;
  if (mode == Mode::ReadOnly && !fs::exists(path, ec))
    throw InvalidInputError(path + ": no shape index here (create one with 'conformod index add " + path + " MESH...')");
  if (fs::is_directory(path, ec)) throw InvalidInputError(path + ": is a directory, not a shape index");
  if (mode == Mode::ReadOnly) {
    impl_->db = openReadOnly(path);
  } else if (sqlite3_open_v2(path.c_str(), &impl_->db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                             nullptr) != SQLITE_OK) {
    fail(impl_->db, path, "cannot open");
  }
  sqlite3_busy_timeout(impl_->db, 10000);
  sqlite3_extended_result_codes(impl_->db, 1);
  try {
    // Is this ours? Reading sqlite_master also detects a non-database file ("file is not a database").
    bool hasMeta = false, hasOtherTables = false;
    {
      Statement s(impl_->db, path, "SELECT name FROM sqlite_master WHERE type='table'");
      while (s.step()) {
        const std::string name = s.text(0);
        if (name == "meta") hasMeta = true;
        else if (name != "entries") hasOtherTables = true;
      }
    }
    if (hasMeta) {
      Statement s(impl_->db, path, "SELECT value FROM meta WHERE key='format'");
      if (!s.step() || s.text(0) != kFormat)
        throw InvalidInputError(path + ": an SQLite database, but not a conformod shape index");
    } else if (hasOtherTables) {
      throw InvalidInputError(path + ": an SQLite database, but not a conformod shape index");
    }
    if (mode == Mode::ReadOnly) {
      if (!hasMeta) throw InvalidInputError(path + ": not a conformod shape index (empty database)");
      return;
    }
    impl_->exec("PRAGMA journal_mode=WAL");
    impl_->exec("PRAGMA synchronous=FULL");
    if (!hasMeta) {
      impl_->exec(
          "BEGIN IMMEDIATE;"
          "CREATE TABLE IF NOT EXISTS meta(key TEXT PRIMARY KEY, value TEXT NOT NULL);"
          "INSERT OR IGNORE INTO meta VALUES('format','" + std::string(kFormat) + "'),('schema_version','" +
          kSchemaVersion + "'),('hash','fnv1a64 of the file bytes');"
          "CREATE TABLE IF NOT EXISTS entries("
          " id INTEGER PRIMARY KEY, content_hash TEXT, file_bytes INTEGER NOT NULL DEFAULT 0,"
          " path TEXT NOT NULL, request TEXT NOT NULL, label TEXT NOT NULL DEFAULT '',"
          " status TEXT NOT NULL CHECK(status IN ('ok','error')), error_kind TEXT, error_message TEXT,"
          " kind TEXT, loops INTEGER, invariants BLOB, uncertainty BLOB, bounds_lo REAL, bounds_hi REAL,"
          " quality REAL, labelling TEXT, vertices INTEGER, faces INTEGER, read_s REAL, solve_s REAL,"
          " total_s REAL, version TEXT NOT NULL, added_at TEXT NOT NULL);"
          "CREATE UNIQUE INDEX IF NOT EXISTS entries_key ON entries(content_hash, request);"
          "CREATE INDEX IF NOT EXISTS entries_path ON entries(path, request);"
          "CREATE INDEX IF NOT EXISTS entries_class ON entries(status, kind, loops);"
          "COMMIT;");
    }
    Statement s(impl_->db, path, "SELECT value FROM meta WHERE key='schema_version'");
    if (!s.step() || s.text(0) != kSchemaVersion)
      throw InvalidInputError(path + ": shape index schema version " + s.text(0) + " is not supported (expected " +
                              kSchemaVersion + ")");
  } catch (...) {
    throw;
  }
}

ShapeIndex::~ShapeIndex() = default;

IndexTask ShapeIndex::prepare(const std::string& path, const IndexAddOptions& options) {
  IndexTask task;
  task.path = path;
  if (options.cornersFile)
    if (const auto* c = options.cornersFile->find(path)) task.corners = *c;
  IndexEntry& e = task.entry;
  e.path = absolutePath(path);
  e.request = indexRequestKey(task.corners, options.refineTolerance, options.errorEstimate, options.weld);
  e.label = options.label.value_or("");
  e.version = kVersion;
  task.readable = hashInto(e, path);
  if (task.readable) {
    std::lock_guard<std::mutex> g(impl_->lock);
    if (auto existing = impl_->findLocked(e.contentHash, e.request); existing && isCurrent(*existing))
      task.done = impl_->unchangedLocked(path, e.path, *existing, options);
  }
  return task;
}

IndexAddOutcome ShapeIndex::commit(const IndexTask& task, IndexEntry e, const IndexAddOptions& options) {
  if (e.ok) validateDescriptor(e.descriptor);
  e.id = -1;
  e.path = task.entry.path;
  e.request = task.entry.request;
  e.label = task.entry.label;
  if (e.version.empty()) e.version = kVersion;
  if (e.addedAt.empty()) e.addedAt = utcNow();
  const bool hashed = !e.contentHash.empty();
  IndexAddOutcome out;
  out.path = task.path;
  std::lock_guard<std::mutex> g(impl_->lock);
  Impl::Transaction txn(*impl_);
  // The same content may have been indexed meanwhile (duplicate files in one batch).
  std::optional<IndexEntry> raced;
  if (hashed) raced = impl_->findLocked(e.contentHash, e.request);
  if (raced && isCurrent(*raced)) {
    out = impl_->unchangedLocked(task.path, e.path, *raced, options);
  } else {
    std::optional<IndexEntry> previous = impl_->byPathLocked(e.path, e.request);
    if (!previous && raced) previous = raced;
    if (!options.label && previous) e.label = previous->label;
    {
      Statement del(impl_->db, impl_->path, "DELETE FROM entries WHERE path=?1 AND request=?2");
      del.bind(1, e.path).bind(2, e.request);
      del.step();
    }
    if (hashed) {
      Statement del(impl_->db, impl_->path, "DELETE FROM entries WHERE content_hash=?1 AND request=?2");
      del.bind(1, e.contentHash).bind(2, e.request);
      del.step();
    }
    out.id = impl_->insertLocked(e);
    out.status = !e.ok ? AddStatus::Failed : previous ? AddStatus::Updated : AddStatus::Added;
    if (!e.ok) out.message = e.errorMessage;
  }
  txn.commit();
  return out;
}

IndexEntry ShapeIndex::describeQuery(const std::string& path, const std::optional<CornerIds>& corners,
                                     double refineTolerance, bool* fromIndex, bool errorEstimate, WeldMode weld) const {
  const ContentHash h = hashFile(path);
  if (auto e = find(h.hex(), indexRequestKey(corners, refineTolerance, errorEstimate, weld)); e && e->ok && isCurrent(*e)) {
    if (fromIndex) *fromIndex = true;
    return *e;
  }
  if (fromIndex) *fromIndex = false;
  return describeFile(path, corners, refineTolerance, 3'000'000, errorEstimate, weld);
}

namespace {
/// One file of add(): prepare, compute here unless already indexed (an unreadable file commits its error row),
/// commit.
IndexAddOutcome indexFile(ShapeIndex& index, const std::string& path, const IndexAddOptions& options) {
  const auto t0 = Clock::now();
  const IndexTask task = index.prepare(path, options);
  IndexAddOutcome out;
  if (task.done) {
    out = *task.done;
  } else {
    IndexEntry e = task.entry;
    if (task.readable)
      computeOrRecordError(e, path, task.corners, options.refineTolerance, options.maxVertices, options.errorEstimate,
                           options.weld);
    e.totalSeconds = secondsSince(t0);
    out = index.commit(task, std::move(e), options);
  }
  out.seconds = secondsSince(t0);
  return out;
}

/// The order in which `jobs` workers take the files: with several, the largest first (longest-processing-time-first
/// scheduling: a big scan picked up last would leave the other workers idle); one worker keeps the input order.
std::vector<std::size_t> processingOrder(const std::vector<std::string>& paths, int jobs) {
  std::vector<std::size_t> order(paths.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  if (jobs <= 1) return order;
  std::vector<std::uintmax_t> bytes(paths.size(), 0);
  for (std::size_t i = 0; i < paths.size(); ++i) {
    std::error_code ec;
    const auto n = fs::file_size(paths[i], ec);
    bytes[i] = ec ? 0 : n;
  }
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return bytes[a] > bytes[b]; });
  return order;
}

/// Calls work(0), work(1), ... work(count - 1) on `jobs` threads (the calling one if jobs <= 1), each index once,
/// until all are done or `cancel` is set (no new index starts). The first exception stops the others from starting
/// new work and is rethrown here once every thread has finished.
void forEachInParallel(std::size_t count, int jobs, const std::atomic<bool>* cancel,
                       const std::function<void(std::size_t)>& work) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex errorLock;
  std::exception_ptr firstError;
  auto worker = [&] {
    for (;;) {
      if (stop.load() || (cancel && cancel->load())) return;
      const std::size_t slot = next.fetch_add(1);
      if (slot >= count) return;
      try {
        work(slot);
      } catch (...) {
        std::lock_guard<std::mutex> g(errorLock);
        if (!firstError) firstError = std::current_exception();
        stop = true;
        return;
      }
    }
  };
  if (jobs <= 1) {
    worker();
  } else {
    std::vector<std::thread> threads;
    for (int j = 0; j < jobs; ++j) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
  }
  if (firstError) std::rethrow_exception(firstError);
}

/// The summary of a batch: outcomes in input order and their counts; files never started make it `cancelled`.
IndexAddSummary summarize(std::vector<std::optional<IndexAddOutcome>>& outcomes) {
  IndexAddSummary summary;
  for (auto& o : outcomes) {
    if (!o) {
      summary.cancelled = true;
      continue;
    }
    switch (o->status) {
      case AddStatus::Added: ++summary.added; break;
      case AddStatus::Updated: ++summary.updated; break;
      case AddStatus::Unchanged: ++summary.unchanged; break;
      case AddStatus::Relabelled: ++summary.relabelled; break;
      case AddStatus::Failed: ++summary.failed; break;
    }
    summary.outcomes.push_back(std::move(*o));
  }
  return summary;
}
}  // namespace

IndexAddSummary ShapeIndex::add(const std::vector<std::string>& paths, const IndexAddOptions& options) {
  if (options.jobs < 1) throw invalidValue({"jobs", std::to_string(options.jobs)}, "must be at least 1");
  const auto t0 = Clock::now();
  const int jobs = static_cast<int>(std::min<std::size_t>(options.jobs, std::max<std::size_t>(paths.size(), 1)));
  const std::vector<std::size_t> order = processingOrder(paths, jobs);
  std::vector<std::optional<IndexAddOutcome>> outcomes(paths.size());
  std::mutex progressLock;
  std::size_t done = 0;
  forEachInParallel(paths.size(), jobs, options.cancel, [&](std::size_t slot) {
    const std::size_t i = order[slot];
    IndexAddOutcome out = indexFile(*this, paths[i], options);
    std::lock_guard<std::mutex> g(progressLock);
    outcomes[i] = std::move(out);
    ++done;
    if (options.progress) options.progress(IndexProgress{done, paths.size(), &*outcomes[i]});
  });
  IndexAddSummary summary = summarize(outcomes);
  summary.seconds = secondsSince(t0);
  return summary;
}

std::vector<long long> ShapeIndex::put(const std::vector<IndexEntry>& entries) {
  for (const IndexEntry& e : entries)
    if (e.ok) validateDescriptor(e.descriptor);
  std::lock_guard<std::mutex> g(impl_->lock);
  Impl::Transaction txn(*impl_);
  std::vector<long long> ids;
  Statement del(impl_->db, impl_->path, "DELETE FROM entries WHERE content_hash=?1 AND request=?2");
  Statement ins(impl_->db, impl_->path, kInsert);
  for (const IndexEntry& e : entries) {
    if (!e.contentHash.empty()) {
      del.bind(1, e.contentHash).bind(2, e.request);
      del.step();
      del.reset();
    }
    bindEntry(ins, e);
    ins.step();
    ins.reset();
    ids.push_back(sqlite3_last_insert_rowid(impl_->db));
  }
  txn.commit();
  return ids;
}

namespace {
/// WHERE clause and its bindings for a filter.
struct Where {
  std::string sql;
  std::vector<std::string> texts;  ///< bound in order as ?1, ?2, ...
};
Where whereOf(const EntryFilter& f) {
  Where w;
  std::vector<std::string> parts;
  if (f.okOnly || f.kind || f.loops) parts.push_back("status='ok'");
  if (f.kind) {
    w.texts.push_back(toString(*f.kind));
    parts.push_back("kind=?" + std::to_string(w.texts.size()));
  }
  if (f.loops) parts.push_back("loops=" + std::to_string(*f.loops));
  if (f.label) {
    w.texts.push_back(*f.label);
    parts.push_back("label=?" + std::to_string(w.texts.size()));
  }
  if (!f.ids.empty()) {
    std::string in = "id IN (";
    for (std::size_t i = 0; i < f.ids.size(); ++i) in += (i ? "," : "") + std::to_string(f.ids[i]);
    parts.push_back(in + ")");
  }
  for (std::size_t i = 0; i < parts.size(); ++i) w.sql += (i ? " AND " : " WHERE ") + parts[i];
  return w;
}
}  // namespace

std::vector<IndexEntry> ShapeIndex::entries(const EntryFilter& filter) const {
  const Where w = whereOf(filter);
  std::lock_guard<std::mutex> g(impl_->lock);
  Statement s(impl_->db, impl_->path, std::string("SELECT ") + kColumns + " FROM entries" + w.sql + " ORDER BY id");
  for (std::size_t i = 0; i < w.texts.size(); ++i) s.bind(static_cast<int>(i + 1), w.texts[i]);
  std::vector<IndexEntry> out;
  while (s.step()) out.push_back(readEntry(s));
  return out;
}

std::optional<IndexEntry> ShapeIndex::entry(long long id) const {
  std::lock_guard<std::mutex> g(impl_->lock);
  Statement s(impl_->db, impl_->path, std::string("SELECT ") + kColumns + " FROM entries WHERE id=?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return readEntry(s);
}

std::optional<IndexEntry> ShapeIndex::find(const std::string& contentHash, const std::string& request) const {
  std::lock_guard<std::mutex> g(impl_->lock);
  return impl_->findLocked(contentHash, request);
}

long long ShapeIndex::size() const {
  std::lock_guard<std::mutex> g(impl_->lock);
  Statement s(impl_->db, impl_->path, "SELECT COUNT(*) FROM entries");
  s.step();
  return s.integer(0);
}

namespace {
struct Candidate {
  double distance;
  long long id;
  bool operator<(const Candidate& o) const { return distance != o.distance ? distance < o.distance : id < o.id; }
};

std::vector<Candidate> nearestCandidates(sqlite3* db, const std::string& dbPath, const ShapeDescriptor& query, std::size_t k,
                                         DistanceMetric metric, const std::string& excludeHash,
                                         const EntryFilter& filter, bool labelledOnly) {
  EntryFilter f = filter;
  f.kind = query.kind;
  f.loops = query.loopCount;
  Where w = whereOf(f);
  if (labelledOnly) w.sql += " AND label<>''";
  Statement s(db, dbPath, "SELECT id, content_hash, invariants, labelling FROM entries" + w.sql);
  for (std::size_t i = 0; i < w.texts.size(); ++i) s.bind(static_cast<int>(i + 1), w.texts[i]);
  // Max-heap of the k best so far: only the numeric columns are decoded for the scan.
  std::priority_queue<Candidate> best;
  ShapeDescriptor scratch;
  scratch.kind = query.kind;
  scratch.loopCount = query.loopCount;
  metric = resolvedMetric(metric, query);
  std::optional<MatchedDistance> matched;  // the query's orbit, built once
  if (metric == DistanceMetric::Matched) matched.emplace(query);
  auto distanceTo = [&](const ShapeDescriptor& d) {
    if (!matched) return shapeDistanceUnchecked(query, d, metric);
    // Entries no closer than the k-th best so far are pruned (+inf): they cannot enter the heap.
    return (*matched)(d, best.size() < k ? std::numeric_limits<double>::infinity() : std::nextafter(best.top().distance, INFINITY));
  };
  while (s.step()) {
    if (!excludeHash.empty() && s.text(1) == excludeHash) continue;
    s.doubles(2, scratch.invariants);
    if (scratch.invariants.size() != query.invariants.size()) continue;
    if (metric == DistanceMetric::Hyperbolic) {
      labellingFromJson(s.text(3), scratch);  // the lengths live in the labelling
      if (scratch.sortedHyperbolicLengths().empty()) continue;  // entries from before the hyperbolic lengths
    }
    const Candidate c{distanceTo(scratch), s.integer(0)};
    if (best.size() < k) best.push(c);
    else if (c < best.top()) {
      best.pop();
      best.push(c);
    }
  }
  std::vector<Candidate> out;
  while (!best.empty()) {
    out.push_back(best.top());
    best.pop();
  }
  std::reverse(out.begin(), out.end());
  return out;
}
}  // namespace

std::vector<Neighbour> ShapeIndex::nearest(const ShapeDescriptor& query, int k, const ComparisonOptions& options,
                                           const std::string& excludeHash, const EntryFilter& filter) const {
  if (k < 1) throw invalidValue({"k", std::to_string(k)}, "must be at least 1");
  validateDescriptor(query);
  std::vector<Candidate> found;
  {
    std::lock_guard<std::mutex> g(impl_->lock);
    found = nearestCandidates(impl_->db, impl_->path, query, static_cast<std::size_t>(k), options.metric, excludeHash, filter,
                              false);
  }
  std::vector<Neighbour> out;
  for (const Candidate& c : found) {
    auto e = entry(c.id);
    if (!e) continue;
    Neighbour n{std::move(*e), c.distance, {}};
    n.comparison = compareShapes(query, n.entry.descriptor, options);
    out.push_back(std::move(n));
  }
  return out;
}

Classification ShapeIndex::classify(const ShapeDescriptor& query, int k, const ComparisonOptions& options,
                                    const std::string& excludeHash) const {
  if (k < 1) throw invalidValue({"k", std::to_string(k)}, "must be at least 1");
  validateDescriptor(query);
  std::vector<Candidate> found;
  {
    std::lock_guard<std::mutex> g(impl_->lock);
    found = nearestCandidates(impl_->db, impl_->path, query, static_cast<std::size_t>(k), options.metric, excludeHash, {}, true);
  }
  if (found.empty())
    throw InvalidRequestError("the index has no labelled " + query.classKey() +
                              " entries to classify against (add entries with a label first)");
  Classification out;
  std::map<std::string, double> distanceSum;
  for (const Candidate& c : found) {
    auto e = entry(c.id);
    if (!e) continue;
    ++out.tally[e->label];
    distanceSum[e->label] += c.distance;
    Neighbour n{std::move(*e), c.distance, {}};
    n.comparison = compareShapes(query, n.entry.descriptor, options);
    out.neighbours.push_back(std::move(n));
  }
  for (const auto& [label, votes] : out.tally) {
    if (votes > out.votes || (votes == out.votes && distanceSum[label] < distanceSum[out.label])) {
      out.label = label;
      out.votes = votes;
    }
  }
  return out;
}

IndexStats ShapeIndex::stats() const {
  IndexStats st;
  std::lock_guard<std::mutex> g(impl_->lock);
  {
    Statement s(impl_->db, impl_->path,
                "SELECT COUNT(*), SUM(status='ok'), SUM(status='error'), SUM(label<>''), TOTAL(total_s) FROM entries");
    s.step();
    st.entries = s.integer(0);
    st.ok = s.integer(1);
    st.errors = s.integer(2);
    st.labelled = s.integer(3);
    st.computeSeconds = s.real(4);
  }
  {
    Statement s(impl_->db, impl_->path,
                "SELECT kind, loops, COUNT(*) FROM entries WHERE status='ok' GROUP BY kind, loops ORDER BY kind, loops");
    while (s.step()) st.byClass[s.text(0) + "/" + std::to_string(s.integer(1))] = s.integer(2);
  }
  {
    Statement s(impl_->db, impl_->path, "SELECT label, COUNT(*) FROM entries WHERE label<>'' GROUP BY label");
    while (s.step()) st.byLabel[s.text(0)] = s.integer(1);
  }
  {
    Statement s(impl_->db, impl_->path,
                "SELECT error_kind, COUNT(*) FROM entries WHERE status='error' GROUP BY error_kind");
    while (s.step()) st.byErrorKind[s.text(0)] = s.integer(1);
  }
  {
    Statement s(impl_->db, impl_->path, "SELECT version, COUNT(*) FROM entries GROUP BY version");
    while (s.step()) st.byVersion[s.text(0)] = s.integer(1);
  }
  return st;
}

DistanceMatrix ShapeIndex::matrix(const EntryFilter& filter, DistanceMetric metric) const {
  EntryFilter f = filter;
  f.okOnly = true;
  DistanceMatrix m;
  m.entries = entries(f);
  const std::size_t n = m.entries.size();
  m.distances.assign(n * n, std::numeric_limits<double>::quiet_NaN());
  for (std::size_t i = 0; i < n; ++i) {
    const ShapeDescriptor& a = m.entries[i].descriptor;
    std::optional<MatchedDistance> matched;  // a's orbit, built once for its row
    if (resolvedMetric(metric, a) == DistanceMetric::Matched) matched.emplace(a);
    for (std::size_t j = i; j < n; ++j) {
      const ShapeDescriptor& b = m.entries[j].descriptor;
      if (a.kind != b.kind || a.loopCount != b.loopCount) continue;
      m.distances[i * n + j] = m.distances[j * n + i] =
          i == j ? 0.0 : matched ? (*matched)(b) : shapeDistanceUnchecked(a, b, metric);
    }
  }
  return m;
}

}  // namespace conformod
