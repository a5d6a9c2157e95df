#include "index_database.h"

#include <ctime>
#include <filesystem>
#include <limits>

namespace conformod {
namespace fs = std::filesystem;

namespace detail {

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

void failSqlite(sqlite3* db, const std::string& path, const std::string& what) {
  throw InvalidInputError(path + ": shape index: " + what + ": " + (db ? sqlite3_errmsg(db) : "out of memory"));
}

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
  s.bind(22, e.version.empty() ? kIndexVersion : e.version).bind(23, e.addedAt.empty() ? utcNow() : e.addedAt);
}

Where whereOf(const EntryFilter& f) {
  Where w;
  std::vector<std::string> parts;
  if (f.okOnly || f.kind || f.loops || f.genus) parts.push_back("status='ok'");
  if (f.kind) {
    w.texts.push_back(toString(*f.kind));
    parts.push_back("kind=?" + std::to_string(w.texts.size()));
  }
  if (f.loops) parts.push_back("loops=" + std::to_string(*f.loops));
  if (f.genus) parts.push_back("json_extract(labelling, '$.genus')=" + std::to_string(*f.genus));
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

}  // namespace detail

namespace {

constexpr const char* kFormat = "conformod-shape-index";
constexpr const char* kSchemaVersion = "1";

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
      return db;  // errors other than "cannot make the WAL index" surface at the first query
    sqlite3_close(db);
  }
  return nullptr;
}

}  // namespace

void ShapeIndex::Impl::open(bool readOnly) {
  if (readOnly) {
    db = openReadOnly(path);
  } else if (sqlite3_open_v2(path.c_str(), &db, SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX,
                             nullptr) != SQLITE_OK) {
    detail::failSqlite(db, path, "cannot open");
  }
  sqlite3_busy_timeout(db, 10000);
  sqlite3_extended_result_codes(db, 1);
  // Is this ours? Reading sqlite_master also detects a non-database file ("file is not a database").
  bool hasMeta = false, hasOtherTables = false;
  {
    detail::Statement s(db, path, "SELECT name FROM sqlite_master WHERE type='table'");
    while (s.step()) {
      const std::string name = s.text(0);
      if (name == "meta") hasMeta = true;
      else if (name != "entries") hasOtherTables = true;
    }
  }
  if (hasMeta) {
    detail::Statement s(db, path, "SELECT value FROM meta WHERE key='format'");
    if (!s.step() || s.text(0) != kFormat)
      throw InvalidInputError(path + ": an SQLite database, but not a conformod shape index");
  } else if (hasOtherTables) {
    throw InvalidInputError(path + ": an SQLite database, but not a conformod shape index");
  }
  if (readOnly) {
    if (!hasMeta) throw InvalidInputError(path + ": not a conformod shape index (empty database)");
    return;
  }
  exec("PRAGMA journal_mode=WAL");
  exec("PRAGMA synchronous=FULL");
  if (!hasMeta) {
    exec(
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
  detail::Statement s(db, path, "SELECT value FROM meta WHERE key='schema_version'");
  if (!s.step() || s.text(0) != kSchemaVersion)
    throw InvalidInputError(path + ": shape index schema version " + s.text(0) + " is not supported (expected " +
                            kSchemaVersion + ")");
}

}  // namespace conformod
