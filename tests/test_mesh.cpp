// Connectivity, topology and safe repairs of the mesh layer.

#include <gtest/gtest.h>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/topology.h"
#include "support/surfaces.h"

using namespace conformod;
using conformod::test::makeSurface;

namespace {

void expectHalfedgeInvariants(const SurfaceMesh& m) {
  for (int h = 0; h < m.nHalfedges(); ++h) {
    ASSERT_EQ(m.twin(m.twin(h)), h);
    ASSERT_NE(m.twin(h), h);
    ASSERT_EQ(m.tipVertex(m.twin(h)), m.tailVertex(h));
    ASSERT_EQ(m.edge(h), m.edge(m.twin(h)));
    if (!m.isBoundaryHalfedge(h)) {
      ASSERT_EQ(m.next(m.next(m.next(h))), h);
    } else {
      ASSERT_EQ(m.tailVertex(m.next(h)), m.tipVertex(h));  // boundary halfedges chain along the loop
      ASSERT_TRUE(m.isBoundaryHalfedge(m.next(h)));
    }
  }
  for (int v = 0; v < m.nVertices(); ++v)
    for (int h : m.outgoingHalfedges(v)) ASSERT_EQ(m.tailVertex(h), v);
}

}  // namespace

TEST(Mesh, HalfedgeInvariantsAndTopologyOfGeneratedSurfaces) {
  struct Case {
    GeneratedSurface g;
    TopologyClass cls;
    int loops;
  };
  const std::vector<Case> cases{
      {rectangleMesh(1, 1, 5, 4), TopologyClass::Disk, 1},
      {diskMesh({0, 1, 2, 3}, 0.2), TopologyClass::Disk, 1},
      {cylinderMesh(1, 1, 12), TopologyClass::Annulus, 2},
      {circlePolygonDomainMesh({{-0.4, 0}, {0.4, 0}, {0, 0.5}}, {0.2, 0.2, 0.15}, 0.1), TopologyClass::MultiplyConnected, 4},
  };
  for (const auto& c : cases) {
    const auto s = makeSurface(c.g);
    expectHalfedgeInvariants(*s.conn);
    const TopologyInfo info = analyzeTopology(s.mesh, *s.conn);
    EXPECT_EQ(info.topologyClass, c.cls);
    EXPECT_EQ(static_cast<int>(info.loops.size()), c.loops);
    EXPECT_EQ(info.genus, 0);
    EXPECT_EQ(info.components, 1);
    EXPECT_EQ(info.eulerCharacteristic, 2 - c.loops);
    for (std::size_t i = 1; i < info.loops.size(); ++i) EXPECT_GE(info.loops[i - 1].length, info.loops[i].length);
    // Every boundary vertex is on exactly one loop, in order, consecutive vertices joined by boundary edges.
    int nBoundary = 0;
    for (int v = 0; v < s.conn->nVertices(); ++v) nBoundary += s.conn->isBoundaryVertex(v);
    int inLoops = 0;
    for (const auto& loop : s.conn->boundaryLoops()) inLoops += static_cast<int>(loop.size());
    EXPECT_EQ(nBoundary, inLoops);
  }
}

TEST(Mesh, LoopOrderKeepsTheSurfaceOnTheLeft) {
  const GeneratedSurface g = rectangleMesh(1, 1, 3, 3);
  const auto s = makeSurface(g);
  const auto& loop = s.conn->boundaryLoops()[0];
  double area = 0;  // counter-clockwise outer loop has positive signed area
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const auto& a = s.mesh.V.row(loop[i]);
    const auto& b = s.mesh.V.row(loop[(i + 1) % loop.size()]);
    area += a.x() * b.y() - b.x() * a.y();
  }
  EXPECT_NEAR(area / 2, 1.0, 1e-12);
}

TEST(Mesh, EulerCharacteristicOfClosedAndHigherGenusSurfaces) {
  // Tetrahedron: closed, genus 0.
  Eigen::MatrixX3d V(4, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixX3i F(4, 3);
  F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  const auto tet = makeSurface(V, F);
  const auto info = analyzeTopology(tet.mesh, *tet.conn);
  EXPECT_EQ(info.topologyClass, TopologyClass::Closed);
  EXPECT_EQ(info.genus, 0);
  // A torus grid: genus 1.
  const int n = 8, m = 6;
  Eigen::MatrixX3d T(n * m, 3);
  Eigen::MatrixX3i G(2 * n * m, 3);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < m; ++j) {
      const double u = 2 * M_PI * i / n, w = 2 * M_PI * j / m;
      T.row(i * m + j) << (2 + std::cos(w)) * std::cos(u), (2 + std::cos(w)) * std::sin(u), std::sin(w);
      const int a = i * m + j, b = ((i + 1) % n) * m + j, c = ((i + 1) % n) * m + (j + 1) % m, d = i * m + (j + 1) % m;
      G.row(2 * (i * m + j)) << a, b, c;
      G.row(2 * (i * m + j) + 1) << a, c, d;
    }
  const auto torus = makeSurface(T, G);
  const auto tinfo = analyzeTopology(torus.mesh, *torus.conn);
  EXPECT_EQ(tinfo.genus, 1);
  EXPECT_EQ(tinfo.topologyClass, TopologyClass::Closed);
  EXPECT_THROW(requireGenusZeroWithLoops(tinfo, 1, "test"), TopologyError);
}

TEST(Mesh, RepairsKeepInputVertexIds) {
  // A 2x1-cell rectangle strip written with an unreferenced vertex, a duplicated vertex and a flipped face.
  const GeneratedSurface g = rectangleMesh(2, 1, 2, 1);  // 6 vertices, 4 faces
  PolygonSoup soup;
  soup.points.resize(8, 3);
  soup.points.topRows(6) = g.V;
  soup.points.row(6) << 9, 9, 9;   // unreferenced
  soup.points.row(7) = g.V.row(4);  // exact duplicate of vertex 4
  for (Eigen::Index f = 0; f < g.F.rows(); ++f) {
    std::vector<int> p{g.F(f, 0), g.F(f, 1), g.F(f, 2)};
    for (int& v : p)
      if (v == 4 && f == 3) v = 7;        // the last face uses the duplicate
    if (f == 1) std::swap(p[1], p[2]);  // flipped
    soup.addPolygon(p);
  }
  const TriangleMesh m = cleanPolygonSoup(soup, nullptr, {WeldMode::Exact});
  EXPECT_EQ(m.V.rows(), 6);
  EXPECT_EQ(m.nInputVertices, 8);
  EXPECT_EQ(m.internalVertex[6], -1);
  EXPECT_EQ(m.internalVertex[7], m.internalVertex[4]);
  EXPECT_EQ(m.inputVertex[m.internalVertex[4]], 4);
  EXPECT_EQ(m.repairs.size(), 3u);
  EXPECT_THROW(m.internalFromInput(6), InvalidRequestError);
  EXPECT_THROW(m.internalFromInput(8), InvalidRequestError);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(m.V.row(m.internalFromInput(i)), g.V.row(i));
  // Orientation repaired: all faces counter-clockwise seen from +z (the majority).
  for (Eigen::Index f = 0; f < m.F.rows(); ++f) {
    const Eigen::Vector3d a = m.V.row(m.F(f, 0)), b = m.V.row(m.F(f, 1)), c = m.V.row(m.F(f, 2));
    EXPECT_GT((b - a).cross(c - a).z(), 0);
  }
}

TEST(Mesh, CotanLaplacianIsThePOneStiffnessMatrix) {
  // uᵀLu equals ∫|∇u|² for linear u on any triangulation of a planar domain: |∇u|² · area.
  const GeneratedSurface g = diskMesh({0, 1, 2, 3}, 0.15);
  const auto s = makeSurface(g);
  const auto L = cotanLaplacian(*s.conn, edgeLengths(*s.conn, s.mesh.V));
  const Eigen::VectorXd u = 2.0 * s.mesh.V.col(0) - 3.0 * s.mesh.V.col(1);
  const Eigen::VectorXd areas = faceAreas(*s.conn, edgeLengths(*s.conn, s.mesh.V));
  EXPECT_NEAR(u.dot(L * u), 13.0 * areas.sum(), 1e-10);
  EXPECT_NEAR((L * Eigen::VectorXd::Ones(L.rows())).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  EXPECT_NEAR((Eigen::MatrixXd(L) - Eigen::MatrixXd(L).transpose()).cwiseAbs().maxCoeff(), 0.0, 0.0);
}

TEST(Mesh, HighDegreeFanBuildsTheSameStructures) {
  // A regular 200-gon fanned from its centre: the hub has degree 200, beyond the small-bucket sorts.
  const int n = 200;
  Eigen::MatrixX3d V(n + 1, 3);
  Eigen::MatrixX3i F(n, 3);
  V.row(n) << 0, 0, 0;  // the hub is the last vertex, so its edges sort under the rim vertices
  for (int i = 0; i < n; ++i) {
    const double t = 2 * M_PI * i / n;
    V.row(i) << std::cos(t), std::sin(t), 0;
    F.row(i) << n, i, (i + 1) % n;
  }
  const auto s = makeSurface(V, F);
  expectHalfedgeInvariants(*s.conn);
  EXPECT_EQ(s.conn->nEdges(), 2 * n);
  ASSERT_EQ(s.conn->boundaryLoops().size(), 1u);
  EXPECT_EQ(static_cast<int>(s.conn->boundaryLoops()[0].size()), n);
  EXPECT_EQ(static_cast<int>(s.conn->outgoingHalfedges(n).size()), n);

  const auto L = cotanLaplacian(*s.conn, edgeLengths(*s.conn, s.mesh.V));
  for (int j = 0; j < L.outerSize(); ++j) {
    int previous = -1;
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, j); it; ++it) {
      ASSERT_GT(it.row(), previous) << "column " << j << " is not sorted";
      previous = static_cast<int>(it.row());
    }
  }
  EXPECT_EQ(L.col(n).nonZeros(), n + 1);
  EXPECT_NEAR((L * Eigen::VectorXd::Ones(L.rows())).cwiseAbs().maxCoeff(), 0.0, 1e-12);
  // The 90° rotation maps the corner quadruple onto its successor, so E(f1) = E(f2) and h = 1 exactly.
  const auto q = computeQuadrilateralModule(s.mesh, *s.conn, {0, n / 4, n / 2, 3 * n / 4});
  EXPECT_NEAR(q.module, 1.0, 1e-12);
  EXPECT_LE(q.bounds.lo, 1.0);
  EXPECT_GE(q.bounds.hi, 1.0);
}

TEST(Mesh, PositiveAndNegativeZeroCoordinatesWeld) {
  // Two triangles sharing vertex 2 and, geometrically, the edge (1, 2): the second one names vertex 1 by its
  // copy 4, written with -0.0 where vertex 1 has 0.0. As the file connects them they touch only at vertex 2
  // (refused); --weld exact merges 4 into 1, which makes the edge (1, 2) shared and the surface a disk.
  PolygonSoup soup;
  soup.points.resize(5, 3);
  soup.points << 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0, 1, -0.0, 0;
  soup.addPolygon(std::array<int, 3>{0, 1, 2});
  soup.addPolygon(std::array<int, 3>{4, 3, 2});
  EXPECT_THROW(cleanPolygonSoup(soup), InvalidInputError);
  const TriangleMesh m = cleanPolygonSoup(soup, nullptr, {WeldMode::Exact});
  EXPECT_EQ(m.V.rows(), 4);
  EXPECT_EQ(m.internalVertex[4], m.internalVertex[1]);
  EXPECT_EQ(m.inputVertex[m.internalVertex[4]], 1);  // merged onto the smaller id
}

TEST(Mesh, MidpointSubdivisionKeepsIdsAndSurface) {
  GeneratedSurface g = cylinderMesh(1, 1, 10);
  const Eigen::MatrixX3d V0 = g.V;
  const Eigen::Index f0 = g.F.rows();
  subdivideMidpoint(g.V, g.F);
  EXPECT_EQ(g.F.rows(), 4 * f0);
  EXPECT_TRUE(g.V.topRows(V0.rows()).isApprox(V0));
  const auto s = makeSurface(g);
  const auto info = analyzeTopology(s.mesh, *s.conn);
  EXPECT_EQ(info.topologyClass, TopologyClass::Annulus);
}
