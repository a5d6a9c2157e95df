#pragma once
/// \file shape_index.h
/// A persistent index of shape descriptors in one SQLite file (WAL journal, synchronous=FULL), for folders of
/// thousands of scans: batch indexing in parallel, nearest neighbours, k-NN classification, distance matrices.
///
/// Keys and updates. An entry is keyed by (content hash, request): the 64-bit FNV-1a hash of the file's bytes
/// (content_hash.h) and the request text ("corners=auto" or "corners=p1,p2,p3,p4", plus ";no-estimate" without
/// the circle-domain error estimate, ";refine=TOL" and ";weld=exact" with WeldMode::Exact).
///  - Re-adding a file whose (hash, request) is already indexed by this library version is a no-op (Unchanged);
///    with a new label it only updates the label (Relabelled). A copy of an indexed file at another path is
///    Unchanged too (one entry per content; its stored path is the first one seen).
///  - A file whose content changed replaces the entry of the same path and request (Updated).
///  - An entry written by another library version is recomputed (Updated), and so is a circle-domain entry
///    written before the error estimate existed (uncertaintySource "roundness", shape_descriptor.h).
///  - A file that cannot be indexed becomes an error row (status "error", kind and message) and the batch goes
///    on. Its (hash, request) is remembered, so an unchanged bad file is not retried; unreadable files (no hash)
///    are retried on every add.
/// Durability. Every file is written in its own transaction after its descriptor is computed: killing the
/// process (Ctrl-C, SIGKILL, a crash) loses at most the files in flight, never a committed row, and re-running
/// the same command resumes (committed files are Unchanged).
/// Threads. add() runs `jobs` worker threads (computations are independent; database access is serialized on
/// the index's own lock). With jobs > 1 the largest files start first (longest-processing-time-first), so a big
/// scan does not finish alone at the end; results and outcomes do not depend on the order. Other methods may be called from any thread. Several processes may read one index
/// while one process writes (WAL); concurrent writers wait up to 10 s for the lock.

#include <atomic>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "conformod/mesh/triangle_mesh.h"
#include "conformod/shape/corners_file.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_distance.h"

namespace conformod {

/// One row of the index.
struct IndexEntry {
  long long id = -1;
  std::string contentHash;      ///< 16 hex digits; empty when the file could not be read
  long long fileBytes = 0;
  std::string path;             ///< absolute, lexically normalized path at the time of indexing
  std::string request;          ///< "corners=auto" / "corners=p1,p2,p3,p4" [+ ";refine=TOL"]
  std::string label;            ///< user label (empty: none)
  bool ok = false;              ///< false: error row (errorKind, errorMessage set; descriptor empty)
  std::string errorKind;        ///< "invalid_input", "topology", "numerical", "usage" or "internal"
  std::string errorMessage;
  ShapeDescriptor descriptor;   ///< valid when ok
  long long vertices = 0;       ///< input vertices / faces of the file (0 if unreadable)
  long long faces = 0;
  double readSeconds = 0;       ///< read + clean
  double solveSeconds = 0;
  double totalSeconds = 0;      ///< hash + read + solve
  std::string version;          ///< conformod version that computed the row
  std::string addedAt;          ///< UTC, ISO 8601
};

/// Where a file's metric comes from: its vertex positions, or the OBJ's per-corner texture coordinates (a cone
/// metric given exactly: ModuleRequest::intrinsicLengths from objCornerUvLengths, mesh/corner_uv_lengths.h).
enum class MetricSource { Embedding, CornerUv };

/// The request text for a corner choice, refinement tolerance and error-estimate choice (see the file comment).
std::string indexRequestKey(const std::optional<CornerIds>& corners, double refineTolerance, bool errorEstimate = true,
                            WeldMode weld = WeldMode::None, MetricSource metric = MetricSource::Embedding);

/// Hashes, loads and computes one file. \throw conformod::Error subclasses like computeModule / loadTriangleMesh.
/// errorEstimate: circle domains, ModuleRequest::errorEstimate (false: +inf uncertainties, faster).
/// weld: how the file is cleaned (CleanOptions::weld). samplingUncertainty: the descriptor's sampling uncertainty
/// (describeWithSampling; verdicts about the smooth surface need it; false: not computed, faster).
IndexEntry describeFile(const std::string& path, const std::optional<CornerIds>& corners = std::nullopt,
                        double refineTolerance = 0, int maxVertices = 3'000'000, bool errorEstimate = true,
                        WeldMode weld = WeldMode::None, bool samplingUncertainty = true,
                        MetricSource metric = MetricSource::Embedding);

/// Computes one file's entry exactly as ShapeIndex::add() does (hash, read, module, descriptor, timings), without
/// touching any index, and never throws for a bad file: a file that cannot be read or computed comes back as an
/// error row (ok = false, errorKind, errorMessage naming `path`; no content hash if it could not be read).
/// Thread-safe. This is what a remote worker runs (conformod.dask); ShapeIndex::commit() stores the result.
IndexEntry computeIndexEntry(const std::string& path, const std::optional<CornerIds>& corners = std::nullopt,
                             double refineTolerance = 0, int maxVertices = 3'000'000, bool errorEstimate = true,
                             WeldMode weld = WeldMode::None, MetricSource metric = MetricSource::Embedding);

enum class AddStatus { Added, Updated, Unchanged, Relabelled, Failed };
/// "added", "updated", "unchanged", "relabelled", "failed".
std::string toString(AddStatus s);

struct IndexAddOutcome {
  std::string path;             ///< as given
  AddStatus status = AddStatus::Failed;
  long long id = -1;            ///< entry id (also for Failed: the error row), -1 if not written
  std::string message;          ///< error message, or a note ("same content as ...")
  double seconds = 0;
};

struct IndexProgress {
  std::size_t done = 0;         ///< files finished so far (including this one)
  std::size_t total = 0;
  const IndexAddOutcome* last = nullptr;  ///< the file just finished
};

struct IndexAddOptions {
  int jobs = 1;                              ///< worker threads (>= 1)
  std::optional<std::string> label;          ///< label stored with every file of the batch; nullopt: keep / none
  const CornersFile* cornersFile = nullptr;  ///< per-file corners (not owned); files without a line: automatic
  double refineTolerance = 0;                ///< as ModuleRequest::refineTolerance
  int maxVertices = 3'000'000;
  bool errorEstimate = true;                 ///< as ModuleRequest::errorEstimate
  WeldMode weld = WeldMode::None;            ///< how each file is cleaned (CleanOptions::weld; part of the request)
  MetricSource metric = MetricSource::Embedding;  ///< the metric of every file (part of the request)
  /// Called after each file, from the worker thread that finished it, one call at a time.
  std::function<void(const IndexProgress&)> progress;
  /// When set (e.g. by a SIGINT handler), no new file is started; files in flight are finished and committed.
  const std::atomic<bool>* cancel = nullptr;
};

/// One file of a batch as the writer sees it before computing (ShapeIndex::prepare()).
struct IndexTask {
  std::string path;                   ///< as given
  std::optional<CornerIds> corners;   ///< from the corners file; nullopt: automatic
  /// The row to be: absolute path (what a remote worker should open), request, label, and the content hash
  /// and size when the writer could read the file (otherwise errorKind / errorMessage say why).
  IndexEntry entry;
  bool readable = false;              ///< the writer could hash the file
  /// Set when nothing needs computing: (hash, request) is already indexed by this version (the label, if one
  /// was given, has been applied), or the file is unreadable and the caller computes locally.
  std::optional<IndexAddOutcome> done;
};

struct IndexAddSummary {
  std::vector<IndexAddOutcome> outcomes;   ///< in input order; files never started (cancel) are absent
  int added = 0, updated = 0, unchanged = 0, relabelled = 0, failed = 0;
  bool cancelled = false;
  double seconds = 0;
};

/// Which entries an operation looks at. Empty fields match everything.
struct EntryFilter {
  std::optional<ModuleKind> kind;
  std::optional<int> loops;
  std::optional<int> genus;  ///< period matrices: the surface's genus (class "genus<g>/<loops>")
  std::optional<std::string> label;
  std::vector<long long> ids;
  bool okOnly = false;
};

struct Neighbour {
  IndexEntry entry;
  double distance = 0;
  ShapeComparison comparison;   ///< query vs this entry
};

struct Classification {
  std::string label;                    ///< the majority label among the k nearest labelled entries
  int votes = 0;                        ///< neighbours with that label
  std::map<std::string, int> tally;     ///< votes per label
  std::vector<Neighbour> neighbours;    ///< the k nearest labelled entries, nearest first
};

struct IndexStats {
  long long entries = 0, ok = 0, errors = 0, labelled = 0;
  std::map<std::string, long long> byClass;      ///< classKey() → ok entries
  std::map<std::string, long long> byLabel;      ///< label → entries
  std::map<std::string, long long> byErrorKind;
  std::map<std::string, long long> byVersion;
  double computeSeconds = 0;                     ///< sum of totalSeconds
};

struct DistanceMatrix {
  std::vector<IndexEntry> entries;   ///< rows/columns, ok entries in id order
  std::vector<double> distances;     ///< row-major n×n; NaN where the two entries are of different classes
  double at(std::size_t i, std::size_t j) const { return distances[i * entries.size() + j]; }
};

class ShapeIndex {
 public:
  enum class Mode { CreateOrOpen, ReadOnly };
  /// Opens (creating if needed) the index at `path`.
  /// \throw InvalidInputError if the file is not a conformod shape index, cannot be created, or (ReadOnly)
  /// does not exist.
  explicit ShapeIndex(const std::string& path, Mode mode = Mode::CreateOrOpen);
  ~ShapeIndex();
  ShapeIndex(const ShapeIndex&) = delete;
  ShapeIndex& operator=(const ShapeIndex&) = delete;

  /// Indexes files (see the file comment). Never throws for a bad file; throws only for database failures
  /// (InvalidInputError) and bad options (InvalidRequestError, InvalidValue).
  IndexAddSummary add(const std::vector<std::string>& paths, const IndexAddOptions& options = {});

  /// The two halves of add() for one file, for callers that compute elsewhere (a Dask cluster): prepare() hashes
  /// the file and returns `done` set when it is already indexed (Unchanged / Relabelled, committed); otherwise
  /// compute the entry with computeIndexEntry(task.entry.path, task.corners, ...) anywhere and pass it to
  /// commit(), which writes it in one transaction with exactly add()'s rules (path, request and label come from
  /// the task; a copy of content indexed meanwhile is Unchanged; the entry of the same path is replaced).
  /// An unreadable file (task.readable false) is not `done`: a worker may be able to read it; add() commits
  /// task.entry as the error row. 	hrow InvalidInputError for database failures, InvalidRequestError if an
  /// ok entry's descriptor is invalid.
  IndexTask prepare(const std::string& path, const IndexAddOptions& options = {});
  IndexAddOutcome commit(const IndexTask& task, IndexEntry computed, const IndexAddOptions& options = {});

  /// The descriptor entry of a query file: the indexed row when this content and request are already in the index
  /// (`*fromIndex` true), else computed with describeFile(). 	hrow like describeFile.
  IndexEntry describeQuery(const std::string& path, const std::optional<CornerIds>& corners, double refineTolerance,
                           bool* fromIndex = nullptr, bool errorEstimate = true, WeldMode weld = WeldMode::None,
                           MetricSource metric = MetricSource::Embedding) const;

  /// Inserts entries as given (id ignored; ok entries must hold a valid descriptor), in one transaction, replacing
  /// rows with the same (hash, request). For synthetic descriptors, imports, tests and benchmarks.
  /// Returns the new ids.
  std::vector<long long> put(const std::vector<IndexEntry>& entries);

  std::vector<IndexEntry> entries(const EntryFilter& filter = {}) const;
  std::optional<IndexEntry> entry(long long id) const;
  /// The entry for a (content hash, request) pair, if indexed.
  std::optional<IndexEntry> find(const std::string& contentHash, const std::string& request) const;
  long long size() const;

  /// The k nearest ok entries of the same class and loop count, nearest first (ties: smaller id).
  /// `excludeHash`: leave out entries with this content hash (e.g. the query file itself).
  std::vector<Neighbour> nearest(const ShapeDescriptor& query, int k, const ComparisonOptions& options = {},
                                 const std::string& excludeHash = "", const EntryFilter& filter = {}) const;

  /// k-NN vote among labelled entries of the query's class (ties: smaller summed distance, then label order).
  /// \throw InvalidRequestError if there is no labelled entry of that class.
  Classification classify(const ShapeDescriptor& query, int k, const ComparisonOptions& options = {},
                          const std::string& excludeHash = "") const;

  IndexStats stats() const;

  /// Pairwise distances among the ok entries matching `filter`.
  DistanceMatrix matrix(const EntryFilter& filter, DistanceMetric metric = DistanceMetric::Auto) const;

  const std::string& path() const { return path_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::string path_;
};

}  // namespace conformod
