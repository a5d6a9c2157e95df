// Circle domains (issue #9): the hyperbolic solve against the Euclidean circle-domain flow on the same mesh, on the
// real scans with n >= 3 boundary loops, and the whole computeCircleDomain with and without the error estimate.
// Times are process CPU seconds (the machine is shared; CPU time is the steadier figure), the minimum over the
// repetitions (--benchmark_repetitions=3, as bench/circle_domain_process.py passes) next to the median. Counters: vertices, Newton steps.
//
//   bench_circle_domain [--fine] [google benchmark flags, e.g. --benchmark_out=FILE --benchmark_out_format=json]
// --fine adds the solves on the midpoint subdivision (the estimate's mesh), cold and warm-started.
// Whole-process `conformod module` timings against main's build: bench/circle_domain_process.py.

#include <benchmark/benchmark.h>

#include <algorithm>
#include <optional>
#include <string>
#include <vector>

#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/geometry/yamabe_flow.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/mesh/triangle_mesh.h"

namespace {

using namespace conformod;

double minimum(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

struct Scan {
  const char* name;
  const char* file;  ///< in CONFORMOD_MESH_DIR
};
const Scan kScans[] = {
    {"face_mask_4loops", "multi4_face_mask_eyes_mouth_choi.obj"},   //  5K
    {"face_alex_4loops", "multi4_face_alex_eyes_mouth_choi.obj"},   // 14K
    {"lion_6loops", "multi6_chinese_lion_choi.obj"},                // 17K
    {"beetle_11loops", "multi11_beetle_bff.obj"},                   // 30K
    {"bunny_5loops", "multi5_stanford_bunny_scan_gpp.off"},         // 35K
};

/// A scan as computeModule sees it (normalised), its connectivity, Euclidean lengths and the outer loop of the
/// hyperbolic labelling (the loop the Euclidean flow makes the unit circle).
struct Prepared {
  TriangleMesh mesh;
  std::optional<SurfaceMesh> conn;
  Eigen::VectorXd lengths;
  int outerLoop = 0;
  Eigen::VectorXd hyperbolicU, flowU;  ///< the two solutions (warm starts of the fine solves)
};

Prepared prepare(const TriangleMesh& mesh, std::optional<SurfaceMesh> conn) {
  Prepared p;
  p.mesh = mesh;
  p.conn = std::move(conn);
  p.lengths = edgeLengths(*p.conn, p.mesh.V);
  const HyperbolicMetricResult h = hyperbolicMetric(*p.conn, p.lengths);
  p.hyperbolicU = h.u;
  p.outerLoop = static_cast<int>(std::max_element(h.loopLengths.begin(), h.loopLengths.end()) - h.loopLengths.begin());
  p.flowU = circleDomainFlow(*p.conn, p.lengths, p.outerLoop).u;
  return p;
}

const Prepared& coarse(const Scan& scan) {
  static std::vector<std::pair<std::string, Prepared>> cache;
  for (const auto& [name, p] : cache)
    if (name == scan.name) return p;
  std::optional<SurfaceMesh> conn;
  const TriangleMesh m = normalizedMesh(loadTriangleMesh(std::string(CONFORMOD_MESH_DIR) + "/" + scan.file, &conn));
  cache.emplace_back(scan.name, prepare(m, std::move(conn)));
  return cache.back().second;
}

/// The coarse mesh's midpoint subdivision with the coarse solutions interpolated to it (warm starts).
struct Fine {
  std::optional<EstimateMesh> mesh;
  Eigen::VectorXd lengths, hyperbolicStart, flowStart;
};
const Fine& fine(const Scan& scan) {
  static std::vector<std::pair<std::string, Fine>> cache;
  for (const auto& [name, f] : cache)
    if (name == scan.name) return f;
  const Prepared& c = coarse(scan);
  Fine f;
  f.mesh = estimateFineMesh(c.mesh);
  f.lengths = edgeLengths(f.mesh->conn, f.mesh->mesh.V);
  f.hyperbolicStart = prolongToSubdivision(c.hyperbolicU, c.mesh, f.mesh->mesh);
  f.flowStart = prolongToSubdivision(c.flowU, c.mesh, f.mesh->mesh);
  cache.emplace_back(scan.name, std::move(f));
  return cache.back().second;
}

void hyperbolicSolve(benchmark::State& s, const Scan& scan, int level, bool warm) {
  const Prepared& c = coarse(scan);
  HyperbolicFlowStats stats;
  int vertices = 0;
  for (auto _ : s) {
    if (level == 0) {
      stats = hyperbolicMetric(*c.conn, c.lengths).stats;
      vertices = c.conn->nVertices();
    } else {
      const Fine& f = fine(scan);
      HyperbolicFlowOptions o;
      if (warm) o.initialU = f.hyperbolicStart;
      stats = hyperbolicMetric(f.mesh->conn, f.lengths, o).stats;
      vertices = f.mesh->conn.nVertices();
    }
  }
  s.counters["vertices"] = vertices;
  s.counters["newton_steps"] = stats.newtonSteps;
  s.counters["line_search_halvings"] = stats.lineSearchHalvings;
  s.counters["degenerate_triangles"] = stats.degenerateTriangles;
}

void euclideanFlow(benchmark::State& s, const Scan& scan, int level, bool warm) {
  const Prepared& c = coarse(scan);
  FlowStats stats;
  int vertices = 0;
  for (auto _ : s) {
    if (level == 0) {
      stats = circleDomainFlow(*c.conn, c.lengths, c.outerLoop).stats;
      vertices = c.conn->nVertices();
    } else {
      const Fine& f = fine(scan);
      FlowOptions o;
      if (warm) o.initialU = f.flowStart;
      // Subdivision keeps the old vertices first, so the coarse outer loop is found by its first vertex.
      const int outer = f.mesh->conn.boundaryLoopOf(c.conn->boundaryLoops()[c.outerLoop].front());
      stats = circleDomainFlow(f.mesh->conn, f.lengths, outer, o).stats;
      vertices = f.mesh->conn.nVertices();
    }
  }
  s.counters["vertices"] = vertices;
  s.counters["newton_steps"] = stats.newtonSteps;
  s.counters["flips"] = stats.flips;
}

void circleDomain(benchmark::State& s, const Scan& scan, bool estimate) {
  const Prepared& c = coarse(scan);
  CircleDomainOptions o;
  o.errorEstimate = estimate;
  CircleDomainResult r;
  for (auto _ : s) r = computeCircleDomain(c.mesh, *c.conn, o);
  s.counters["vertices"] = c.conn->nVertices();
  s.counters["hyperbolic_newton_steps"] = r.hyperbolicFlow.newtonSteps;
  s.counters["newton_steps"] = r.flow.newtonSteps;
  s.counters["fine_newton_steps"] = r.estimate.fineFlow.newtonSteps;
}

template <class F>
void add(const std::string& name, F f) {
  benchmark::RegisterBenchmark(name.c_str(), f)
      ->MeasureProcessCPUTime()
      ->Unit(benchmark::kMillisecond)
      ->Iterations(1)
      ->ComputeStatistics("min", minimum)
      ->ReportAggregatesOnly(true);
}

}  // namespace

int main(int argc, char** argv) {
  bool withFine = false;
  int kept = 1;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--fine") withFine = true;
    else argv[kept++] = argv[i];
  }
  argc = kept;
  for (const Scan& scan : kScans) {
    const std::string n = scan.name;
    add("hyperbolic_solve/" + n, [&scan](benchmark::State& s) { hyperbolicSolve(s, scan, 0, false); });
    add("euclidean_flow/" + n, [&scan](benchmark::State& s) { euclideanFlow(s, scan, 0, false); });
    if (withFine) {
      for (bool warm : {false, true}) {
        const std::string tag = warm ? "/sub1_warm" : "/sub1_cold";
        add("hyperbolic_solve/" + n + tag, [&scan, warm](benchmark::State& s) { hyperbolicSolve(s, scan, 1, warm); });
        add("euclidean_flow/" + n + tag, [&scan, warm](benchmark::State& s) { euclideanFlow(s, scan, 1, warm); });
      }
    }
    add("circle_domain/" + n + "/no_estimate", [&scan](benchmark::State& s) { circleDomain(s, scan, false); });
    add("circle_domain/" + n + "/estimate", [&scan](benchmark::State& s) { circleDomain(s, scan, true); });
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
