// conformod index ...: a persistent SQLite shape index over many meshes (add / query / classify / list / stats /
// export / matrix). All storage and search is in the library (shape_index.h); this file parses, prints and
// turns Ctrl-C into a clean stop (files in flight are committed, the rest are left for the next run).

#include <malloc.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <thread>

#include "cli_common.h"
#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/shape/content_hash.h"
#include "shape_commands.h"

namespace conformod::cli {
namespace {

std::atomic<bool> gInterrupted{false};
std::atomic<bool> gTerminated{false};
extern "C" void onInterrupt(int signal) {
  gInterrupted.store(true);
  if (signal == SIGTERM) gTerminated.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C stops at once (committed rows are safe either way)
  std::signal(SIGTERM, SIG_DFL);
}

/// SIGTERM asks `index add` to stop now, not after the files in flight (Ctrl-C waits for them): when the
/// workers have not returned kTerminateGrace after it, this thread ends the process with the count of committed
/// files. Committed rows are safe: a transaction in flight is rolled back by SQLite when the index is next opened.
class TerminateWatch {
 public:
  static constexpr auto kTerminateGrace = std::chrono::milliseconds(300);
  TerminateWatch(const std::atomic<std::size_t>& committed, std::size_t total)
      : thread_([this, &committed, total] {
          while (!done_.load()) {
            if (gTerminated.load()) {
              std::this_thread::sleep_for(kTerminateGrace);
              if (done_.load()) return;
              std::cerr << "\nconformod: error: terminated: " << committed.load() << " of " << total
                        << " files indexed and committed; run the same command again to resume" << std::endl;
              std::_Exit(130);
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
          }
        }) {}
  ~TerminateWatch() {
    done_ = true;
    thread_.join();
  }

 private:
  std::atomic<bool> done_{false};
  std::thread thread_;
};

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string number(double x) {
  if (!std::isfinite(x)) return "";
  std::ostringstream s;
  s << std::setprecision(17) << x;
  return s.str();
}

std::string joinNumbers(const std::vector<double>& v, const char* sep = " ") {
  std::string out;
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? sep : "") + number(v[i]);
  return out;
}

std::string shortNumbers(const std::vector<double>& v) {
  std::ostringstream s;
  s << std::setprecision(7);
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? "," : "") << v[i];
  return s.str();
}

void writeOutput(const std::string& path, const std::string& text) {
  if (path == "-") std::cout << text;
  else writeFileAtomically(path, text);
}

/// --class "quadrilateral", "annulus", "circle_domain", "circle_domain/4", "torus" or "genus2/0" (period matrices).
void applyClassFilter(const std::string& text, EntryFilter& f) {
  if (text.empty()) return;
  const auto slash = text.find('/');
  try {
    const std::string head = text.substr(0, slash);
    if (head.rfind("genus", 0) == 0 && head.size() > 5) {
      std::size_t used = 0;
      f.genus = std::stoi(head.substr(5), &used);
      if (used != head.size() - 5) throw std::invalid_argument(head);
      f.kind = ModuleKind::PeriodMatrix;
    } else {
      f.kind = moduleKindFromString(head);
    }
    if (slash != std::string::npos) f.loops = std::stoi(text.substr(slash + 1));
  } catch (const std::exception&) {
    throw UsageError("--class takes quadrilateral, annulus, circle_domain[/N], torus or genusG/N, not '" + text + "'");
  }
}

std::vector<long long> parseIds(const std::string& text) {
  std::vector<long long> ids;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      std::size_t used = 0;
      ids.push_back(std::stoll(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError("--ids: '" + item + "' is not an entry id");
    }
  }
  return ids;
}

/// --lengths-from uv, as `compare --lengths-from uv` (stored in the entry's request: lengths=uv).
void addLengthsFromOption(CLI::App& cmd, std::string& lengthsFrom, const std::string& whose) {
  cmd.add_option("--lengths-from", lengthsFrom,
                 "uv: " + whose + " metric from the OBJ's per-corner texture coordinates, as `module --lengths-from "
                 "uv` (closed surfaces of genus >= 1; exact, so nothing is sampled)")
      ->check(CLI::IsMember({"uv"}));
}

// ---- add ------------------------------------------------------------------------------------------------------

struct AddArgs {
  std::string db;
  std::vector<std::string> meshes;
  std::string cornersFile;
  std::string label;
  bool hasLabel = false;
  int jobs = 1;
  double refineTo = 0;
  int maxVertices = 3'000'000;
  bool noErrorEstimate = false;
  bool json = false;
  std::string weld = "none";
  std::string lengthsFrom;  ///< --lengths-from: "" (the embedding) or "uv"
  std::string scheduler;   ///< Dask scheduler address: compute on the cluster (distributed_add.cpp)
  bool shipBytes = false;
  int inFlight = 0;
  double connectTimeout = 10;
};

/// `--scheduler`: the same batch through conformod.dask, flags passed on.
[[noreturn]] void runDistributedAdd(const AddArgs& args, bool jobsGiven) {
  if (jobsGiven) throw UsageError("--jobs is for local threads; with --scheduler the cluster's workers compute");
  std::vector<std::string> a = {args.db};
  a.insert(a.end(), args.meshes.begin(), args.meshes.end());
  a.insert(a.end(), {"--scheduler", args.scheduler, "--refine-to", number(args.refineTo), "--max-vertices",
                     std::to_string(args.maxVertices)});
  if (args.hasLabel) a.insert(a.end(), {"--label", args.label});
  if (!args.cornersFile.empty()) a.insert(a.end(), {"--corners-file", args.cornersFile});
  if (args.inFlight > 0) a.insert(a.end(), {"--in-flight", std::to_string(args.inFlight)});
  if (args.shipBytes) a.push_back("--ship-bytes");
  if (args.noErrorEstimate) a.push_back("--no-error-estimate");
  a.insert(a.end(), {"--connect-timeout", number(args.connectTimeout)});
  if (args.json) a.push_back("--json");
  execDistributedAdd(a);
}

/// glibc's malloc hands freed memory back to the kernel: above the mmap threshold at once, and the worker threads'
/// arenas trim their heaps, so with --jobs N every file faulted its solver's matrices in again (page faults are the
/// dearest first touch on small VMs, docs/performance.md). `index add` computes one file after another, so it keeps
/// freed memory for the next file: measured on 20K-vertex files (bench/dask_throughput.py, one run), --jobs 2 cost
/// 0.49 CPU s per file with glibc's defaults and 0.36 with these thresholds, which are the Dask workers' too
/// (python/conformod/dask.py, _tune_worker_malloc). A user's MALLOC_TRIM_THRESHOLD_ / MALLOC_MMAP_THRESHOLD_ wins.
void keepFreedMemoryForTheNextFile() {
  if (std::getenv("MALLOC_TRIM_THRESHOLD_") || std::getenv("MALLOC_MMAP_THRESHOLD_")) return;
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // glibc's largest dynamic threshold on 64-bit
}

/// --lengths-from: "uv" is the OBJ's per-corner texture coordinates, "" the embedding.
MetricSource metricSource(const std::string& lengthsFrom) {
  return lengthsFrom == "uv" ? MetricSource::CornerUv : MetricSource::Embedding;
}

/// --lengths-from uv takes what `compare --lengths-from uv` takes: no corners, no refinement.
void refuseUvMetricWith(const std::string& lengthsFrom, double refineTo, const std::string& cornersFlag) {
  if (lengthsFrom.empty()) return;
  if (refineTo > 0 || !cornersFlag.empty())
    throw UsageError("--lengths-from uv applies to closed surfaces: it takes no " +
                     (cornersFlag.empty() ? std::string("--refine-to") : cornersFlag));
}

void runAdd(AddArgs& args, CLI::Option* labelOption, CLI::Option* jobsOption) {
  args.hasLabel = labelOption->count() > 0;
  if (args.refineTo < 0) throw UsageError("--refine-to must be positive");
  const WeldMode weld = weldModeFromString(args.weld);
  refuseUvMetricWith(args.lengthsFrom, args.refineTo, !args.cornersFile.empty() ? "--corners-file" : "");
  if (!args.scheduler.empty()) {
    if (!args.lengthsFrom.empty())
      throw UsageError("--lengths-from uv is not available with --scheduler (the Dask workers read the embedding); "
                       "index without --scheduler");
    if (weld != WeldMode::None)  // conformod.dask's workers clean with the default
      throw InvalidRequestError("--weld exact is not available with --scheduler (the Dask workers read files without "
                                "welding); index without --scheduler, or without --weld");
    if (!args.cornersFile.empty()) CornersFile::read(args.cornersFile);  // a bad corners file: exit 3 here
    runDistributedAdd(args, jobsOption->count() > 0);
  }
  if (args.inFlight > 0 || args.shipBytes) throw UsageError("--in-flight and --ship-bytes need --scheduler");
  CornersFile corners;
  if (!args.cornersFile.empty()) corners = CornersFile::read(args.cornersFile);
  keepFreedMemoryForTheNextFile();
  const bool tty = isatty(STDERR_FILENO);
  IndexAddSummary summary;
  {  // the index is closed before a possible exit(130) below
    ShapeIndex index(args.db);
    IndexAddOptions options;
    options.jobs = args.jobs;
    if (args.hasLabel) options.label = args.label;
    options.cornersFile = args.cornersFile.empty() ? nullptr : &corners;
    options.refineTolerance = args.refineTo;
    options.maxVertices = args.maxVertices;
    options.errorEstimate = !args.noErrorEstimate;
    options.weld = weld;
    options.metric = metricSource(args.lengthsFrom);
    options.cancel = &gInterrupted;
    std::atomic<std::size_t> committed{0};
    options.progress = [&](const IndexProgress& p) {
      committed = p.done;
      if (p.last->status == AddStatus::Failed)
        std::cerr << (tty ? "\r\033[K" : "") << "conformod: warning: " << p.last->message
                  << " (recorded as an error row)\n";
      if (tty)
        std::cerr << "\r\033[K[" << p.done << "/" << p.total << "] " << toString(p.last->status) << "  " << p.last->path
                  << std::flush;
    };
    gInterrupted = false;
    std::signal(SIGINT, onInterrupt);
    std::signal(SIGTERM, onInterrupt);
    try {
      const TerminateWatch watch(committed, args.meshes.size());
      summary = index.add(args.meshes, options);
    } catch (const Error& e) {  // e.g. a full disk: say how far it got
      throw Error(e.kind(), std::string(e.what()) + " (" + std::to_string(committed.load()) + " of " +
                                std::to_string(args.meshes.size()) + " files committed before)");
    }
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
  }
  if (tty) std::cerr << "\r\033[K" << std::flush;

  if (args.json) {
    nlohmann::json j = io::toJson(summary);
    j["jobs"] = args.jobs;
    printJson(j);
  } else {
    std::cout << std::setprecision(3) << "indexed " << summary.outcomes.size() << " of " << args.meshes.size()
              << " files in " << summary.seconds << " s (jobs " << args.jobs << "): " << summary.added << " added, "
              << summary.updated << " updated, " << summary.unchanged << " unchanged, " << summary.relabelled
              << " relabelled, " << summary.failed << " failed\n";
  }
  if (summary.cancelled) {
    std::cerr << "conformod: error: interrupted: " << summary.outcomes.size() << " of " << args.meshes.size()
              << " files indexed and committed; run the same command again to resume" << std::endl;
    std::exit(130);
  }
}

// ---- query / classify ----------------------------------------------------------------------------------------

struct QueryArgs {
  std::string db, mesh, corners, metric = "auto";
  int k = 5;
  double tolerance = 0.05;
  double refineTo = 0;
  bool noErrorEstimate = false;
  bool json = false;
  bool includeSelf = false;
  std::string weld = "none";
  std::string lengthsFrom;  ///< --lengths-from: "" (the embedding) or "uv"
  std::string of = "smooth";
};

/// The query's entry: reused from the index when this content and request are already there.
IndexEntry queryEntry(const ShapeIndex& index, const QueryArgs& args, bool* fromIndex) {
  refuseUvMetricWith(args.lengthsFrom, args.refineTo, args.corners.empty() ? "" : "--corners");
  const auto corners = args.corners.empty() ? std::nullopt : parseCornerList(args.corners, "corners");
  return index.describeQuery(args.mesh, corners, args.refineTo, fromIndex, !args.noErrorEstimate,
                             weldModeFromString(args.weld), metricSource(args.lengthsFrom));
}

void printNeighbours(const std::vector<Neighbour>& ns) {
  std::cout << std::left << std::setw(5) << "rank" << std::setw(14) << "distance" << std::setw(11) << "equivalent"
            << std::setw(7) << "id" << std::setw(14) << "label" << std::setw(28) << "invariants"
            << "path\n";
  int rank = 1;
  for (const auto& n : ns) {
    std::ostringstream d;
    d << std::setprecision(6) << n.distance;
    std::cout << std::left << std::setw(5) << rank++ << std::setw(14) << d.str() << std::setw(11)
              << toString(n.comparison.equivalent) << std::setw(7) << n.entry.id << std::setw(14)
              << (n.entry.label.empty() ? "-" : n.entry.label) << std::setw(27)
              << shortNumbers(n.entry.descriptor.invariants) << " " << n.entry.path << "\n";
  }
}

ComparisonOptions comparisonOptions(const QueryArgs& args) {
  ComparisonOptions o;
  o.metric = distanceMetricFromString(args.metric);
  o.tolerance = args.tolerance;
  o.of = verdictOfFromString(args.of);
  return o;
}

void runQuery(const QueryArgs& args) {
  ShapeIndex index(args.db, ShapeIndex::Mode::ReadOnly);
  bool fromIndex = false;
  const IndexEntry q = queryEntry(index, args, &fromIndex);
  const ComparisonOptions options = comparisonOptions(args);
  const auto t0 = Clock::now();
  const auto ns = index.nearest(q.descriptor, args.k, options);
  const double seconds = secondsSince(t0);
  if (args.json) {
    nlohmann::json list = nlohmann::json::array();
    int rank = 1;
    for (const auto& n : ns) list.push_back(neighbourJson(n, rank++));
    printJson({{"query", {{"path", args.mesh}, {"content_hash", q.contentHash}, {"in_index", fromIndex},
                          {"descriptor", descriptorJson(q.descriptor)}}},
               {"metric", toString(resolvedMetric(options.metric, q.descriptor))},
               {"of", toString(options.of)},
               {"k", args.k},
               {"neighbours", list},
               {"search_s", seconds}});
    return;
  }
  std::cout << "query: " << args.mesh << "  " << q.descriptor.classKey() << "  invariants "
            << shortNumbers(q.descriptor.invariants) << (fromIndex ? "  (descriptor from the index)" : "")
            << "  verdicts " << verdictSubject(options.of) << "\n";
  if (ns.empty()) std::cout << "no indexed entries of class " << q.descriptor.classKey() << "\n";
  else printNeighbours(ns);
}

void runClassify(const QueryArgs& args) {
  ShapeIndex index(args.db, ShapeIndex::Mode::ReadOnly);
  bool fromIndex = false;
  const IndexEntry q = queryEntry(index, args, &fromIndex);
  const ComparisonOptions options = comparisonOptions(args);
  const Classification c = index.classify(q.descriptor, args.k, options, args.includeSelf ? "" : q.contentHash);
  if (args.json) {
    nlohmann::json list = nlohmann::json::array();
    int rank = 1;
    for (const auto& n : c.neighbours) list.push_back(neighbourJson(n, rank++));
    printJson({{"query", {{"path", args.mesh}, {"content_hash", q.contentHash}, {"descriptor", descriptorJson(q.descriptor)}}},
               {"label", c.label},
               {"votes", c.votes},
               {"k", args.k},
               {"tally", c.tally},
               {"metric", toString(resolvedMetric(options.metric, q.descriptor))},
               {"of", toString(options.of)},
               {"neighbours", list}});
    return;
  }
  std::cout << "label: " << c.label << "  (" << c.votes << " of " << c.neighbours.size()
            << " nearest labelled neighbours; verdicts " << verdictSubject(options.of) << ")\n";
  printNeighbours(c.neighbours);
}

// ---- list / stats / export / matrix ----------------------------------------------------------------------------

struct ListArgs {
  std::string db, label, cls, csv, ids, metric = "auto";
  bool json = false;
};

EntryFilter filterOf(const ListArgs& args) {
  EntryFilter f;
  if (!args.label.empty()) f.label = args.label;
  applyClassFilter(args.cls, f);
  if (!args.ids.empty()) f.ids = parseIds(args.ids);
  return f;
}

void runList(const ListArgs& args) {
  ShapeIndex index(args.db, ShapeIndex::Mode::ReadOnly);
  const auto es = index.entries(filterOf(args));
  if (args.json) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& e : es) list.push_back(entryJson(e));
    printJson({{"entries", list}});
    return;
  }
  for (const auto& e : es) {
    std::cout << std::left << std::setw(6) << e.id << std::setw(7) << (e.ok ? "ok" : "error") << std::setw(18)
              << (e.ok ? e.descriptor.classKey() : e.errorKind) << std::setw(14) << (e.label.empty() ? "-" : e.label)
              << std::setw(27) << (e.ok ? shortNumbers(e.descriptor.invariants) : std::string("-")) << " " << e.path;
    if (e.request != "corners=auto") std::cout << "  [" << e.request << "]";
    if (!e.ok) std::cout << "  (" << e.errorMessage << ")";
    std::cout << "\n";
  }
}

void runStats(const ListArgs& args) {
  ShapeIndex index(args.db, ShapeIndex::Mode::ReadOnly);
  const IndexStats s = index.stats();
  if (args.json) {
    printJson(io::toJson(s));
    return;
  }
  std::cout << std::setprecision(4) << args.db << ": " << s.entries << " entries (" << s.ok << " ok, " << s.errors
            << " errors, " << s.labelled << " labelled), " << s.computeSeconds << " s of computation\n";
  for (const auto& [k, v] : s.byClass) std::cout << "  class " << k << ": " << v << "\n";
  for (const auto& [k, v] : s.byLabel) std::cout << "  label " << k << ": " << v << "\n";
  for (const auto& [k, v] : s.byErrorKind) std::cout << "  error " << k << ": " << v << "\n";
  for (const auto& [k, v] : s.byVersion) std::cout << "  version " << k << ": " << v << "\n";
}

void runExport(const ListArgs& args) {
  ShapeIndex index(args.db, ShapeIndex::Mode::ReadOnly);
  std::ostringstream out;
  out << "id,path,content_hash,bytes,request,label,status,error_kind,error_message,class,loops,module,bounds_lo,"
         "bounds_hi,invariants,uncertainty,quality,labelling,vertices,faces,read_s,solve_s,total_s,version,added_at\n";
  for (const auto& e : index.entries(filterOf(args))) {
    const ShapeDescriptor& d = e.descriptor;
    out << e.id << "," << csvField(e.path) << "," << e.contentHash << "," << e.fileBytes << "," << csvField(e.request)
        << "," << csvField(e.label) << "," << (e.ok ? "ok" : "error") << "," << e.errorKind << ","
        << csvField(e.errorMessage) << ",";
    if (e.ok)
      out << toString(d.kind) << "," << d.loopCount << "," << number(d.invariants[0]) << ","
          << (d.bounds ? number(d.bounds->lo) : "") << "," << (d.bounds ? number(d.bounds->hi) : "") << ","
          << joinNumbers(d.invariants) << "," << joinNumbers(d.uncertainty) << "," << number(d.quality) << ","
          << csvField(labellingToJson(d)) << ",";
    else
      out << ",,,,,,,,,";
    out << e.vertices << "," << e.faces << "," << number(e.readSeconds) << "," << number(e.solveSeconds) << ","
        << number(e.totalSeconds) << "," << csvField(e.version) << "," << e.addedAt << "\n";
  }
  writeOutput(args.csv, out.str());
}

void runMatrix(const ListArgs& args) {
  ShapeIndex index(args.db, ShapeIndex::Mode::ReadOnly);
  const DistanceMatrix m = index.matrix(filterOf(args), distanceMetricFromString(args.metric));
  std::ostringstream out;
  out << "id,label,path";
  for (const auto& e : m.entries) out << "," << e.id;
  out << "\n";
  bool mixed = false;
  for (std::size_t i = 0; i < m.entries.size(); ++i) {
    out << m.entries[i].id << "," << csvField(m.entries[i].label) << "," << csvField(m.entries[i].path);
    for (std::size_t j = 0; j < m.entries.size(); ++j) {
      const double d = m.at(i, j);
      mixed |= std::isnan(d);
      out << "," << number(d);
    }
    out << "\n";
  }
  writeOutput(args.csv, out.str());
  if (mixed)
    std::cerr << "conformod: warning: the selection mixes shape classes; distances between different classes are "
                 "left empty (select one with --class)\n";
}

}  // namespace

void registerIndexCommand(CLI::App& app) {
  auto* index = app.add_subcommand("index", "Shape index (SQLite): add meshes, nearest neighbours, classification");
  index->require_subcommand(1);

  {
    auto* cmd = index->add_subcommand("add", "Compute and store descriptors (parallel, resumable, keyed by content)");
    auto args = std::make_shared<AddArgs>();
    cmd->add_option("DB", args->db, "index file (created if missing)")->required();
    cmd->add_option("MESH", args->meshes, "mesh files")->required();
    cmd->add_option("--corners-file", args->cornersFile,
                    "per-file quadrilateral corners: lines 'PATH-OR-BASENAME<TAB>p1,p2,p3,p4' (or 'auto'), # comments");
    auto* label = cmd->add_option("--label", args->label, "label stored with every file of this batch");
    auto* jobs = cmd->add_option("--jobs,-j", args->jobs, "worker threads (default 1)")->check(CLI::PositiveNumber);
    cmd->add_option("--refine-to", args->refineTo, "refine every bracket to this relative width");
    cmd->add_option("--max-vertices", args->maxVertices, "vertex limit for --refine-to")->check(CLI::PositiveNumber);
    cmd->add_flag("--no-error-estimate", args->noErrorEstimate, kNoErrorEstimateHelp);
    cmd->add_flag("--json", args->json, "print the per-file outcomes as JSON");
    addWeldOption(*cmd, args->weld);
    addLengthsFromOption(*cmd, args->lengthsFrom, "every file's");
    cmd->add_option("--scheduler", args->scheduler,
                    "compute on a Dask cluster (tcp://HOST:PORT); this process stays the only writer (runs "
                    "python3 -m conformod.dask; exit 6 if the scheduler cannot be reached)");
    cmd->add_flag("--ship-bytes", args->shipBytes, "with --scheduler: send file bytes to the workers (no shared storage)");
    cmd->add_option("--in-flight", args->inFlight, "with --scheduler: most tasks submitted at once (default 4 per worker thread)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--connect-timeout", args->connectTimeout, "with --scheduler: seconds to reach it (default 10)")
        ->check(CLI::PositiveNumber);
    cmd->callback([args, label, jobs] { runAdd(*args, label, jobs); });
  }
  auto addQueryOptions = [](CLI::App* cmd, const std::shared_ptr<QueryArgs>& args) {
    cmd->add_option("DB", args->db, "index file")->required();
    cmd->add_option("MESH", args->mesh, "query mesh file")->required();
    cmd->add_option("-k", args->k, "neighbours (default 5)")->check(CLI::PositiveNumber);
    addCornersOption(*cmd, "--corners", args->corners, "quadrilateral corners of the query (P1,P2,P3,P4 or 'auto')");
    cmd->add_option("--metric", args->metric, kMetricHelp)->check(CLI::IsMember(kMetricNames));
    cmd->add_option("--tolerance", args->tolerance, "equivalence tolerance (default 0.05)");
    addVerdictOfOption(*cmd, args->of);
    cmd->add_option("--refine-to", args->refineTo, "refine the query's bracket first");
    cmd->add_flag("--no-error-estimate", args->noErrorEstimate, kNoErrorEstimateHelp);
    cmd->add_flag("--json", args->json, "print one JSON object on stdout");
    addWeldOption(*cmd, args->weld);
    addLengthsFromOption(*cmd, args->lengthsFrom, "the query's");
  };
  {
    auto* cmd = index->add_subcommand("query", "Nearest neighbours of a mesh by descriptor distance");
    auto args = std::make_shared<QueryArgs>();
    addQueryOptions(cmd, args);
    cmd->callback([args] { runQuery(*args); });
  }
  {
    auto* cmd = index->add_subcommand("classify", "k-NN label vote among labelled entries of the same class");
    auto args = std::make_shared<QueryArgs>();
    addQueryOptions(cmd, args);
    cmd->add_flag("--include-self", args->includeSelf,
                  "let entries with the query's own content vote (left out by default)");
    cmd->callback([args] { runClassify(*args); });
  }
  auto addFilterOptions = [](CLI::App* cmd, const std::shared_ptr<ListArgs>& args) {
    cmd->add_option("DB", args->db, "index file")->required();
    cmd->add_option("--label", args->label, "only entries with this label");
    cmd->add_option("--class", args->cls, "only quadrilateral, annulus, circle_domain[/N], torus or genusG/N");
    cmd->add_option("--ids", args->ids, "only these entry ids (comma-separated)");
  };
  {
    auto* cmd = index->add_subcommand("list", "List entries");
    auto args = std::make_shared<ListArgs>();
    addFilterOptions(cmd, args);
    cmd->add_flag("--json", args->json, "print JSON");
    cmd->callback([args] { runList(*args); });
  }
  {
    auto* cmd = index->add_subcommand("stats", "Counts by class, label, error kind and version");
    auto args = std::make_shared<ListArgs>();
    cmd->add_option("DB", args->db, "index file")->required();
    cmd->add_flag("--json", args->json, "print JSON");
    cmd->callback([args] { runStats(*args); });
  }
  {
    auto* cmd = index->add_subcommand("export", "Export entries as CSV");
    auto args = std::make_shared<ListArgs>();
    addFilterOptions(cmd, args);
    cmd->add_option("--csv", args->csv, "output CSV file ('-': stdout)")->required();
    cmd->callback([args] { runExport(*args); });
  }
  {
    auto* cmd = index->add_subcommand("matrix", "Pairwise distance matrix of a set of entries as CSV");
    auto args = std::make_shared<ListArgs>();
    addFilterOptions(cmd, args);
    cmd->add_option("--csv", args->csv, "output CSV file ('-': stdout)")->required();
    cmd->add_option("--metric", args->metric, kMetricHelp)->check(CLI::IsMember(kMetricNames));
    cmd->callback([args] { runMatrix(*args); });
  }
}

}  // namespace conformod::cli
