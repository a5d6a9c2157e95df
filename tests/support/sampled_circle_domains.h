#pragma once
// Generated circle-domain meshes as the retrieval benchmark makes them (bench/retrieval_benchmark.py: the mesher's
// circle domains, midpoint subdivisions, 3D inversions, stereographic lifts, disk automorphisms, planar inversions
// that make a hole the outer loop), with the exact invariants of the smooth domain for the loop roles a run chose.
// Shared by tests/test_sampling_uncertainty.cpp (a small fixed set) and bench/bench_sampling_uncertainty.cpp (the
// "circle_domain" sets of the coverage study, docs/sampling-uncertainty.md).

#include <Eigen/Core>
#include <string>
#include <vector>

#include "support/exact_circle_domains.h"
#include "support/sampled_surfaces.h"

namespace conformod::test {

/// One mesh of a circle domain: `planar` is the generated planar mesh (possibly midpoint-subdivided) whose vertex
/// positions name each loop's circle; V the positions the module is computed on (a conformal image of `planar`).
struct SampledCircleDomain {
  std::string family, surface;
  double maxEdge = 0;
  CircleDomainSpec domain;
  GeneratedSurface planar;
  Eigen::MatrixX3d V;
};

/// The retrieval benchmark's six 3-loop domains, then its six face-like 4-loop domains (eyes (∓ex, ey) of radius er,
/// mouth (0, my) of radius mr).
inline std::vector<CircleDomainSpec> retrievalCircleDomains() {
  std::vector<CircleDomainSpec> out = {{{{0.4, 0.0}, {-0.4, 0.1}}, {0.2, 0.15}},    {{{0.3, 0.3}, {-0.3, -0.3}}, {0.15, 0.15}},
                                       {{{0.5, 0.0}, {-0.2, 0.0}}, {0.1, 0.3}},     {{{0.0, 0.5}, {0.0, -0.4}}, {0.25, 0.1}},
                                       {{{0.45, -0.2}, {-0.35, 0.35}}, {0.2, 0.25}}, {{{0.1, 0.55}, {0.2, -0.45}}, {0.12, 0.2}}};
  const double faces[6][5] = {{0.35, 0.3, 0.15, -0.4, 0.2},  {0.3, 0.35, 0.12, -0.35, 0.25}, {0.4, 0.2, 0.1, -0.45, 0.15},
                              {0.25, 0.4, 0.15, -0.3, 0.18}, {0.45, 0.1, 0.13, -0.5, 0.12},  {0.3, 0.45, 0.1, -0.2, 0.3}};
  for (const auto& [ex, ey, er, my, mr] : faces)
    out.push_back({{{-ex, ey}, {ex, ey}, {0.0, my}}, {er, er, mr}});
  return out;
}

/// The benchmark's 3D inversion: in a sphere of radius `factor` · diag centred at `offset` · diag beyond the bounding
/// box's max corner.
inline Eigen::MatrixX3d benchmarkInversion(const Eigen::MatrixX3d& V) { return invertOutside(V, {0.4, 0.2, 0.6}, 1.0); }

/// How many members `beyondDetection` adds at the end of sampledCircleDomainMembers.
constexpr int kBeyondDetectionMembers = 4;

/// The members of one domain at one edge length. `beyondDetection` adds the cases the sampling uncertainty cannot
/// see (docs/sampling-uncertainty.md): a midpoint subdivision bent afterwards by a 3D inversion or a univalent map,
/// and the inscribed polygons' mesh (circlePolygonDomainMesh) as meshed and inverted.
inline std::vector<SampledCircleDomain> sampledCircleDomainMembers(const CircleDomainSpec& d, double maxEdge,
                                                                   bool beyondDetection) {
  const std::string name = std::to_string(d.centers.size() + 1) + " loops, h " + std::to_string(maxEdge).substr(0, 5);
  const GeneratedSurface generated = circleDomainMesh(d.centers, d.radii, maxEdge);
  GeneratedSurface subdivided = generated;
  subdivideMidpoint(subdivided.V, subdivided.F);
  const Complex a(0.3, 0.2), p = holePoint(d, 0);
  const PlaneMap automorphism = [a](Complex z) { return (z - a) / (1.0 - std::conj(a) * z); };
  const PlaneMap holeOuter = [p](Complex z) { return 0.1 / (z - p); };
  const PlaneMap univalent = [](Complex z) { return z + 0.35 * z * z; };
  Eigen::MatrixX3d imageSubdivided = planarImage(generated.V, univalent);
  Eigen::MatrixX3i imageFaces = generated.F;
  subdivideMidpoint(imageSubdivided, imageFaces);  // the same numbering as `subdivided`: it depends on F only
  std::vector<SampledCircleDomain> out = {
      {"as generated", name, maxEdge, d, generated, generated.V},
      {"midpoint subdivided", name, maxEdge, d, subdivided, rigidMotion(subdivided.V, 7.0)},
      {"3D inversion", name, maxEdge, d, generated, benchmarkInversion(generated.V)},
      {"stereographic lift", name, maxEdge, d, generated, liftToSphere(generated.V, 0.8)},
      {"disk automorphism", name, maxEdge, d, generated, planarImage(generated.V, automorphism)},
      {"inversion: hole 1 outer", name, maxEdge, d, generated, planarImage(generated.V, holeOuter)},
      {"z + 0.35z^2", name, maxEdge, d, generated, planarImage(generated.V, univalent)},
      {"z + 0.35z^2, then midpoint subdivided", name, maxEdge, d, subdivided, imageSubdivided},
  };
  if (beyondDetection) {
    const GeneratedSurface chords = circlePolygonDomainMesh(d.centers, d.radii, maxEdge);
    out.push_back({"midpoint subdivided, then 3D inversion", name, maxEdge, d, subdivided, benchmarkInversion(subdivided.V)});
    out.push_back({"midpoint subdivided, then z + 0.35z^2", name, maxEdge, d, subdivided, planarImage(subdivided.V, univalent)});
    out.push_back({"inscribed polygons (chord points)", name, maxEdge, d, chords, chords.V});
    out.push_back({"inscribed polygons, 3D inversion", name, maxEdge, d, chords, benchmarkInversion(chords.V)});
  }
  return out;
}

}  // namespace conformod::test
