// The cleaning's memory-saving paths give what the plain paths give: the connectivity built from the orientation's
// twins (faces flipped, boundary, polygons) is the one SurfaceMesh builds from the faces alone, and the releasing
// clean equals the const one, moving the points only when every point is the vertex of the same id.

#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "conformod/errors.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

using namespace conformod;

namespace {

/// The annulus grid as quads, every third quad listed in reverse (so orientation flips faces), one pentagon.
PolygonSoup annulusSoup(bool unreferencedPoint) {
  const int nu = 9, nv = 3;
  PolygonSoup soup;
  soup.points.resize(nu * (nv + 1) + (unreferencedPoint ? 1 : 0), 3);
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double t = 2 * M_PI * i / nu, r = 1 + 0.5 * j;
      soup.points.row(j * nu + i) << r * std::cos(t), r * std::sin(t), 0.1 * j * j;
    }
  if (unreferencedPoint) soup.points.row(nu * (nv + 1)) << 5, 5, 5;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const int a = j * nu + i, b = j * nu + (i + 1) % nu, c = b + nu, d = a + nu;
      std::vector<int> quad{a, b, c, d};
      if ((i + j) % 3 == 0) quad = {d, c, b, a};
      soup.addPolygon(quad);
    }
  return soup;
}

void expectSameConnectivity(const SurfaceMesh& a, const SurfaceMesh& b) {
  ASSERT_EQ(a.nHalfedges(), b.nHalfedges());
  ASSERT_EQ(a.nEdges(), b.nEdges());
  for (int h = 0; h < a.nHalfedges(); ++h) {
    ASSERT_EQ(a.twin(h), b.twin(h)) << h;
    ASSERT_EQ(a.edge(h), b.edge(h)) << h;
    ASSERT_EQ(a.tipVertex(h), b.tipVertex(h)) << h;
    if (a.isBoundaryHalfedge(h)) ASSERT_EQ(a.next(h), b.next(h)) << h;
  }
  for (int e = 0; e < a.nEdges(); ++e) ASSERT_EQ(a.edgeHalfedge(e), b.edgeHalfedge(e));
  for (int v = 0; v < a.nVertices(); ++v) ASSERT_EQ(a.vertexHalfedge(v), b.vertexHalfedge(v));
  EXPECT_EQ(a.boundaryLoops(), b.boundaryLoops());
  EXPECT_EQ(a.componentOfVertex(), b.componentOfVertex());
}

}  // namespace

TEST(CleanRelease, ConnectivityFromTheOrientationsTwinsIsTheOneBuiltFromTheFaces) {
  for (bool unreferenced : {false, true}) {
    std::optional<SurfaceMesh> conn;
    const TriangleMesh mesh = cleanPolygonSoup(annulusSoup(unreferenced), &conn);
    ASSERT_TRUE(conn.has_value());
    EXPECT_FALSE(mesh.repairs.empty());  // triangulated and flipped
    const SurfaceMesh fromFaces(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
    expectSameConnectivity(*conn, fromFaces);
    EXPECT_EQ(conn->boundaryLoops().size(), 2u);
    EXPECT_EQ(conn->eulerCharacteristic(), 0);
  }
}

TEST(CleanRelease, ReleasingCleanEqualsTheConstOneAndMovesOnlyIdentityPoints) {
  for (bool unreferenced : {false, true}) {
    const PolygonSoup original = annulusSoup(unreferenced);
    std::optional<SurfaceMesh> connA, connB;
    const TriangleMesh a = cleanPolygonSoup(original, &connA);
    PolygonSoup soup = original;
    const TriangleMesh b = cleanPolygonSoupReleasing(soup, &connB);
    EXPECT_EQ(a.V, b.V);
    EXPECT_EQ(a.F, b.F);
    EXPECT_EQ(a.inputVertex, b.inputVertex);
    EXPECT_EQ(a.internalVertex, b.internalVertex);
    EXPECT_EQ(a.repairs, b.repairs);
    EXPECT_EQ(a.warnings, b.warnings);
    expectSameConnectivity(*connA, *connB);
    EXPECT_EQ(soup.nPolygons(), 0u);
    EXPECT_TRUE(soup.indices.empty());
    // With an unreferenced point the mesh's vertices are not the file's points: those stay for the caller.
    if (unreferenced) EXPECT_EQ(soup.points, original.points);
    else EXPECT_EQ(soup.points.rows(), 0);
  }
}

TEST(CleanRelease, ReleasingCleanRefusesWhatTheConstOneRefuses) {
  PolygonSoup soup = annulusSoup(false);
  soup.addPolygon(std::vector<int>{0, 8, 9});  // a third face on the edge (0, 9) of quads 0 and 8
  const PolygonSoup copy = soup;
  std::string plain, releasing;
  try {
    (void)cleanPolygonSoup(copy);
  } catch (const InvalidInputError& e) {
    plain = e.what();
  }
  try {
    (void)cleanPolygonSoupReleasing(soup);
  } catch (const InvalidInputError& e) {
    releasing = e.what();
  }
  EXPECT_NE(plain.find("non-manifold edge"), std::string::npos) << plain;
  EXPECT_EQ(plain, releasing);
}
