// Validation of the sampling uncertainty (invariants/sampling_uncertainty.h) on smooth surfaces with exact
// invariants, sampled coarsely at 4 or 5 sizes (tests/support/sampled_surfaces.h): for every case the module, its
// bracket, the pair's mesh and subdivision values, the extrapolated value, the uncertainty, the exact value of the
// smooth surface and the times. Writes one JSON document; bench/sampling_uncertainty.py turns it into the tables of
// docs/sampling-uncertainty.md and derives the safety factor on the designed-on set.
//
// Sets: "design" (the safety factor is chosen on it), "heldout" (other parameters, inversions, spherical caps, bent
// rectangles, twisted tori, other sizes), "polygon" (the Schwarz–Christoffel quadrilaterals: smooth = PL),
// "circle_domain" (the retrieval benchmark's twelve circle domains at its four edge lengths, as generated and as it
// transforms them; tests/support/sampled_circle_domains.h), "circle_domain_beyond" (the same domains' meshes whose
// linearly interpolated boundary vertices nothing can tell from samples). Circle-domain cases give the error
// estimate's interval x ± u as their "bracket", the sampling uncertainty s (safety 1) and its side: covered is x* in
// the smooth interval, x ± u widened by s on the side(s) `side` names (shape_distance.h invariantInterval).
//
// --pl-exact adds the piecewise-linear values of the mesh and of its subdivision (refined to a 1e-6 bracket).
//
// Usage: bench_sampling_uncertainty [--set design|heldout|polygon|circle_domain|circle_domain_beyond|all] [--order 1|2] [--pl-exact] [--out FILE.json]
#include <nlohmann/json.hpp>

#include <chrono>
#include <fstream>
#include <iostream>
#include <string>

#include "conformod/invariants/module.h"
#include "conformod/invariants/sampling_uncertainty.h"
#include "support/sampled_circle_domains.h"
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

nlohmann::json runCircleDomainCase(const std::string& set, const SampledCircleDomain& c) {
  const TriangleMesh mesh = triangleMeshFromArrays(c.V, c.planar.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  const auto t0 = std::chrono::steady_clock::now();
  const ModuleReport report = computeModule(mesh, conn);
  const double moduleSeconds = secondsSince(t0);
  const SamplingUncertainty u = estimateSamplingUncertainty(mesh, conn, report);
  const CircleDomainResult& r = *report.circleDomain();
  nlohmann::json bracket = nlohmann::json::array();
  for (std::size_t i = 0; i < r.invariants.size(); ++i)
    bracket.push_back({r.invariants[i] - r.uncertainty[i], r.invariants[i] + r.uncertainty[i]});
  return {{"set", set}, {"family", c.family}, {"surface", c.surface}, {"size", std::lround(1 / c.maxEdge)},
          {"vertices", mesh.V.rows()}, {"kind", toString(report.kind())}, {"order", u.order},
          {"exact", exactCircleDomainInvariants(r, mesh, conn, c.planar, c.domain)}, {"reported", report.invariants},
          {"bracket", bracket}, {"uncertainty", u.uncertainty}, {"side", u.side}, {"safety", u.safety}, {"source", u.source},
          {"interpolated_boundary_vertices", u.interpolatedBoundaryVertices}, {"module_seconds", moduleSeconds},
          {"sampling_seconds", u.seconds}};
}

/// The circle-domain sets: every retrieval-benchmark domain at its four edge lengths.
void addCircleDomainSets(nlohmann::json& doc, const std::string& set) {
  for (const std::string name : {"circle_domain", "circle_domain_beyond"}) {
    if (set != "all" && set != name) continue;
    for (const CircleDomainSpec& d : retrievalCircleDomains())
      for (double h : {0.07, 0.08, 0.1, 0.12}) {
        std::vector<SampledCircleDomain> members = sampledCircleDomainMembers(d, h, name == "circle_domain_beyond");
        if (name == "circle_domain_beyond") members.erase(members.begin(), members.end() - kBeyondDetectionMembers);
        for (const SampledCircleDomain& c : members) {
          try {
            doc["cases"].push_back(runCircleDomainCase(name, c));
          } catch (const std::exception& e) {
            std::cerr << name << " / " << c.family << " / " << c.surface << ": " << e.what() << "\n";
            doc["cases"].push_back({{"set", name}, {"family", c.family}, {"surface", c.surface}, {"error", e.what()}});
          }
        }
      }
  }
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
      std::cerr << "usage: bench_sampling_uncertainty [--set design|heldout|polygon|circle_domain|circle_domain_beyond|all] [--order 1|2] [--pl-exact] [--out F]\n";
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
  addCircleDomainSets(doc, set);
  if (out.empty()) {
    std::cout << doc.dump(1) << "\n";
  } else {
    std::ofstream(out) << doc.dump(1) << "\n";
  }
  return 0;
}
