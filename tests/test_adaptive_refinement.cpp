// The quadrilateral --refine-to path: adaptive refinement keeps the polyhedral surface (area, boundary, corners, each
// face inside its parent), functions carried to the refined mesh are the same functions, and the bracket reaches
// 1e-10 holding the Schwarz–Christoffel value (docs/math.md "Quadrilateral", "Rigorous bounds").

#include <gtest/gtest.h>

#include <cmath>

#include "conformod/invariants/quadrilateral.h"
#include "conformod/mesh/refinement.h"
#include "conformod/solve/lagrange_elements.h"
#include "conformod/solve/lagrange_prolongation.h"
#include "support/surfaces.h"

using namespace conformod;
using conformod::test::makeSurface;

namespace {

double faceArea(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, Eigen::Index f) {
  return 0.5 * (V.row(F(f, 1)) - V.row(F(f, 0))).cross(V.row(F(f, 2)) - V.row(F(f, 0))).norm();
}

/// The point with barycentric coordinates b[3k..3k+3) in face f of (V, F).
Eigen::Vector3d atBary(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, int f, const std::array<double, 9>& b,
                       int k) {
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  for (int j = 0; j < 3; ++j) x += b[3 * k + j] * V.row(F(f, j)).transpose();
  return x;
}

/// Rounds of the refinement the quadrilateral loop does: marked faces (every third) and graded corners.
struct Refined {
  GeneratedSurface input;
  test::Surface surface;
  std::unique_ptr<AdaptiveMesh> mesh;
  Eigen::MatrixX3d previousV;  // before the last round
  Eigen::MatrixX3i previousF;
  const Eigen::MatrixX3d& inputV() const { return surface.mesh.V; }
  const Eigen::MatrixX3i& inputF() const { return surface.mesh.F; }
};

std::unique_ptr<Refined> refinedPolygon(int rounds) {
  auto r = std::make_unique<Refined>();
  r->input = polygonQuadrilateralMesh({8, 3}, {-1, 1}, 0.5);
  r->surface = makeSurface(r->input);
  r->mesh = std::make_unique<AdaptiveMesh>(r->inputV(), r->inputF(), *r->surface.conn);
  for (int round = 0; round < rounds; ++round) {
    std::vector<char> marked(r->mesh->F().rows(), 0);
    for (std::size_t f = round; f < marked.size(); f += 3) marked[f] = 1;
    std::vector<GradedVertex> graded;
    for (int c : r->input.marked) graded.push_back({c, 4});
    r->previousV = r->mesh->V();
    r->previousF = r->mesh->F();
    EXPECT_TRUE(r->mesh->refine(marked, graded, 1'000'000));
  }
  return r;
}

/// P2 interpolant (vertex values and edge-midpoint values) of a function of the position.
template <class Fn>
Eigen::VectorXd interpolantP2(const SurfaceMesh& conn, const Eigen::MatrixX3d& V, const Fn& u) {
  Eigen::VectorXd values(lagrangeDofCount(conn, 2));
  for (int v = 0; v < conn.nVertices(); ++v) values[v] = u(V.row(v).transpose());
  for (int e = 0; e < conn.nEdges(); ++e) {
    const int h = conn.edgeHalfedge(e);
    values[conn.nVertices() + e] = u(0.5 * (V.row(conn.tailVertex(h)) + V.row(conn.tipVertex(h))).transpose());
  }
  return values;
}

}  // namespace

// In-plane refinement must leave the piecewise-flat surface as it was: every face inside its input face, the input
// faces covered exactly (areas), the boundary on the input boundary with its length, input vertices (the corners
// among them) with their ids and positions.
TEST(AdaptiveRefinement, RefinedMeshIsTheSamePolyhedralSurface) {
  const auto refined = refinedPolygon(3);
  const Refined& r = *refined;
  const Eigen::MatrixX3d& V = r.mesh->V();
  const Eigen::MatrixX3i& F = r.mesh->F();
  const FaceOrigin& origin = r.mesh->origin();
  ASSERT_GT(V.rows(), 4 * r.inputV().rows());
  EXPECT_TRUE(V.topRows(r.inputV().rows()) == r.inputV());  // bit for bit: ids and positions kept
  std::vector<double> coveredArea(r.inputF().rows(), 0.0);
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    coveredArea[origin.face[f]] += faceArea(V, F, f);
    for (int k = 0; k < 3; ++k) {
      for (int j = 0; j < 3; ++j) EXPECT_TRUE(origin.bary[f][3 * k + j] >= 0 && origin.bary[f][3 * k + j] <= 1);
      EXPECT_LT((atBary(r.inputV(), r.inputF(), origin.face[f], origin.bary[f], k) - V.row(F(f, k)).transpose()).norm(),
                1e-14);
    }
  }
  for (Eigen::Index f = 0; f < r.inputF().rows(); ++f)
    EXPECT_NEAR(coveredArea[f], faceArea(r.inputV(), r.inputF(), f), 1e-14) << "input face " << f;
  // One boundary loop, through the four corners, its vertices on the input boundary, of the input's length.
  const SurfaceMesh& conn = r.mesh->conn();
  ASSERT_EQ(conn.boundaryLoops().size(), 1u);
  auto loopLength = [](const std::vector<int>& loop, const Eigen::MatrixX3d& P) {
    double length = 0;
    for (std::size_t i = 0; i < loop.size(); ++i) length += (P.row(loop[(i + 1) % loop.size()]) - P.row(loop[i])).norm();
    return length;
  };
  EXPECT_NEAR(loopLength(conn.boundaryLoops()[0], V), loopLength(r.surface.conn->boundaryLoops()[0], r.inputV()), 1e-12);
  for (int c : r.input.marked) EXPECT_TRUE(conn.isBoundaryVertex(c)) << c;
  const auto& inputLoop = r.surface.conn->boundaryLoops()[0];
  for (int v : conn.boundaryLoops()[0]) {
    double distance = INFINITY;  // to the nearest input boundary segment
    for (std::size_t i = 0; i < inputLoop.size(); ++i) {
      const Eigen::Vector3d a = r.inputV().row(inputLoop[i]), b = r.inputV().row(inputLoop[(i + 1) % inputLoop.size()]);
      const double t = std::clamp((V.row(v).transpose() - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      distance = std::min(distance, (a + t * (b - a) - V.row(v).transpose()).norm());
    }
    EXPECT_LT(distance, 1e-14) << "boundary vertex " << v;
  }
  // The last round's step: each face inside the face of the mesh before it.
  const FaceOrigin& step = r.mesh->step();
  ASSERT_EQ(step.face.size(), static_cast<std::size_t>(F.rows()));
  for (Eigen::Index f = 0; f < F.rows(); ++f)
    for (int k = 0; k < 3; ++k)
      EXPECT_LT((atBary(r.previousV, r.previousF, step.face[f], step.bary[f], k) - V.row(F(f, k)).transpose()).norm(),
                1e-14);
}

// A P2 (P1) function carried to the refined mesh is the same function: the interpolant of a quadratic (linear)
// polynomial goes to the fine mesh's interpolant, and the energy enclosures of a function and of its prolongation
// overlap.
TEST(AdaptiveRefinement, ProlongationIsTheSameFunction) {
  const auto refined = refinedPolygon(3);
  const Refined& r = *refined;
  const SurfaceMesh before(r.previousF, static_cast<int>(r.previousV.rows()));
  const SurfaceMesh& after = r.mesh->conn();
  auto quadratic = [](const Eigen::Vector3d& x) { return x.x() * x.x() - 3 * x.x() * x.y() + 2 * x.y() + 1; };
  const Eigen::VectorXd coarse = interpolantP2(before, r.previousV, quadratic);
  const Eigen::VectorXd fine = prolongToRefinement(faceNodeValues(before, 2, coarse), 2, after, r.mesh->step());
  EXPECT_LT((fine - interpolantP2(after, r.mesh->V(), quadratic)).cwiseAbs().maxCoeff(), 1e-12);
  const Eigen::VectorXd linear = r.previousV.col(0) - 2 * r.previousV.col(1);
  const Eigen::VectorXd fineLinear = prolongToRefinement(faceNodeValues(before, 1, linear), 1, after, r.mesh->step());
  EXPECT_LT((fineLinear - (r.mesh->V().col(0) - 2 * r.mesh->V().col(1))).cwiseAbs().maxCoeff(), 1e-13);
  // Not a polynomial: the input mesh's P2 interpolant of sin x · cosh 0.3y and its prolongation onto one round of
  // refinement have the same energy on the input surface, so their rigorous enclosures overlap.
  const auto once = refinedPolygon(1);
  auto curved = [](const Eigen::Vector3d& x) { return std::sin(x.x()) * std::cosh(0.3 * x.y()); };
  const Eigen::VectorXd u = interpolantP2(*once->surface.conn, once->inputV(), curved);
  const Eigen::VectorXd v =
      prolongToRefinement(faceNodeValues(*once->surface.conn, 2, u), 2, once->mesh->conn(), once->mesh->step());
  const Interval coarseEnergy = dirichletEnergyEnclosure(*once->surface.conn, once->inputV(), 2, u);
  const ExactSurface exact{&once->inputV(), &once->inputF(), &once->mesh->origin()};
  const Interval fineEnergy = dirichletEnergyEnclosure(once->mesh->conn(), once->mesh->V(), 2, v, nullptr, &exact);
  EXPECT_LE(fineEnergy.lo, coarseEnergy.hi);
  EXPECT_LE(coarseEnergy.lo, fineEnergy.hi);
  EXPECT_LT(fineEnergy.width(), 5e-13 * fineEnergy.lo);  // measured 2.7e-13: the blocked sum's widening
}

// Issue #23: the Schwarz–Christoffel quadrilateral A = 7 + 5i to a relative width of 1e-10, the bracket holding the
// 14-digit value (its last digit's uncertainty, 5e-15, is far inside the bracket's 1.2e-10). The rounds after the
// first are solved iteratively from the previous round's solution, and the refined enclosures' rounding floor stays
// near 3.6e-13 at 840K unknowns.
TEST(AdaptiveRefinement, SchwarzChristoffelQuadrilateralToOneInTenBillion) {
  const GeneratedSurface g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.4);
  const auto s = makeSurface(g);
  QuadrilateralOptions opt;
  opt.refineTolerance = 1e-10;
  const auto r = computeQuadrilateralModule(
      s.mesh, *s.conn, resolveCorners(s.mesh, *s.conn, {g.marked[0], g.marked[1], g.marked[2], g.marked[3]}), opt);
  EXPECT_FALSE(r.refinementLimited);
  EXPECT_FALSE(r.belowRoundingFloor);
  EXPECT_LE(r.bounds.width() / r.module, 1e-10);
  EXPECT_TRUE(r.bounds.contains(1.17336589158553)) << r.bounds.lo << " " << r.bounds.hi;
  EXPECT_LT(r.roundingFloor, 1e-12);
  EXPECT_GT(r.solver.cgSolves, 0);
  // Each round's bracket lies inside the previous one's (nested P2 spaces on nested triangulations of one surface),
  // up to the rounding floor.
  for (std::size_t k = 1; k < r.refinementHistory.size(); ++k)
    EXPECT_LT(r.refinementHistory[k].relativeWidth, r.refinementHistory[k - 1].relativeWidth + 1e-12);
}

// On a refined surface the enclosure's block sums are added pairwise, so its relative width (the bracket's rounding
// floor) does not grow with the number of faces: the same smooth function enclosed on 64x the faces is as tightly
// enclosed (added in order, the 240 block sums of the fine mesh widened it by a further ~25 %).
TEST(AdaptiveRefinement, EnclosureFloorDoesNotGrowWithTheFaces) {
  const GeneratedSurface g = polygonQuadrilateralMesh({8, 3}, {-1, 1}, 0.4);
  const auto s = makeSurface(g);
  AdaptiveMesh mesh(s.mesh.V, s.mesh.F, *s.conn);
  std::vector<double> relativeWidth;
  for (int level = 1; level <= 5; ++level) {
    ASSERT_TRUE(mesh.refine(std::vector<char>(mesh.F().rows(), 1), {}, 10'000'000));
    if (level != 2 && level != 5) continue;
    const Eigen::VectorXd u = interpolantP2(mesh.conn(), mesh.V(), [](const Eigen::Vector3d& x) {
      return std::sin(x.x()) * std::cosh(x.y());  // harmonic, varying over the whole polygon
    });
    const ExactSurface exact{&s.mesh.V, &s.conn->faces(), &mesh.origin()};
    const Interval e = dirichletEnergyEnclosure(mesh.conn(), mesh.V(), 2, u, nullptr, &exact);
    relativeWidth.push_back(e.width() / e.lo);
  }
  ASSERT_EQ(relativeWidth.size(), 2u);
  EXPECT_LT(relativeWidth[1], 1.1 * relativeWidth[0]) << relativeWidth[0] << " " << relativeWidth[1];
}
