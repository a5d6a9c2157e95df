// Hyperbolic metrics with geodesic boundary beyond genus 0: a genus-1 surface with three loops made exactly from
// the pillowcase pair of pants by a cyclic triple cover (docs/math.md "Hyperbolic lengths").

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/geometry/hyperbolic_flow.h"
#include "conformod/mesh/generators.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/cut_forms.h"
#include "support/hyperbolic_surfaces.h"
#include "support/planar_covers.h"

using namespace conformod;

namespace {

/// The cyclic triple cover of a pair of pants in which every boundary loop lifts to one loop (monodromy 1 around
/// loops 0 and 1, hence −2 ≡ 1 around loop 2): χ = −3, three loops, genus 1. Cut along a path from loop 2 to each
/// of the others; a corner on the shifted side of the cuts is on sheet k + (its shifts) of face copy k.
struct Cover {
  std::unique_ptr<SurfaceMesh> conn;
  Eigen::VectorXd lengths;
};

Cover tripleCover(const SurfaceMesh& conn, const Eigen::VectorXd& lengths) {
  const std::vector<char> s0 = cutShifts(conn, test::interiorPathBetweenLoops(conn, 2, 0), false),
                          s1 = cutShifts(conn, test::interiorPathBetweenLoops(conn, 2, 1), false);
  const int nF = conn.nFaces(), nV = conn.nVertices();
  Eigen::MatrixX3i F(3 * nF, 3);
  for (int k = 0; k < 3; ++k)
    for (int f = 0; f < nF; ++f)
      for (int j = 0; j < 3; ++j) {
        const int h = 3 * f + j;
        F(k * nF + f, j) = ((k + s0[h] + s1[h]) % 3) * nV + conn.faces()(f, j);
      }
  Cover c;
  c.conn = std::make_unique<SurfaceMesh>(F, 3 * nV);
  c.lengths.resize(c.conn->nEdges());
  for (int h = 0; h < c.conn->nInteriorHalfedges(); ++h) c.lengths[c.conn->edge(h)] = lengths[conn.edge(h % (3 * nF))];
  return c;
}

TEST(BorderedHyperbolicMetric, TripleCoverOfThePillowcaseIsAGenusOneSurfaceWithTheLiftedGeodesics) {
  // The lifted reference lengths are a vertex scaling of the lifted hyperbolic metric, which solves the flow's
  // equations on the cover (angle sums lift); the solution is unique, so the boundary geodesics are the lifts:
  // 3·(2a, 2b, 2c) exactly, at every mesh size (the pants' are exact at every size).
  for (int m : {4, 8}) {
    const PillowcasePants p = pillowcasePants(0.5, 1.0, 1.5, m);
    const Cover c = tripleCover(p.conn, p.lengths);
    ASSERT_EQ(c.conn->boundaryLoops().size(), 3u);
    ASSERT_EQ(c.conn->eulerCharacteristic(), -3);  // genus 1
    const HyperbolicMetricResult r = hyperbolicMetric(*c.conn, c.lengths);
    std::vector<double> lengths = r.loopLengths, exact(p.exactLengths.begin(), p.exactLengths.end());
    std::sort(lengths.begin(), lengths.end());
    std::sort(exact.begin(), exact.end());
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(lengths[k], 3 * exact[k], 1e-9) << "m " << m << " loop " << k;
    EXPECT_NEAR(r.area, 6 * std::numbers::pi, 1e-9);  // −2πχ
    EXPECT_LT(r.maxGeodesicCurvature, 1e-10);
    EXPECT_EQ(r.stats.degenerateTriangles, 0);
  }
}

TEST(BorderedHyperbolicMetric, AnnuliAndDisksAreRefused) {
  const GeneratedSurface annulus = circlePolygonDomainMesh({{0.2, 0.1}}, {0.3}, 0.2);
  const SurfaceMesh conn(annulus.F, static_cast<int>(annulus.V.rows()));
  EXPECT_THROW(hyperbolicMetric(conn, edgeLengths(conn, annulus.V)), TopologyError);
  const GeneratedSurface disk = rectangleMesh(1, 1, 4, 4);
  const SurfaceMesh diskConn(disk.F, static_cast<int>(disk.V.rows()));
  EXPECT_THROW(hyperbolicMetric(diskConn, edgeLengths(diskConn, disk.V)), TopologyError);
}

}  // namespace
