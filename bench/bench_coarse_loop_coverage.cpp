// Coverage of the hyperbolic-length uncertainty of coarse boundary loops (10–40 vertices, issue #21 item 2).
//
// Random planar n-loop domains (n = 3…6): the unit disk (or a smooth star-shaped outer curve) minus holes that are
// circles, ellipses or smooth star shapes r(θ), each hole sampled by 10–40 vertices on its curve, at random places.
// For each domain and each of three kinds (planar; the inversion 1/(z − p) with p at the centre of the smallest hole,
// which makes that hole the outer loop; that inversion lifted stereographically onto a sphere), the harness reports per
// loop: its vertex count, the coarse hyperbolic length, the library's uncertainty (computeCircleDomain with the error
// estimate), the raw ingredients of an estimate (the lengths on the estimate's fine mesh and on its subdivision), and
// the reference length of the smooth domain: the same curves meshed at half the spacing with the vertices on the exact
// curves, then two interpolatory subdivisions, Richardson-extrapolated with the order observed over the three.
// bench/coarse_loop_coverage.py turns the JSON into the coverage tables of bench/RESULTS.md.
//
// Usage: bench_coarse_loop_coverage [--set design|heldout|stress] [--count N] [--seed S] [--out FILE.json]
// "design" and "heldout" draw from different seeds; "heldout" adds shapes the design set has none of (three- and
// four-lobed stars, more elongated ellipses, a non-circular outer curve) and samples holes at jittered angles;
// "stress" is "heldout" beyond its range (ellipses of aspect 2.5–3.5, 10–20 samples per hole), to find where the
// rule stops covering.
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <complex>
#include <ctime>
#include <fstream>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "conformod/invariants/circle_domain.h"
#include "conformod/solve/solver_tuning.h"
#include "support/coarse_loop_domains.h"
#include "support/exact_circle_domains.h"

using namespace conformod;
using namespace conformod::test;

namespace {

double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// The coarse mesh of one kind: the library's lengths and uncertainties, and the raw ingredients of an estimate.
nlohmann::json runKind(const std::string& kind, const Eigen::MatrixX3d& V, const DomainMesh& m, const Domain& d,
                       const Reference& ref, std::string& stage) {
  const TriangleMesh mesh = triangleMeshFromArrays(V, m.s.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  const double t0 = cpuSeconds();
  stage = kind + " mesh, the library";
  const CircleDomainResult r = computeCircleDomain(mesh, conn);
  const double seconds = cpuSeconds() - t0;
  stage = kind + " mesh, the fine and finer lengths";
  const std::size_t nCurves = d.holes.size() + 1;
  const EstimateMesh fine = estimateFineMesh(mesh);
  const std::vector<int> curveOfMesh = internalCurveLabels(mesh, m);
  const std::vector<double> L1 = lengthsByCurve(fine.mesh, curveOfMesh, nCurves);
  const std::vector<double> L2 = lengthsByCurve(subdivideTriangleMesh(fine.mesh), curveOfMesh, nCurves);
  nlohmann::json c = {{"kind", kind}, {"vertices", mesh.V.rows()}, {"cpu_s", seconds}, {"loops", nlohmann::json::array()}};
  for (const CircleDomainCircle& circle : r.circles) {
    const int curve = curveOfMesh[conn.boundaryLoops()[circle.loop].front()] + 1;
    const StarCurve& curveSpec = curve == 0 ? d.outer : d.holes[curve - 1];
    c["loops"].push_back({{"curve", curve}, {"role", circle.role}, {"vertices", circle.nVertices},
                          {"shape", curveSpec.shape}, {"aspect", curveSpec.aspect}, {"lobes", curveSpec.lobes},
                          {"amp", curveSpec.amp}, {"jitter", curveSpec.jitter},
                          {"coarse", circle.hyperbolicLength}, {"uncertainty", circle.hyperbolicLengthUncertainty},
                          {"flagged", circle.hyperbolicLengthBelowValidatedSize}, {"fine", L1[curve]},
                          {"finer", L2[curve]}, {"reference", ref.value[curve]},
                          {"reference_uncertainty", ref.uncertainty[curve]}});
  }
  return c;
}

StarCurve randomHole(std::mt19937_64& rng, bool heldOut, bool stress) {
  std::uniform_real_distribution<double> U(0, 1);
  StarCurve h;
  const double pick = U(rng);
  h.rot = 2 * M_PI * U(rng), h.phase = 2 * M_PI * U(rng);
  if (pick < 0.4) {
    h.shape = "circle";
  } else if (pick < 0.75 || !heldOut) {
    h.shape = "ellipse", h.aspect = 1.2 + (heldOut ? 1.3 : 0.8) * U(rng);
    if (!heldOut && pick >= 0.75) h.shape = "ellipse+2 lobes", h.aspect = 1.1 + 0.3 * U(rng), h.lobes = 2,
                                   h.amp = 0.05 + 0.1 * U(rng);
  } else {
    h.lobes = 3 + (U(rng) < 0.5), h.amp = 0.04 + 0.06 * U(rng);
    h.shape = std::to_string(h.lobes) + "-lobed star";
  }
  h.samples = 10 + static_cast<int>(31 * U(rng));
  if (heldOut) h.jitter = 0.3 * U(rng), h.jitterSeed = static_cast<unsigned>(rng());
  if (stress) {  // beyond the held-out range: ellipses of aspect 2.5–3.5, 10–20 samples
    if (h.shape == "ellipse") h.aspect = 2.5 + U(rng);
    h.samples = 10 + static_cast<int>(11 * U(rng));
  }
  return h;
}

/// A domain with n loops: holes placed at random in the outer curve, disjoint with a margin of 0.4–2 edges; the coarse
/// spacing is the largest hole edge times 1–1.5, so every hole keeps its sample count.
Domain randomDomain(std::mt19937_64& rng, int nLoops, bool heldOut, bool stress) {
  std::uniform_real_distribution<double> U(0, 1);
  Domain d;
  d.outer.shape = "circle";
  if (heldOut && U(rng) < 0.4) d.outer.shape = "ellipse", d.outer.aspect = 1.15 + 0.25 * U(rng), d.outer.rot = 2 * M_PI * U(rng);
  for (int attempt = 0;; ++attempt) {
    d.holes.clear();
    const double edge = 0.06 + 0.08 * U(rng);
    for (int k = 0; k + 1 < nLoops; ++k) {
      StarCurve h = randomHole(rng, heldOut, stress);
      // Hole size from its samples: its edge is 0.3–1 times the coarse spacing.
      const double circumferenceFactor = 2 * M_PI * (1 + 1 / h.aspect) / 2 * (1 + h.amp);
      h.scale = std::min(0.28, edge * (0.3 + 0.7 * U(rng)) * h.samples / circumferenceFactor);
      const double margin = (0.4 + 1.6 * U(rng)) * edge;  // down to a triangle or so between two loops
      bool placed = false;
      for (int tries = 0; tries < 200 && !placed; ++tries) {
        const double rr = 0.85 * std::sqrt(U(rng)), a = 2 * M_PI * U(rng);
        h.center = {rr * std::cos(a), rr * std::sin(a)};
        const double outerGap = d.outer.radius(a) / d.outer.maxRadius() * 0.97 - rr - h.maxRadius();
        placed = outerGap > margin;
        for (const StarCurve& o : d.holes)
          placed = placed && (o.center - h.center).norm() - o.maxRadius() - h.maxRadius() > margin;
      }
      if (!placed) break;
      d.holes.push_back(h);
    }
    if (static_cast<int>(d.holes.size()) + 1 == nLoops) {
      double maxHoleEdge = 0;
      for (const StarCurve& h : d.holes) maxHoleEdge = std::max(maxHoleEdge, h.perimeter() / h.samples);
      d.edge = std::max(edge, maxHoleEdge * (1 + 0.5 * U(rng)));
      return d;
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  std::string set = "design", out;
  int count = 30;
  unsigned long long seed = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) set = argv[++i];
    else if (a == "--count" && i + 1 < argc) count = std::stoi(argv[++i]);
    else if (a == "--seed" && i + 1 < argc) seed = std::stoull(argv[++i]);
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else {
      std::cerr << "usage: bench_coarse_loop_coverage [--set design|heldout|stress] [--count N] [--seed S] [--out FILE.json]\n";
      return 2;
    }
  }
  if (set != "design" && set != "heldout" && set != "stress") {
    std::cerr << "bench_coarse_loop_coverage: --set must be design, heldout or stress\n";
    return 2;
  }
  setSolverTuning(true);
  const bool heldOut = set != "design", stress = set == "stress";
  std::mt19937_64 rng(seed + (heldOut ? 7919 : 17));
  nlohmann::json doc = {{"set", set}, {"seed", seed}, {"domains", nlohmann::json::array()}};
  for (int i = 0; i < count; ++i) {
    const int nLoops = 3 + i % 4;
    const Domain d = randomDomain(rng, nLoops, heldOut, stress);
    nlohmann::json dj = {{"index", i}, {"loops", nLoops}, {"edge", d.edge}, {"kinds", nlohmann::json::array()}};
    std::string stage = "reference";  // named in the error of a failed domain
    try {
      const double t0 = cpuSeconds();
      const Reference ref = referenceLengths(d);
      dj["reference_vertices"] = ref.vertices;
      dj["reference_cpu_s"] = cpuSeconds() - t0;
      const DomainMesh m = meshDomain(d, 1.0);
      std::size_t smallest = 0;
      for (std::size_t k = 1; k < d.holes.size(); ++k)
        if (d.holes[k].scale < d.holes[smallest].scale) smallest = k;
      const Complex p(d.holes[smallest].center.x(), d.holes[smallest].center.y());
      const Eigen::MatrixX3d inv = planarImage(m.s.V, [p](Complex z) { return 1.0 / (z - p); });
      const double liftScale = 1.0 / inv.leftCols<2>().rowwise().norm().maxCoeff();  // inside the unit disk, lifted
      for (const auto& [kind, V] : {std::pair<std::string, Eigen::MatrixX3d>{"planar", m.s.V}, {"inverted", inv},
                                     {"inverted_lifted", liftToSphere(inv, 1.6 * liftScale)}}) {
        dj["kinds"].push_back(runKind(kind, V, m, d, ref, stage));
      }
    } catch (const std::exception& e) {
      dj["error"] = stage + ": " + e.what();
      std::cerr << set << " domain " << i << ", " << stage << ": " << e.what() << "\n";
    }
    doc["domains"].push_back(dj);
    std::cerr << set << " domain " << i << " done\n";
  }
  if (out.empty()) std::cout << doc.dump(1) << "\n";
  else std::ofstream(out) << doc.dump(1) << "\n";
  return 0;
}
