#include "conformod/mesh/closed_surface_generators.h"

#include <cmath>
#include <limits>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/mesh/schottky_double.h"

namespace conformod {

GeneratedSurface pretzelMesh(int genus, double maxEdge, double thickness) {
  if (genus < 1 || !(maxEdge > 0)) throw InvalidRequestError("a pretzel needs genus >= 1 and a positive edge length");
  const double pi = std::numbers::pi, halfWidth = genus / 2.0 + 0.35;
  auto ring = [&](double cx, double rx, double ry, int n, bool ccw) {
    std::vector<Eigen::Vector2d> p;
    for (int k = 0; k < n; ++k) {
      const double t = 2 * pi * k / n * (ccw ? 1 : -1);
      p.emplace_back(cx + rx * std::cos(t), ry * std::sin(t));
    }
    return p;
  };
  PlanarDomain domain;
  const int nOuter = std::max(24, static_cast<int>(2 * pi * halfWidth / maxEdge));
  domain.outer = ring(0, halfWidth, 0.8, nOuter, true);
  for (int k = 0; k < genus; ++k)
    domain.holes.push_back(ring(k - (genus - 1) / 2.0, 0.22, 0.22, std::max(8, static_cast<int>(1.4 / maxEdge)), false));
  const GeneratedSurface plate = meshPlanarDomain(domain, maxEdge);
  const SurfaceMesh conn(plate.F, static_cast<int>(plate.V.rows()));
  const SchottkyDouble d = schottkyDouble(conn, edgeLengths(conn, plate.V), &plate.V);
  const SurfaceMesh split(d.F.topRows(d.F.rows() / 2), static_cast<int>(d.sourcePositions.rows()));
  // Distance of each vertex of the split plate to the nearest boundary vertex.
  std::vector<int> rim;
  for (int v = 0; v < split.nVertices(); ++v)
    if (split.isBoundaryVertex(v)) rim.push_back(v);
  GeneratedSurface s;
  s.V.resize(d.nVertices, 3);
  for (int v = 0; v < d.nVertices; ++v) {
    const Eigen::Vector3d p = d.sourcePositions.row(d.source[v]).transpose();
    double dist = std::numeric_limits<double>::infinity();
    for (int b : rim) dist = std::min(dist, (d.sourcePositions.row(b).transpose() - p).norm());
    s.V.row(v) << p.x(), p.y(), (d.mirrored[v] ? -1 : 1) * thickness * std::sqrt(dist);
  }
  s.F = d.F;
  return s;
}

}  // namespace conformod
