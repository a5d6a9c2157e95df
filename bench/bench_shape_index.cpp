// Shape index benchmarks (machine-readable with --benchmark_out=FILE --benchmark_out_format=json).
//
//  - index_add/jobs:N — `ShapeIndex::add` of a batch of real scans (the disks and annuli of CONFORMOD_MESH_DIR,
//    quadrilaterals with automatic corners) into a fresh index with N worker threads. Wall time per batch;
//    counters: files/s and MB/s. On a 2-core machine jobs:2 should approach twice the throughput of jobs:1.
//  - query/nearest_k5 — `ShapeIndex::nearest` (k = 5, log metric) on an index of 10,000 synthetic quadrilateral
//    descriptors, index already open; query/open_and_nearest_k5 also opens the index file each time (what a
//    `conformod index query` process pays beyond its own descriptor); query/circle_domain4_nearest_k5 on
//    10,000 synthetic 4-loop circle domains (6 invariants each); query/circle_domain6_nearest_k5/matched:0 (log) and
//    :1 (matched, the default) on 10,000 valid random 6-loop circle domains (synthetic_cd6_10k.db, which
//    bench/verdict_benchmark.py also queries through the CLI; bench/index_query_timing.py times that whole process).
//  - compare/beetle11/matched:0 (log, the stored labelling) and :1 (matched, the default): `compareShapes` of two
//    stored 11-loop descriptors, the beetle (CONFORMOD_MESH_DIR/multi11_beetle_bff.obj) and the beetle inverted in a
//    sphere beside it (conformally equivalent), both indexed once into beetle11.db. Target (#21): matched ≤ log + 10 ms.
//
//   bench_shape_index [--work-dir=DIR] [google benchmark flags]
// DIR (default: bench/shape beside the CLI in the build folder) receives the index files.

#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "conformod/invariants/mobius.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/solve/solver_tuning.h"
#include "conformod/shape/content_hash.h"
#include "conformod/shape/shape_index.h"

namespace {
namespace fs = std::filesystem;

fs::path workDir = fs::path(CONFORMOD_CLI_PATH).parent_path() / "bench" / "shape";

const char* kScans[] = {"disk_face_bff.obj",           "disk_chinese_lion_choi.obj",
                        "disk_cowhead_bff.obj",        "disk_face_dense_gpp.obj",
                        "annulus_face_sophie_mouth_choi.obj", "annulus_amoeba_planar_choi.obj",
                        "disk_brain_cortex_choi.obj"};

std::vector<std::string> scanBatch(double* megabytes) {
  std::vector<std::string> paths;
  *megabytes = 0;
  for (const char* f : kScans) {
    const fs::path p = fs::path(CONFORMOD_MESH_DIR) / f;
    if (!fs::exists(p)) continue;
    paths.push_back(p.string());
    *megabytes += static_cast<double>(fs::file_size(p)) / 1e6;
  }
  return paths;
}

void indexAdd(benchmark::State& state) {
  double mb = 0;
  const auto paths = scanBatch(&mb);
  if (paths.empty()) {
    state.SkipWithError("no real scans in CONFORMOD_MESH_DIR");
    return;
  }
  fs::create_directories(workDir);
  const fs::path db = workDir / ("add_jobs" + std::to_string(state.range(0)) + ".db");
  conformod::IndexAddOptions options;
  options.jobs = static_cast<int>(state.range(0));
  for (auto _ : state) {
    state.PauseTiming();
    for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db.string() + ext);
    state.ResumeTiming();
    conformod::ShapeIndex index(db.string());
    const auto summary = index.add(paths, options);
    if (summary.failed != 0) state.SkipWithError("a scan failed to index");
  }
  state.counters["files"] = static_cast<double>(paths.size());
  state.counters["files_per_s"] =
      benchmark::Counter(static_cast<double>(paths.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["MB_per_s"] = benchmark::Counter(mb, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(indexAdd)->Name("index_add/jobs")->Arg(1)->Arg(2)->Unit(benchmark::kSecond)->UseRealTime()->Iterations(2);

/// 10,000 synthetic descriptors of one class, written once.
fs::path syntheticIndex(const std::string& name, bool circleDomains) {
  fs::create_directories(workDir);
  const fs::path db = workDir / name;
  {
    conformod::ShapeIndex index(db.string());
    if (index.size() == 10000) return db;
  }
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db.string() + ext);
  conformod::ShapeIndex index(db.string());
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> logm(-2.5, 2.5), rel(1e-4, 1e-2), radius(0.02, 0.5), centre(-0.7, 0.7);
  std::vector<conformod::IndexEntry> entries;
  for (int i = 0; i < 10000; ++i) {
    conformod::IndexEntry e;
    e.contentHash = conformod::hashToHex(conformod::fnv1a64(name + std::to_string(i)));
    e.path = "/synthetic/" + std::to_string(i) + ".obj";
    e.request = "corners=auto";
    e.label = "class" + std::to_string(i % 10);
    e.ok = true;
    conformod::ShapeDescriptor& d = e.descriptor;
    if (circleDomains) {
      d.kind = conformod::ModuleKind::CircleDomain;
      d.loopCount = 4;
      d.invariants.resize(6);
      for (std::size_t k = 0; k < 6; ++k) d.invariants[k] = d.isRadiusEntry(k) ? radius(rng) : centre(rng);
      d.uncertainty.assign(6, rel(rng));
      d.quality = d.uncertainty[0];
      for (int l = 0; l < 4; ++l) d.loops.push_back({l, 50, 1.0, l == 0 ? "outer" : "free", 1e-3});
    } else {
      d.kind = conformod::ModuleKind::Quadrilateral;
      d.loopCount = 1;
      const double m = std::exp(logm(rng)), r = rel(rng);
      d.invariants = {m};
      d.uncertainty = {m * r};
      d.bounds = conformod::Interval{m * (1 - r), m * (1 + r)};
      d.quality = 2 * r;
      d.loops = {{0, 100, 4.0, "boundary", 0}};
      d.corners = std::array<long long, 4>{0, 25, 50, 75};
    }
    entries.push_back(std::move(e));
  }
  index.put(entries);
  return db;
}

/// 10,000 valid random 6-loop circle domains (five disjoint holes in the unit disk), written once, in the identity
/// labelling; labels class0..class9.
fs::path syntheticSixLoopIndex() {
  fs::create_directories(workDir);
  const fs::path db = workDir / "synthetic_cd6_10k.db";
  {
    conformod::ShapeIndex index(db.string());
    if (index.size() >= 10000) return db;
  }
  for (const char* ext : {"", "-wal", "-shm"}) fs::remove(db.string() + ext);
  conformod::ShapeIndex index(db.string());
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> unit(0, 1);
  std::vector<conformod::IndexEntry> entries;
  for (int i = 0; i < 10000; ++i) {
    std::vector<conformod::Circle> holes;
    while (holes.size() < 5) {
      const conformod::Complex z = std::polar(0.8 * std::sqrt(unit(rng)), 2 * M_PI * unit(rng));
      const double r = 0.03 + 0.1 * unit(rng);
      bool ok = std::abs(z) + r < 0.97;
      for (const auto& c : holes) ok = ok && std::abs(z - c.center) > r + c.radius + 0.02;
      if (ok) holes.push_back({z, r});
    }
    conformod::IndexEntry e;
    e.contentHash = conformod::hashToHex(conformod::fnv1a64("cd6-" + std::to_string(i)));
    e.path = "/synthetic/cd6-" + std::to_string(i) + ".obj";
    e.request = "outer=-1";
    e.label = "class" + std::to_string(i % 10);
    e.ok = true;
    conformod::ShapeDescriptor& d = e.descriptor;
    d.kind = conformod::ModuleKind::CircleDomain;
    d.loopCount = 6;
    d.invariants = conformod::normalizeCircleDomainInOrder(holes, {0, 1, 2, 3, 4}).invariants;
    d.uncertainty.assign(d.invariants.size(), 1e-4);
    d.uncertaintySource = "richardson";
    for (int l = 0; l < 6; ++l) d.loops.push_back({l, 50, 1.0, l == 0 ? "outer" : "free", 1e-3});
    entries.push_back(std::move(e));
  }
  index.put(entries);
  return db;
}

void querySixLoopCircleDomains(benchmark::State& state) {
  const fs::path db = syntheticSixLoopIndex();
  conformod::ShapeIndex index(db.string(), conformod::ShapeIndex::Mode::ReadOnly);
  const conformod::ShapeDescriptor q = index.entry(1)->descriptor;  // an indexed domain: its own class is nearest
  conformod::ComparisonOptions options;
  options.metric = state.range(0) ? conformod::DistanceMetric::Matched : conformod::DistanceMetric::Log;
  for (auto _ : state) benchmark::DoNotOptimize(index.nearest(q, 5, options));
  state.SetLabel(state.range(0) ? "matched" : "log");
}
BENCHMARK(querySixLoopCircleDomains)->Name("query/circle_domain6_nearest_k5/matched")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

conformod::ShapeDescriptor quadQuery() {
  conformod::ShapeDescriptor q;
  q.kind = conformod::ModuleKind::Quadrilateral;
  q.loopCount = 1;
  q.invariants = {1.234};
  q.uncertainty = {0.005};
  q.bounds = conformod::Interval{1.229, 1.239};
  return q;
}

void queryNearest(benchmark::State& state) {
  const fs::path db = syntheticIndex("synthetic_quad_10k.db", false);
  conformod::ShapeIndex index(db.string(), conformod::ShapeIndex::Mode::ReadOnly);
  const auto q = quadQuery();
  for (auto _ : state) benchmark::DoNotOptimize(index.nearest(q, 5));
  state.counters["entries"] = static_cast<double>(index.size());
}
BENCHMARK(queryNearest)->Name("query/nearest_k5")->Unit(benchmark::kMillisecond);

void queryOpenAndNearest(benchmark::State& state) {
  const fs::path db = syntheticIndex("synthetic_quad_10k.db", false);
  const auto q = quadQuery();
  for (auto _ : state) {
    conformod::ShapeIndex index(db.string(), conformod::ShapeIndex::Mode::ReadOnly);
    benchmark::DoNotOptimize(index.nearest(q, 5));
  }
}
BENCHMARK(queryOpenAndNearest)->Name("query/open_and_nearest_k5")->Unit(benchmark::kMillisecond);

void queryCircleDomains(benchmark::State& state) {
  const fs::path db = syntheticIndex("synthetic_cd4_10k.db", true);
  conformod::ShapeIndex index(db.string(), conformod::ShapeIndex::Mode::ReadOnly);
  conformod::ShapeDescriptor q;
  q.kind = conformod::ModuleKind::CircleDomain;
  q.loopCount = 4;
  q.invariants = {0.3, 0.2, 0.1, -0.3, 0.4, 0.05};
  q.uncertainty.assign(6, 1e-3);
  for (auto _ : state) benchmark::DoNotOptimize(index.nearest(q, 5));
}
BENCHMARK(queryCircleDomains)->Name("query/circle_domain4_nearest_k5")->Unit(benchmark::kMillisecond);

/// The beetle and its image under an inversion in a sphere centred beside its bounding box (conformal), indexed once.
std::vector<conformod::ShapeDescriptor> beetleDescriptors() {
  fs::create_directories(workDir);
  const fs::path db = workDir / "beetle11.db", inverted = workDir / "beetle_inverted.obj";
  const fs::path beetle = fs::path(CONFORMOD_MESH_DIR) / "multi11_beetle_bff.obj";
  {
    conformod::ShapeIndex index(db.string());
    if (index.size() < 2) {
      const conformod::TriangleMesh m = conformod::loadTriangleMesh(beetle.string());
      const Eigen::RowVector3d lo = m.V.colwise().minCoeff(), hi = m.V.colwise().maxCoeff();
      const double size = (hi - lo).norm();
      const Eigen::RowVector3d c = hi + Eigen::RowVector3d(0.4, 0.2, 0.6) * size;
      Eigen::MatrixX3d W = m.V;
      for (Eigen::Index i = 0; i < W.rows(); ++i) W.row(i) = c + size * size * (m.V.row(i) - c) / (m.V.row(i) - c).squaredNorm();
      conformod::writeObj(inverted.string(), W, m.F);
      index.add({beetle.string(), inverted.string()}, {});
    }
  }
  std::vector<conformod::ShapeDescriptor> out;
  for (const auto& e : conformod::ShapeIndex(db.string(), conformod::ShapeIndex::Mode::ReadOnly).entries({}))
    out.push_back(e.descriptor);
  return out;
}

void compareBeetles(benchmark::State& state) {
  const auto d = beetleDescriptors();
  if (d.size() != 2 || d[0].loopCount != 11) {
    state.SkipWithError("the beetle descriptors could not be computed");
    return;
  }
  conformod::ComparisonOptions options;
  options.metric = state.range(0) ? conformod::DistanceMetric::Matched : conformod::DistanceMetric::Log;
  options.of = conformod::VerdictOf::Smooth;  // the front ends' default
  conformod::ShapeComparison c;
  for (auto _ : state) benchmark::DoNotOptimize(c = conformod::compareShapes(d[0], d[1], options));
  state.counters["distance"] = c.distance;
  state.counters["equivalent"] = c.equivalent == conformod::Equivalence::Yes ? 1 : c.equivalent == conformod::Equivalence::No ? 0 : 0.5;
  state.SetLabel(state.range(0) ? "matched" : "log");
}
BENCHMARK(compareBeetles)->Name("compare/beetle11/matched")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  conformod::applySolverTuningDefault(true);  // as in the CLI, whose `index add` this measures
  std::vector<char*> rest;
  for (int i = 0; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind("--work-dir=", 0) == 0) workDir = a.substr(11);
    else rest.push_back(argv[i]);
  }
  int n = static_cast<int>(rest.size());
  benchmark::Initialize(&n, rest.data());
  if (benchmark::ReportUnrecognizedArguments(n, rest.data())) return 2;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
