// The shape index: describing files (hash, load, module, descriptor), adding them on worker threads, listing and
// counting rows. The SQLite store is index_database.*, the queries nearest_neighbours.cpp, the threads
// thread_pool.*.

#include "conformod/shape/shape_index.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <new>
#include <sstream>

#include "conformod/errors.h"
#include "conformod/mesh/corner_uv_lengths.h"
#include "conformod/mesh/load_mesh.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/shape/content_hash.h"
#include "../elapsed.h"
#include "index_database.h"
#include "thread_pool.h"

namespace conformod {
namespace fs = std::filesystem;

using detail::kIndexVersion;
using detail::Statement;

namespace {

using Clock = std::chrono::steady_clock;
using detail::secondsSince;
using detail::utcNow;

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

/// Whether an existing row can stand for a new computation: same library version, not a circle-domain row from
/// before the error estimate (whose uncertainty is unknown, shape_descriptor.h), and not a row from before the
/// sampling uncertainty (the smooth verdict needs it; rows computed without an error estimate have none to add).
bool isCurrent(const IndexEntry& e) {
  return e.version == kIndexVersion && !(e.ok && e.descriptor.uncertaintySource == "roundness") &&
         !(e.ok && e.descriptor.samplingUncertainty.empty() && e.descriptor.uncertaintySource != "none");
}

/// Fills everything describeFile computes after the hash; throws conformod errors.
void computeEntry(IndexEntry& e, const std::string& path, const std::optional<CornerIds>& corners,
                  double refineTolerance, int maxVertices, bool errorEstimate, WeldMode weld, MetricSource metric,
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
  if (metric == MetricSource::CornerUv)
    request.intrinsicLengths =
        std::make_shared<const Eigen::VectorXd>(objCornerUvLengths(path, loaded.mesh, *loaded.conn));
  const auto t1 = Clock::now();
  const ModuleReport report = computeModule(loaded.mesh, *loaded.conn, loaded.topology, request);
  e.descriptor = samplingUncertainty ? describeWithSampling(report, loaded.mesh, *loaded.conn) : describe(report);
  e.solveSeconds = secondsSince(t1);
  e.ok = true;
}

/// computeEntry that records a failure as an error row (message naming `given`) instead of throwing.
void computeOrRecordError(IndexEntry& e, const std::string& given, const std::optional<CornerIds>& corners,
                          double refineTolerance, int maxVertices, bool errorEstimate, WeldMode weld,
                          MetricSource metric) {
  try {
    computeEntry(e, given, corners, refineTolerance, maxVertices, errorEstimate, weld, metric);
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
                             double refineTolerance, int maxVertices, bool errorEstimate, WeldMode weld,
                             MetricSource metric) {
  const auto t0 = Clock::now();
  IndexEntry e;
  e.path = absolutePath(path);
  e.request = indexRequestKey(corners, refineTolerance, errorEstimate, weld, metric);
  e.version = kIndexVersion;
  if (hashInto(e, path))
    computeOrRecordError(e, path, corners, refineTolerance, maxVertices, errorEstimate, weld, metric);
  e.totalSeconds = secondsSince(t0);
  e.addedAt = utcNow();
  return e;
}

std::string indexRequestKey(const std::optional<CornerIds>& corners, double refineTolerance, bool errorEstimate,
                            WeldMode weld, MetricSource metric) {
  std::string key = "corners=" + cornerListToString(corners);
  if (!errorEstimate) key += ";no-estimate";
  if (weld == WeldMode::Exact) key += ";weld=exact";
  if (metric == MetricSource::CornerUv) key += ";lengths=uv";
  if (refineTolerance > 0) {
    std::ostringstream s;
    s.precision(17);
    s << refineTolerance;
    key += ";refine=" + s.str();
  }
  return key;
}

IndexEntry describeFile(const std::string& path, const std::optional<CornerIds>& corners, double refineTolerance,
                        int maxVertices, bool errorEstimate, WeldMode weld, bool samplingUncertainty,
                        MetricSource metric) {
  const auto t0 = Clock::now();
  IndexEntry e;
  e.path = absolutePath(path);
  e.request = indexRequestKey(corners, refineTolerance, errorEstimate, weld, metric);
  const ContentHash h = hashFile(path);
  e.contentHash = h.hex();
  e.fileBytes = static_cast<long long>(h.bytes);
  computeEntry(e, path, corners, refineTolerance, maxVertices, errorEstimate, weld, metric, samplingUncertainty);
  e.totalSeconds = secondsSince(t0);
  e.version = kIndexVersion;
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

ShapeIndex::ShapeIndex(const std::string& path, Mode mode) : impl_(std::make_unique<Impl>()), path_(path) {
  impl_->path = path;
  std::error_code ec;
  if (mode == Mode::ReadOnly && !fs::exists(path, ec))
    throw InvalidInputError(path + ": no shape index here (create one with 'conformod index add " + path + " MESH...')");
  if (fs::is_directory(path, ec)) throw InvalidInputError(path + ": is a directory, not a shape index");
  impl_->open(mode == Mode::ReadOnly);
}

ShapeIndex::~ShapeIndex() = default;

IndexTask ShapeIndex::prepare(const std::string& path, const IndexAddOptions& options) {
  IndexTask task;
  task.path = path;
  if (options.cornersFile)
    if (const auto* c = options.cornersFile->find(path)) task.corners = *c;
  IndexEntry& e = task.entry;
  e.path = absolutePath(path);
  e.request =
      indexRequestKey(task.corners, options.refineTolerance, options.errorEstimate, options.weld, options.metric);
  e.label = options.label.value_or("");
  e.version = kIndexVersion;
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
  if (e.version.empty()) e.version = kIndexVersion;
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
                                     double refineTolerance, bool* fromIndex, bool errorEstimate, WeldMode weld,
                                     MetricSource metric) const {
  const ContentHash h = hashFile(path);
  const std::string request = indexRequestKey(corners, refineTolerance, errorEstimate, weld, metric);
  if (auto e = find(h.hex(), request); e && e->ok && isCurrent(*e)) {
    if (fromIndex) *fromIndex = true;
    return *e;
  }
  if (fromIndex) *fromIndex = false;
  return describeFile(path, corners, refineTolerance, 3'000'000, errorEstimate, weld, true, metric);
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
                           options.weld, options.metric);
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
  detail::forEachInParallel(paths.size(), jobs, options.cancel, [&](std::size_t slot) {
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
  Statement ins(impl_->db, impl_->path, detail::kInsert);
  for (const IndexEntry& e : entries) {
    if (!e.contentHash.empty()) {
      del.bind(1, e.contentHash).bind(2, e.request);
      del.step();
      del.reset();
    }
    detail::bindEntry(ins, e);
    ins.step();
    ins.reset();
    ids.push_back(sqlite3_last_insert_rowid(impl_->db));
  }
  txn.commit();
  return ids;
}

std::vector<IndexEntry> ShapeIndex::entries(const EntryFilter& filter) const {
  const detail::Where w = detail::whereOf(filter);
  std::lock_guard<std::mutex> g(impl_->lock);
  Statement s(impl_->db, impl_->path, std::string("SELECT ") + detail::kColumns + " FROM entries" + w.sql + " ORDER BY id");
  for (std::size_t i = 0; i < w.texts.size(); ++i) s.bind(static_cast<int>(i + 1), w.texts[i]);
  std::vector<IndexEntry> out;
  while (s.step()) out.push_back(detail::readEntry(s));
  return out;
}

std::optional<IndexEntry> ShapeIndex::entry(long long id) const {
  std::lock_guard<std::mutex> g(impl_->lock);
  Statement s(impl_->db, impl_->path, std::string("SELECT ") + detail::kColumns + " FROM entries WHERE id=?1");
  s.bind(1, id);
  if (!s.step()) return std::nullopt;
  return detail::readEntry(s);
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
                "SELECT CASE kind WHEN 'period_matrix' THEN 'genus' || json_extract(labelling, '$.genus') ELSE kind END, "
                "loops, COUNT(*) FROM entries WHERE status='ok' GROUP BY 1, 2 ORDER BY 1, 2");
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

}  // namespace conformod
