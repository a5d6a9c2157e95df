// Validation of the sampling uncertainty (invariants/sampling_uncertainty.h) on smooth surfaces with exact
// invariants, sampled coarsely at 4 or 5 sizes (tests/support/sampled_surfaces.h): for every case the module, its
// bracket, the pair's mesh and subdivision values, the extrapolated value, the uncertainty, the exact value of the
// smooth surface and the times. Writes one JSON document; bench/sampling_uncertainty.py turns it into the tables of
// docs/sampling-uncertainty.md and derives the safety factor on the designed-on set.
//
// Sets: "design" (the safety factor is chosen on it), "heldout" (other parameters, inversions, spherical caps, bent
// rectangles, twisted tori, other sizes), "polygon" (the Schwarz–Christoffel quadrilaterals: smooth = PL).
//
// --pl-exact adds the piecewise-linear values of the mesh and of its subdivision (refined to a 1e-6 bracket).
//
// Usage: bench_sampling_uncertainty [--set design|heldout|polygon|all] [--order 1|2] [--pl-exact] [--out FILE.json]
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <iostream>
#include <string>

#include "conformod/invariants/module.h"
#include "conformod/invariants/sampling_uncertainty.h"
#include "support/sampled_surfaces.h"

using namespace conformod;
using namespace conformod::test;

namespace {

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

nlohmann::json runCase(const std::string& set, const SampledSurface& s, int order, bool withPlExact) {
  const TriangleMesh mesh = triangleMeshFromArrays(s.V, s.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  ModuleRequest request;
  if (s.corners.size() == 4) request.corners = std::array<long long, 4>{s.corners[0], s.corners[1], s.corners[2], s.corners[3]};
  const auto t0 = std::chrono::steady_clock::now();
  const ModuleReport report = computeModule(mesh, conn, request);
  const double moduleSeconds = secondsSince(t0);
  SamplingOptions options;
  options.order = order;
  const SamplingUncertainty u = estimateSamplingUncertainty(mesh, conn, report, options);
  nlohmann::json plExact = nullptr;  // --pl-exact: both meshes' modules refined to a 1e-6 relative bracket
  if (withPlExact && !report.torus()) {
    ModuleRequest refined = request;
    refined.refineTolerance = 1e-6;
    const TriangleMesh fine = smoothRefinement(mesh, conn, report);
    const SurfaceMesh fineConn(fine.F, static_cast<int>(fine.V.rows()), &fine.inputVertex);
    if (const QuadrilateralModule* q = report.quadrilateral()) refined.corners = q->inputCorners;
    plExact = {computeModule(mesh, conn, refined).module, computeModule(fine, fineConn, refined).module};
  }
  nlohmann::json bracket = nullptr;
  if (report.bounds) bracket = {report.bounds->lo, report.bounds->hi};
  if (const TorusResult* t = report.torus()) bracket = {{t->re.lo, t->re.hi}, {t->im.lo, t->im.hi}};
  return {{"set", set}, {"family", s.family}, {"surface", s.surface}, {"size", s.size},
          {"vertices", mesh.V.rows()}, {"kind", toString(report.kind())}, {"order", u.order},
          {"exact", s.exact}, {"reported", report.invariants}, {"bracket", bracket},
          {"coarse", u.coarseValues}, {"fine", u.fineValues}, {"extrapolated", u.extrapolated},
          {"uncertainty", u.uncertainty}, {"safety", u.safety}, {"fine_vertices", u.fineVertices},
          {"pl_exact", plExact}, {"module_seconds", moduleSeconds}, {"sampling_seconds", u.seconds}};
}

}  // namespace

int main(int argc, char** argv) {
  std::string set = "all", out;
  int order = 1;
  bool plExact = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--set" && i + 1 < argc) set = argv[++i];
    else if (a == "--order" && i + 1 < argc) order = std::stoi(argv[++i]);
    else if (a == "--out" && i + 1 < argc) out = argv[++i];
    else if (a == "--pl-exact") plExact = true;
    else {
      std::cerr << "usage: bench_sampling_uncertainty [--set design|heldout|polygon|all] [--order 1|2] [--pl-exact] [--out F]\n";
      return 2;
    }
  }
  nlohmann::json doc = {{"order", order}, {"cases", nlohmann::json::array()}};
  for (const std::string name : {"design", "heldout", "polygon"}) {
    if (set != "all" && set != name) continue;
    const std::vector<SampledSurface> surfaces = name == "polygon" ? polygonalQuadrilaterals() : sampledSurfaces(name);
    for (const SampledSurface& s : surfaces) {
      try {
        doc["cases"].push_back(runCase(name, s, order, plExact));
      } catch (const std::exception& e) {
        std::cerr << name << " / " << s.surface << " / " << s.size << ": " << e.what() << "\n";
        doc["cases"].push_back({{"set", name}, {"family", s.family}, {"surface", s.surface}, {"size", s.size},
                                {"error", e.what()}});
      }
    }
  }
  if (out.empty()) {
    std::cout << doc.dump(1) << "\n";
  } else {
    std::ofstream(out) << doc.dump(1) << "\n";
  }
  return 0;
}
