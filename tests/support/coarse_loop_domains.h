#pragma once
// Planar n-loop domains with smooth star-shaped boundary curves (circles, ellipses, lobed stars) sampled by a given
// number of vertices each, their meshes with the boundary vertices on the exact curves, and the reference hyperbolic
// boundary lengths of the smooth domain. Shared by tests/test_coarse_loop_uncertainty.cpp and
// bench/bench_coarse_loop_coverage.cpp (the coverage study of the coarse loops' hyperbolic-length uncertainty).

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "conformod/errors.h"
#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/circle_domain_estimate.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"
#include "support/exact_circle_domains.h"

namespace conformod::test {

/// A smooth star-shaped curve about `center`: r(θ) = scale · e(θ − rot) · (1 + amp cos(lobes (θ − phase))), e the
/// polar form of an ellipse of semi-axes 1 and 1/aspect.
struct StarCurve {
  Eigen::Vector2d center{0, 0};
  double scale = 1, aspect = 1, rot = 0;
  int lobes = 0;
  double amp = 0, phase = 0;
  int samples = 0;  ///< vertices on the coarse mesh
  double jitter = 0;  ///< the coarse samples' angles are moved by up to this fraction of their spacing
  unsigned jitterSeed = 0;
  std::string shape;

  double radius(double t) const {
    const double c = std::cos(t - rot), s = std::sin(t - rot) * aspect;
    return scale / std::sqrt(c * c + s * s) * (1 + amp * std::cos(lobes * (t - phase)));
  }
  double maxRadius() const { return scale * (1 + amp); }
  Eigen::Vector2d at(double t) const { return center + radius(t) * Eigen::Vector2d(std::cos(t), std::sin(t)); }
  double perimeter() const {
    double p = 0;
    for (int i = 0; i < 720; ++i) p += (at(2 * M_PI * (i + 1) / 720) - at(2 * M_PI * i / 720)).norm();
    return p;
  }
  /// Signed distance-like residual of a point: |z − center| − r(angle of z − center).
  double residual(const Eigen::Vector2d& z) const {
    const Eigen::Vector2d d = z - center;
    return d.norm() - radius(std::atan2(d.y(), d.x()));
  }
  Eigen::Vector2d project(const Eigen::Vector2d& z) const {
    const Eigen::Vector2d d = z - center;
    return at(std::atan2(d.y(), d.x()));
  }
  /// n samples at equal angles, jittered if `jittered`.
  std::vector<Eigen::Vector2d> polygon(int n, bool jittered = false) const {
    std::mt19937 rng(jitterSeed);
    std::uniform_real_distribution<double> U(-jitter, jitter);
    std::vector<Eigen::Vector2d> p;
    for (int i = 0; i < n; ++i) p.push_back(at(phase + 2 * M_PI * (i + (jittered ? U(rng) : 0.0)) / n));
    return p;
  }
};

struct Domain {
  StarCurve outer;
  std::vector<StarCurve> holes;
  double edge = 0;  ///< the coarse mesh's interior edge length
};

/// One mesh of the domain: boundary vertices moved onto their curve; `curveOf[v]` = −1 outer, k hole k, −2 interior.
struct DomainMesh {
  GeneratedSurface s;
  std::vector<int> curveOf;
};

inline DomainMesh meshDomain(const Domain& d, double spacingFactor) {
  PlanarDomain pd;
  const double edge = d.edge * spacingFactor;
  pd.outer = d.outer.polygon(std::max(12, static_cast<int>(std::ceil(d.outer.perimeter() / edge))));
  for (const StarCurve& h : d.holes)
    pd.holes.push_back(h.polygon(static_cast<int>(std::lround(h.samples / spacingFactor)), spacingFactor == 1.0));
  DomainMesh m{meshPlanarDomain(pd, edge), {}};
  const SurfaceMesh conn(m.s.F, static_cast<int>(m.s.V.rows()));
  m.curveOf.assign(m.s.V.rows(), -2);
  for (int v = 0; v < m.s.V.rows(); ++v) {
    if (!conn.isBoundaryVertex(v)) continue;
    const Eigen::Vector2d z = m.s.V.row(v).head<2>().transpose();
    int best = -1;
    double bestResidual = std::fabs(d.outer.residual(z));
    for (std::size_t k = 0; k < d.holes.size(); ++k)
      if (std::fabs(d.holes[k].residual(z)) < bestResidual) best = static_cast<int>(k), bestResidual = std::fabs(d.holes[k].residual(z));
    const Eigen::Vector2d p = best < 0 ? d.outer.project(z) : d.holes[best].project(z);
    m.s.V.row(v) << p.x(), p.y(), 0;
    m.curveOf[v] = best;
  }
  return m;
}

/// Hyperbolic length per curve (index k + 1 for hole k, 0 for the outer curve) of a mesh whose first curveOf.size()
/// vertices (internal ids) carry the curve labels (subdivisions keep the old vertices first).
inline std::vector<double> lengthsByCurve(const TriangleMesh& mesh, const std::vector<int>& curveOf, std::size_t nCurves) {
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  const Eigen::VectorXd lengths = edgeLengths(conn, mesh.V);
  HyperbolicFlowOptions options;
  std::optional<HyperbolicMetricResult> solved;
  try {
    solved = hyperbolicMetric(conn, lengths, options);
  } catch (const NumericalError&) {  // as the library: a stalled flow is retried on the intrinsic Delaunay triangulation
    options.intrinsicDelaunayStart = true;
    solved = hyperbolicMetric(conn, lengths, options);
  }
  const HyperbolicMetricResult& h = *solved;
  std::vector<double> L(nCurves, NAN);
  for (std::size_t li = 0; li < conn.boundaryLoops().size(); ++li)
    for (int v : conn.boundaryLoops()[li])
      if (v < static_cast<int>(curveOf.size())) {
        L[curveOf[v] + 1] = h.loopLengths[li];
        break;
      }
  return L;
}

/// Curve labels by internal vertex id of `mesh` (built from the arrays of `m`).
inline std::vector<int> internalCurveLabels(const TriangleMesh& mesh, const DomainMesh& m) {
  std::vector<int> curveOf(mesh.V.rows());
  for (int v = 0; v < mesh.V.rows(); ++v) curveOf[v] = m.curveOf[mesh.inputVertex[v]];
  return curveOf;
}

struct Reference {
  std::vector<double> value, uncertainty;  ///< per curve (0 the outer curve, k + 1 hole k)
  int vertices = 0;                        ///< of the finest level
};

/// The smooth domain's lengths: half the coarse spacing on exact curves, two interpolatory subdivisions, Richardson
/// with the observed order (clamped to [1, 4]); uncertainty = |extrapolated − finest|.
inline Reference referenceLengths(const Domain& d) {
  const DomainMesh m = meshDomain(d, 0.5);
  TriangleMesh mesh = triangleMeshFromArrays(m.s.V, m.s.F);
  const std::vector<int> curveOf = internalCurveLabels(mesh, m);
  const std::size_t nCurves = d.holes.size() + 1;
  std::vector<std::vector<double>> levels;
  for (int level = 0; level < 3; ++level) {
    levels.push_back(lengthsByCurve(mesh, curveOf, nCurves));
    if (level < 2) mesh = subdivideTriangleMesh(mesh);
  }
  Reference r;
  r.vertices = static_cast<int>(mesh.V.rows());
  for (std::size_t c = 0; c < nCurves; ++c) {
    const auto [value, uncertainty] = extrapolatedWithObservedOrder(levels[0][c], levels[1][c], levels[2][c]);
    r.value.push_back(value);
    r.uncertainty.push_back(uncertainty);
  }
  return r;
}

}  // namespace conformod::test
