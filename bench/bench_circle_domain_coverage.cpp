// Coverage of the circle-domain error estimate (circle_domain_estimate.h) on exact domains: for every case (a circle
// domain, a conformal image of it, a mesh size) the coarse invariants, their values on the estimate's fine mesh (the
// interpolatory subdivision), optionally on a second subdivision (--third: the observed order between h/2 and h/4),
// the library's uncertainty and the exact invariants of the smooth domain. Writes one JSON document;
// bench/circle_domain_coverage.py turns it into the tables of bench/RESULTS.md.
//
// Sets: "test" = the domains, maps and sizes of tests/test_circle_domain_estimate.cpp; "heldout" = domains (3, 4, 5
// loops, small and large holes), maps (other univalent polynomials, the exp map, a Koebe-type rational map, Möbius
// compositions, 1/(f − f(p))), lifts to spheres of other scales, cylinders and cones of other radii, inversions with
// centres near and far) and sizes (200, 400, 800) the estimator was not designed on; "fresh" = session 6's family
// (tests/support/exact_circle_domains.h freshExactKinds, sizes 250, 500, 1000), made after the estimator was fixed.
//
// Usage: bench_circle_domain_coverage [--set test|heldout|fresh|all] [--sizes 200,400,800] [--third] [--out FILE.json]
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "conformod/invariants/circle_domain.h"
#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "support/exact_circle_domains.h"

using namespace conformod;
using namespace conformod::test;

namespace {

double cpuSeconds() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

/// The estimate's fine solve as estimateCircleDomainError runs it: on `fine`, warm-started, with the roles of r.
CircleDomainResult solveWithRolesOf(const CircleDomainResult& r, const TriangleMesh& mesh, const SurfaceMesh& conn,
                                    const EstimateMesh& fine) {
  CircleDomainOptions o = optionsWithRolesOf(r, conn, {});
  o.initialU = prolongToSubdivision(r.u, mesh, fine.mesh);
  return computeCircleDomain(fine.mesh, fine.conn, o);
}

/// Reference hyperbolic boundary lengths of the smooth domain d (conformal invariants: one set for every image of d),
/// per circle (index k + 1 for hole k, 0 for the unit circle): the planar domain at 1200 vertices and its two nested
/// interpolatory subdivisions (4 800, 19 200), Richardson with the order observed over the three. Returns
/// {value, |value − finest|} per circle.
std::vector<std::pair<double, double>> referenceHyperbolicLengths(const CircleDomainSpec& d) {
  const GeneratedSurface s = inscribedCircleDomainMesh(d, 1200);
  TriangleMesh mesh = triangleMeshFromArrays(s.V, s.F);
  std::vector<std::vector<double>> levels;  // per level, per circle
  const SurfaceMesh conn0(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  for (int level = 0; level < 3; ++level) {
    const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
    const HyperbolicMetricResult h = hyperbolicMetric(conn, edgeLengths(conn, mesh.V));
    std::vector<double> L(d.radii.size() + 1);
    for (const auto& loop : conn0.boundaryLoops())  // old vertices keep their ids
      L[originalCircleOfLoop(loop, mesh, s, d) + 1] = h.loopLengths[conn.boundaryLoopOf(loop.front())];
    levels.push_back(L);
    if (level < 2) mesh = subdivideTriangleMesh(mesh);
  }
  std::vector<std::pair<double, double>> out;
  for (std::size_t c = 0; c < levels[0].size(); ++c)
    out.push_back(extrapolatedWithObservedOrder(levels[0][c], levels[1][c], levels[2][c]));
  return out;
}

nlohmann::json runCase(const std::string& set, const ExactDomainKind& kind, const CircleDomainSpec& d, int n, bool third,
                       const std::vector<std::pair<double, double>>& referenceLengths) {
  const GeneratedSurface s = inscribedCircleDomainMesh(d, n);
  const TriangleMesh mesh = triangleMeshFromArrays(kind.make(s.V, d), s.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  const double t0 = cpuSeconds();
  CircleDomainOptions o;
  o.errorEstimate = false;
  const CircleDomainResult r = computeCircleDomain(mesh, conn, o);
  const EstimateMesh fine = estimateFineMesh(mesh);
  const CircleDomainResult rf = solveWithRolesOf(r, mesh, conn, fine);
  const std::vector<double> x1 = invariantsInOrderOf(rf, r);
  const double seconds = cpuSeconds() - t0;
  std::vector<double> x2;  // on the subdivision of the fine mesh
  if (third) x2 = invariantsInOrderOf(solveWithRolesOf(rf, fine.mesh, fine.conn, estimateFineMesh(fine.mesh)), r);
  const std::vector<double> exact = exactCircleDomainInvariants(r, mesh, conn, s, d);
  // The library's own estimate (the user's path: hyperbolic lengths' and invariants' uncertainties).
  const CircleDomainResult withEstimate = computeCircleDomain(mesh, conn);
  nlohmann::json c = {{"set", set}, {"family", kind.family}, {"surface", kind.surface},
                      {"loops", d.radii.size() + 1}, {"n", n}, {"vertices", mesh.V.rows()},
                      {"fine_vertices", fine.mesh.V.rows()}, {"cpu_s", seconds}, {"invariants", nlohmann::json::array()}};
  for (std::size_t i = 0; i < r.invariants.size(); ++i) {
    nlohmann::json v = {{"index", i}, {"coarse", r.invariants[i]}, {"fine", x1[i]}, {"exact", exact[i]},
                        {"uncertainty", withEstimate.uncertainty[i]}};
    if (third) v["finer"] = x2[i];
    c["invariants"].push_back(v);
  }
  c["hyperbolic_lengths"] = nlohmann::json::array();
  for (const CircleDomainCircle& circle : withEstimate.circles) {
    const auto& [exactLength, referenceError] =
        referenceLengths[originalCircleOfLoop(conn.boundaryLoops()[circle.loop], mesh, s, d) + 1];
    c["hyperbolic_lengths"].push_back({{"value", circle.hyperbolicLength},
                                       {"uncertainty", circle.hyperbolicLengthUncertainty},
                                       {"exact", exactLength}, {"exact_uncertainty", referenceError}});
  }
  return c;
}

}  // namespace

int main(int argc, char** argv) {
  std::string set = "all", out;
  std::vector<int> sizes;
  bool third = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) set = argv[++i];
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--third") third = true;
    else if (a == "--sizes" && i + 1 < argc) {
      std::stringstream ss(argv[++i]);
      for (std::string t; std::getline(ss, t, ',');) sizes.push_back(std::stoi(t));
    } else {
      std::cerr << "usage: bench_circle_domain_coverage [--set test|heldout|fresh|all] [--sizes a,b,c] [--third] [--out F]\n";
      return 2;
    }
  }
  nlohmann::json doc = {{"cases", nlohmann::json::array()}};
  auto runSet = [&](const std::string& name, const std::vector<CircleDomainSpec>& domains, const std::vector<ExactDomainKind>& kinds,
                    std::vector<int> defaultSizes) {
    for (const CircleDomainSpec& d : domains) {
      const auto referenceLengths = referenceHyperbolicLengths(d);
      for (int n : sizes.empty() ? defaultSizes : sizes)
        for (const ExactDomainKind& k : kinds) {
          try {
            doc["cases"].push_back(runCase(name, k, d, n, third, referenceLengths));
          } catch (const std::exception& e) {
            std::cerr << name << " / " << k.family << " / " << k.surface << " / " << d.radii.size() + 1
                      << " loops / n = " << n << ": " << e.what() << "\n";
            doc["cases"].push_back({{"set", name}, {"family", k.family}, {"surface", k.surface},
                                    {"loops", d.radii.size() + 1}, {"n", n}, {"error", e.what()}});
          }
        }
    }
  };
  if (set == "test" || set == "all") runSet("test", exactTestDomains(), exactTestKinds(), {150, 300, 600});
  if (set == "heldout" || set == "all") runSet("heldout", heldOutExactDomains(), heldOutExactKinds(), {200, 400, 800});
  if (set == "fresh" || set == "all") runSet("fresh", freshExactDomains(), freshExactKinds(), {250, 500, 1000});
  if (out.empty()) std::cout << doc.dump(1) << "\n";
  else std::ofstream(out) << doc.dump(1) << "\n";
  return 0;
}
