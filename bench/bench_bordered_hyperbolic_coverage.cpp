// Coverage study of the hyperbolic-length uncertainty of bordered surfaces of genus >= 1
// (invariants/bordered_hyperbolic_lengths.h) on exact cases: cyclic covers of random planar domains, every cover
// vertex jittered on its own (tests/support/planar_covers.h), whose smooth boundary geodesics are d times the base
// loop's (d the covering degree). The base lengths are the smooth domain's (tests/support/coarse_loop_domains.h:
// half the spacing on the exact curves, two interpolatory subdivisions, extrapolated with the observed order).
// Each cover is measured as it lies in the plane, inverted in a sphere off the plane and (held-out set) lifted onto a
// sphere by inverse stereographic projection: conformal images with the same exact lengths.
//
//   bench_bordered_hyperbolic_coverage --set design|heldout [--seed S] [--count N] --out FILE.json
// prints one summary line per set and writes every (cover, kind, loop) case to FILE.json.
//   bench_bordered_hyperbolic_coverage --cover-obj FILE.obj --spacing H
// writes one genus-1 double cover of a 4-loop domain of mesh spacing H (for timing `module` on it).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "conformod/invariants/bordered_hyperbolic_lengths.h"
#include "conformod/mesh/polygon_soup.h"
#include "support/planar_covers.h"

using namespace conformod;
using namespace conformod::test;

namespace {

double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

struct CoverSpec {
  int loops, sheets;
  std::vector<int> monodromy;  ///< around SurfaceMesh loops 0..n−2
};

/// Covers of genus >= 1 for n = 3, 4, 5 loops (χ' = K (2 − n), loops lifting gcd(m, K) times).
std::vector<CoverSpec> coverSpecs(bool heldOut) {
  if (!heldOut) return {{3, 3, {1, 1}}, {4, 2, {1, 1, 1}}, {3, 4, {1, 1}}, {5, 2, {1, 1, 1, 0}}};
  return {{3, 5, {1, 1}}, {4, 3, {1, 1, 1}}, {4, 2, {1, 1, 1}}, {5, 2, {1, 0, 1, 1}}, {3, 3, {1, 1}}};
}

StarCurve randomHole(std::mt19937_64& rng, bool heldOut) {
  std::uniform_real_distribution<double> U(0, 1);
  StarCurve h;
  h.rot = 2 * M_PI * U(rng), h.phase = 2 * M_PI * U(rng);
  h.shape = "circle";
  if (heldOut && U(rng) < 0.6) {
    if (U(rng) < 0.5) h.shape = "ellipse", h.aspect = 1.2 + 0.8 * U(rng);
    else h.lobes = 3, h.amp = 0.04 + 0.08 * U(rng), h.shape = "3-lobed star";
  }
  h.samples = heldOut ? 20 + static_cast<int>(51 * U(rng)) : 40 + static_cast<int>(31 * U(rng));
  if (heldOut) h.jitter = 0.25 * U(rng), h.jitterSeed = static_cast<unsigned>(rng());
  return h;
}

/// n loops: holes at random in the outer curve, disjoint with a margin of 1–2 edges; hole sizes from their samples.
Domain randomDomain(std::mt19937_64& rng, int nLoops, bool heldOut) {
  std::uniform_real_distribution<double> U(0, 1);
  for (;;) {
    Domain d;
    d.outer.shape = "circle";
    if (heldOut && U(rng) < 0.4) d.outer.shape = "ellipse", d.outer.aspect = 1.1 + 0.2 * U(rng), d.outer.rot = 2 * M_PI * U(rng);
    d.edge = 0.07 + 0.04 * U(rng);
    for (int k = 0; k + 1 < nLoops; ++k) {
      StarCurve h = randomHole(rng, heldOut);
      h.scale = std::min(0.25, d.edge * (0.5 + 0.4 * U(rng)) * h.samples / (M_PI * (1 + 1 / h.aspect) * (1 + h.amp)));
      const double margin = (1 + U(rng)) * d.edge;
      for (int tries = 0; tries < 300; ++tries) {
        const double rr = 0.8 * std::sqrt(U(rng)), a = 2 * M_PI * U(rng);
        h.center = {rr * std::cos(a), rr * std::sin(a)};
        bool fits = d.outer.radius(a) / d.outer.maxRadius() * 0.95 - rr - h.maxRadius() > margin;
        for (const StarCurve& o : d.holes) fits = fits && (o.center - h.center).norm() - o.maxRadius() - h.maxRadius() > margin;
        if (fits) {
          d.holes.push_back(h);
          break;
        }
      }
    }
    if (static_cast<int>(d.holes.size()) + 1 == nLoops) return d;
  }
}

/// One cover under one conformal image: every loop's length, uncertainty and exact value.
nlohmann::json runKind(const std::string& kind, const Eigen::MatrixX3d& V, const CoverMesh& c, const SurfaceMesh& base,
                       const Reference& ref) {
  const TriangleMesh mesh = triangleMeshFromArrays(V, c.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  const double t0 = cpuSeconds();
  const BorderedHyperbolicLengths h = borderedHyperbolicLengths(mesh, conn);
  nlohmann::json out = {{"kind", kind}, {"vertices", mesh.V.rows()}, {"cpu_s", cpuSeconds() - t0},
                        {"genus", (2 - conn.eulerCharacteristic() - static_cast<int>(conn.boundaryLoops().size())) / 2},
                        {"loops", nlohmann::json::array()}};
  const std::vector<int> degree = coveringDegrees(conn, c, base);
  for (std::size_t li = 0; li < h.loops.size(); ++li) {
    const int curve = c.curveOf[conn.boundaryLoops()[li].front()] + 1;
    out["loops"].push_back({{"curve", curve}, {"degree", degree[li]}, {"vertices", h.loops[li].vertices},
                            {"length", h.loops[li].length}, {"fine", h.loops[li].fineLength},
                            {"uncertainty", h.loops[li].uncertainty}, {"flagged", h.loops[li].belowValidatedSize},
                            {"exact", degree[li] * ref.value[curve]},
                            {"exact_uncertainty", degree[li] * ref.uncertainty[curve]}});
  }
  return out;
}

struct Tally {
  int cases = 0, covered = 0, overstated = 0;
  std::vector<double> ratios;
  void add(const nlohmann::json& loop) {
    const double error = std::fabs(loop["length"].get<double>() - loop["exact"].get<double>());
    const double refError = loop["exact_uncertainty"], u = loop["uncertainty"];
    ++cases;
    covered += error <= u + refError;
    overstated += u > 10 * std::max(error, refError);
    if (error > refError) ratios.push_back(u / error);
  }
  nlohmann::json summary() {
    std::sort(ratios.begin(), ratios.end());
    auto q = [&](double p) { return ratios.empty() ? NAN : ratios[static_cast<std::size_t>(p * (ratios.size() - 1))]; };
    return {{"cases", cases}, {"covered", covered}, {"coverage", static_cast<double>(covered) / cases},
            {"overstated_10x", overstated}, {"ratio_min", q(0)}, {"ratio_median", q(0.5)}, {"ratio_max", q(1)}};
  }
};

}  // namespace

int main(int argc, char** argv) {
  std::string set = "design", outPath, coverObj;
  double spacing = 0.02;
  unsigned seed = 0;
  int count = 12;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--set") set = v;
    else if (a == "--seed") seed = static_cast<unsigned>(std::stoul(v));
    else if (a == "--count") count = std::stoi(v);
    else if (a == "--out") outPath = v;
    else if (a == "--cover-obj") coverObj = v;
    else if (a == "--spacing") spacing = std::stod(v);
  }
  if (!coverObj.empty()) {
    std::mt19937_64 domainRng(seed);
    Domain d = randomDomain(domainRng, 4, false);
    d.edge = spacing;
    for (StarCurve& h : d.holes) h.samples = static_cast<int>(std::ceil(h.perimeter() / spacing));
    const DomainMesh m = meshDomain(d, 1.0);
    const CoverMesh cover = planarCover(m, d, {1, 1, 1}, 2, 0.15, seed);
    writeObj(coverObj, cover.V, cover.F);
    std::printf("{\"vertices\": %ld}\n", static_cast<long>(cover.V.rows()));
    return 0;
  }
  const bool heldOut = set == "heldout";
  std::mt19937_64 rng(seed * 7919 + (heldOut ? 104729 : 0));
  std::uniform_real_distribution<double> U(0, 1);
  const std::vector<CoverSpec> specs = coverSpecs(heldOut);
  nlohmann::json doc = {{"set", set}, {"seed", seed}, {"covers", nlohmann::json::array()}};
  Tally all, flagged, unflagged;
  for (int i = 0; i < count; ++i) {
    const CoverSpec& spec = specs[i % specs.size()];
    const Domain d = randomDomain(rng, spec.loops, heldOut);
    const double t0 = cpuSeconds();
    const Reference ref = referenceLengths(d);
    const DomainMesh m = meshDomain(d, 1.0);
    const SurfaceMesh base(m.s.F, static_cast<int>(m.s.V.rows()));
    const CoverMesh cover = planarCover(m, d, spec.monodromy, spec.sheets, heldOut ? 0.25 : 0.15, static_cast<unsigned>(rng()));
    nlohmann::json cj = {{"sheets", spec.sheets}, {"monodromy", spec.monodromy}, {"base_loops", spec.loops},
                         {"base_vertices", m.s.V.rows()}, {"reference_vertices", ref.vertices},
                         {"reference_cpu_s", cpuSeconds() - t0}, {"kinds", nlohmann::json::array()}};
    const Eigen::RowVector3d centre(U(rng) - 0.5, U(rng) - 0.5, 0.4 + 0.8 * U(rng));
    std::vector<std::pair<std::string, Eigen::MatrixX3d>> kinds = {{"planar", cover.V},
                                                                   {"inverted", invert(cover.V, centre, std::sqrt(0.7))}};
    if (heldOut) kinds.push_back({"sphere_lift", liftToSphere(cover.V, 0.6 + 0.8 * U(rng))});
    for (const auto& [kind, V] : kinds) {
      nlohmann::json kj = runKind(kind, V, cover, base, ref);
      for (const auto& loop : kj["loops"]) (loop["flagged"].get<bool>() ? flagged : unflagged).add(loop), all.add(loop);
      cj["kinds"].push_back(kj);
    }
    doc["covers"].push_back(cj);
    std::fprintf(stderr, "%s %d/%d: %d sheets over %d loops, genus %d\n", set.c_str(), i + 1, count, spec.sheets,
                 spec.loops, cj["kinds"][0]["genus"].get<int>());
  }
  doc["summary"] = {{"all", all.summary()}, {"flagged_loops", flagged.summary()}, {"unflagged_loops", unflagged.summary()}};
  std::printf("%s\n", doc["summary"].dump().c_str());
  if (!outPath.empty()) std::ofstream(outPath) << doc.dump(1) << "\n";
  return 0;
}
