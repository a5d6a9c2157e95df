// The iterative solver of the finite-element harmonic problems (conjugate gradient + smoothed-aggregation multigrid,
// two-level for P2): its functions against the Cholesky solution, brackets against exact moduli, and the iteration
// count staying flat under refinement (what a working preconditioner does and a broken one does not).

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <nlohmann/json.hpp>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/solve/algebraic_multigrid.h"
#include "conformod/solve/iterative_harmonic.h"
#include "conformod/solve/lagrange_elements.h"
#include "conformod/solve/sparse_cholesky.h"
#include "support/surfaces.h"
#include "support/test_support.h"

using namespace conformod;
using conformod::test::makeSurface;

namespace {

QuadrilateralResult quadrilateral(const test::Surface& s, const std::vector<int>& marked, int order, LinearSolver solver) {
  QuadrilateralOptions o;
  o.order = order;
  o.solver = solver;
  return computeQuadrilateralModule(s.mesh, *s.conn, {marked[0], marked[1], marked[2], marked[3]}, o);
}

// Schwarz–Christoffel polygon A = 7+5i, B = −1+2i (docs/math.md "Quadrilateral"): h = 1.17336589158553.
TEST(IterativeHarmonic, QuadrilateralMatchesCholeskyAndBracketsThePublishedModule) {
  const GeneratedSurface g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.25);
  const auto s = makeSurface(g);
  for (int order : {1, 2}) {
    const QuadrilateralResult direct = quadrilateral(s, g.marked, order, LinearSolver::Direct);
    const QuadrilateralResult cg = quadrilateral(s, g.marked, order, LinearSolver::Iterative);
    EXPECT_EQ(direct.solver.cgSolves, 0);
    EXPECT_EQ(cg.solver.cgSolves, 2);
    EXPECT_EQ(cg.solver.factorCount, 0);
    // The Cholesky functions are the discrete minimisers (to rounding): the iterates' energies are not below them,
    // and exceed them by about the stopping tolerance (1e-10 relative; measured ≤ 3e-11).
    for (auto [e, ref] : {std::pair{cg.energyF1Bounds, direct.energyF1Bounds}, {cg.energyF2Bounds, direct.energyF2Bounds}}) {
      EXPECT_GE(e.hi, ref.lo) << "order " << order;
      EXPECT_LE(e.lo, ref.hi * (1 + 1e-9)) << "order " << order;
    }
    EXPECT_LE(cg.solver.cgRelativeEnergyExcess, 1e-10);
    EXPECT_LE(cg.bounds.lo, 1.17336589158553) << "order " << order;
    EXPECT_GE(cg.bounds.hi, 1.17336589158553) << "order " << order;
    EXPECT_NEAR(cg.module, direct.module, 1e-9 * direct.module);
    // The boundary data hold exactly: f1 = 0 at p1, p2 and 1 at p3, p4.
    EXPECT_EQ(cg.f1[g.marked[0]], 0.0);
    EXPECT_EQ(cg.f1[g.marked[2]], 1.0);
  }
}

// The preconditioner's point: iterations barely grow with the mesh (P1 multigrid; P2 two-level over P1). Measured
// per 4x vertices: P1 25 -> 28, P2 50 -> 62; an unpreconditioned or Jacobi-preconditioned CG doubles (~1/h).
TEST(IterativeHarmonic, IterationsStayFlatUnderRefinement) {
  const GeneratedSurface g = polygonQuadrilateralMesh({8, 3}, {-1, 1}, 0.24);
  for (int order : {1, 2}) {
    std::vector<int> iterations;
    Eigen::MatrixX3d V = g.V;
    Eigen::MatrixX3i F = g.F;
    subdivideMidpoint(V, F);  // from ~5K vertices, where multigrid has levels below the finest
    subdivideMidpoint(V, F);
    for (int level = 0; level < 2; ++level) {
      const auto s = makeSurface(V, F);
      const QuadrilateralResult cg = quadrilateral(s, g.marked, order, LinearSolver::Iterative);
      iterations.push_back(cg.solver.cgIterations);
      EXPECT_GE(cg.solver.multigridLevels, 2);
      EXPECT_LE(cg.bounds.lo, 0.71853428024898);
      EXPECT_GE(cg.bounds.hi, 0.71853428024898);
      if (level == 0) subdivideMidpoint(V, F);
    }
    EXPECT_LE(iterations[1], 1.4 * iterations[0]) << "order " << order << ": " << iterations[0] << ", " << iterations[1];
  }
}

// Annulus: f (Dirichlet on both loops) and the cut problem g (shifts, one pinned dof, the shifts' own energy in
// the stopping rule) against Cholesky on a cone frustum.
TEST(IterativeHarmonic, AnnulusMatchesCholeskyOnAFrustum) {
  const GeneratedSurface g = coneFrustumMesh(1.0, 2.0, 1.5, 48);
  const auto s = makeSurface(g);
  for (int order : {1, 2}) {
    AnnulusOptions o;
    o.order = order;
    o.solver = LinearSolver::Direct;
    const AnnulusResult direct = computeAnnulusModule(s.mesh, *s.conn, o);
    o.solver = LinearSolver::Iterative;
    const AnnulusResult cg = computeAnnulusModule(s.mesh, *s.conn, o);
    EXPECT_EQ(cg.solver.cgSolves, 2);
    for (auto [e, ref] : {std::pair{cg.energyFBounds, direct.energyFBounds}, {cg.energyGBounds, direct.energyGBounds}}) {
      EXPECT_GE(e.hi, ref.lo) << "order " << order;
      EXPECT_LE(e.lo, ref.hi * (1 + 1e-9)) << "order " << order;
    }
    EXPECT_NEAR(cg.module, direct.module, 1e-9);
    EXPECT_LE(cg.bounds.lo, direct.bounds.hi);
    EXPECT_GE(cg.bounds.hi, direct.bounds.lo);
  }
}

/// A disk made of one fan: centre vertex 0 and d rim vertices 1..d on the unit circle, d triangles (0, k, k + 1).
test::Surface fanDisk(int d) {
  Eigen::MatrixX3d V = Eigen::MatrixX3d::Zero(d + 1, 3);
  Eigen::MatrixX3i F(d, 3);
  for (int k = 0; k < d; ++k) {
    const double t = 2 * M_PI * k / d;
    V.row(k + 1) << std::cos(t), std::sin(t), 0;
    F.row(k) << 0, k + 1, (k + 1) % d + 1;
  }
  return makeSurface(V, F);
}

/// The P1 matrix of `s` with the rows and columns of `fixed` vertices replaced by the identity (as the solver's).
Eigen::SparseMatrix<double> dirichletLaplacian(const test::Surface& s, const std::function<bool(Eigen::Index)>& fixed) {
  Eigen::SparseMatrix<double> L = cotanLaplacian(*s.conn, edgeLengths(*s.conn, s.mesh.V));
  for (Eigen::Index j = 0; j < L.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L, j); it; ++it)
      if (fixed(it.row()) || fixed(j)) it.valueRef() = it.row() == j ? 1.0 : 0.0;
  L.prune(0.0);
  return L;
}

// Ordinary meshes (the real scans, and generated ones) have no prolongator row that meets 32 aggregates: their
// multigrid is the plain smoothed aggregation, so their iterates and brackets are what they were before the cap.
TEST(IterativeHarmonic, OrdinaryMeshesKeepEverySmoothedProlongatorRow) {
  REQUIRE_MESH_DIR();
  for (const char* file : {"disk_face_bff.obj", "disk_brain_cortex_choi.obj", "annulus_face_sophie_mouth_choi.obj"}) {
    const TriangleMesh mesh = loadTriangleMesh(test::meshPath(file));
    const auto s = makeSurface(mesh.V, mesh.F);
    const SmoothedAggregationMultigrid multigrid(dirichletLaplacian(s, [&](Eigen::Index v) { return v % 97 == 0; }));
    EXPECT_GE(multigrid.levels(), 2) << file;
    EXPECT_EQ(multigrid.unsmoothedRows(), 0) << file;
  }
}

// A hub of degree d: the multigrid set-up stores O(d) nonzeros, not the dense (d/3)² block a smoothed prolongator
// row of d/3 aggregates gives the Galerkin product (quadratic in d before). Dirichlet on a quarter of the rim.
TEST(IterativeHarmonic, MultigridSetUpIsLinearAroundAHubVertex) {
  std::vector<double> perNonZero;
  for (int d : {2000, 8000, 32000}) {
    const auto s = fanDisk(d);
    const Eigen::SparseMatrix<double> L = dirichletLaplacian(s, [d](Eigen::Index v) { return v >= 1 && v <= d / 4; });
    const SmoothedAggregationMultigrid multigrid(L);
    EXPECT_GE(multigrid.unsmoothedRows(), 1) << d;  // the hub's
    perNonZero.push_back(static_cast<double>(multigrid.storedNonZeros()) / static_cast<double>(L.nonZeros()));
    EXPECT_GE(multigrid.levels(), 2) << d;
  }
  // Measured 1.57, 1.66, 1.72 (one more level per ×4 in d, each ~3x smaller); a quadratic set-up gives ×4 per ×4.
  for (double r : perNonZero) EXPECT_LT(r, 2.0);
  EXPECT_LT(perNonZero[2], 1.2 * perNonZero[0]) << perNonZero[0] << " " << perNonZero[1] << " " << perNonZero[2];
}

// The fan with corners at the rim's quarter points: the rotation by 90° maps the polygon onto itself and swaps
// the pairs of opposite sides, so its module is 1/h = h: exactly 1. Both solvers bracket it and agree.
TEST(IterativeHarmonic, FanAroundAHubVertexBracketsTheExactModule) {
  const int d = 20000;
  const auto s = fanDisk(d);
  const std::vector<int> marked = {1, 1 + d / 4, 1 + d / 2, 1 + 3 * d / 4};
  const QuadrilateralResult cg = quadrilateral(s, marked, 1, LinearSolver::Iterative);
  const QuadrilateralResult direct = quadrilateral(s, marked, 1, LinearSolver::Direct);
  EXPECT_EQ(cg.solver.cgSolves, 2);
  EXPECT_LE(cg.bounds.lo, 1.0);
  EXPECT_GE(cg.bounds.hi, 1.0);
  EXPECT_NEAR(cg.module, direct.module, 1e-9 * direct.module);
}

// P2 on the fan: the edge bubbles of consecutive spokes form a ring of d unknowns coupled ~d/2π (a one-dimensional
// Laplacian), which the Jacobi part of the two-level preconditioner alone takes ~d iterations to resolve (it stopped
// at the 2000-iteration cap of each solve at d = 5,000 and 20,000, the bracket left wide). With multigrid on the strongly coupled bubbles the
// iterations stay flat in d (measured 62 and 71 for both solves at d = 5,000 and 20,000; 1.1× for 4× the size), the solve reaches its
// energy tolerance, and it agrees with Cholesky to that tolerance.
TEST(IterativeHarmonic, P2OnAFanConvergesAsOnOrdinaryMeshes) {
  std::vector<int> iterations;
  for (int d : {5000, 20000}) {
    const auto s = fanDisk(d);
    const std::vector<int> marked = {1, 1 + d / 4, 1 + d / 2, 1 + 3 * d / 4};
    const QuadrilateralResult cg = quadrilateral(s, marked, 2, LinearSolver::Iterative);
    const QuadrilateralResult direct = quadrilateral(s, marked, 2, LinearSolver::Direct);
    EXPECT_EQ(cg.solver.cgSolves, 2);
    EXPECT_LE(cg.solver.cgRelativeEnergyExcess, 1e-10) << d;
    EXPECT_LE(cg.bounds.lo, 1.0);
    EXPECT_GE(cg.bounds.hi, 1.0);
    EXPECT_NEAR(cg.module, direct.module, 1e-9 * direct.module) << d;
    iterations.push_back(cg.solver.cgIterations);
  }
  EXPECT_LE(iterations[0], 100);
  EXPECT_LE(iterations[1], 1.25 * iterations[0]);
}

// Auto's memory estimate. The nonzeros counted from the mesh are the assembled matrix's (a miscount would let auto
// assemble a matrix it meant to refuse, or refuse one that fits), on a polygon, an annulus (boundary edges on two
// loops) and a fan (a hub row of 3d entries). The estimate is at least the matrices plus a factor the size of their
// lower triangle, and it decides: within a budget above it Cholesky on the whole matrix, below it not (`iterative()`:
// the iterative solver, or at P2 per problem the free-dof Cholesky where that fits, AutoSolvesAFanOnItsFreeDofs...).
TEST(IterativeHarmonic, AutoChoosesByTheEstimatedDirectMemory) {
  const GeneratedSurface polygon = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.1);
  const GeneratedSurface ring = coneFrustumMesh(1.0, 2.0, 1.5, 48);
  for (const auto& s : {makeSurface(polygon), makeSurface(ring), fanDisk(3000)})
    for (int order : {1, 2}) {
      const Eigen::VectorXd l = edgeLengths(*s.conn, s.mesh.V);
      const double nonZeros = static_cast<double>(lagrangeStiffness(*s.conn, l, order).nonZeros());
      EXPECT_EQ(lagrangeStiffnessNonZeros(*s.conn, order), nonZeros) << order;
      const double dofs = lagrangeDofCount(*s.conn, order);
      const double atLeast = 30 * nonZeros + 40 * dofs + 6 * (nonZeros + dofs);
      const LagrangeHarmonicSolver roomy(*s.conn, l, order, LinearSolver::Auto, {}, 1e12);
      EXPECT_FALSE(roomy.iterative());
      const double estimate = roomy.stats().directMemoryEstimate;
      EXPECT_GE(estimate, atLeast) << order;
      EXPECT_LT(estimate, 4 * atLeast) << order;  // these meshes factor with little fill
      EXPECT_FALSE(LagrangeHarmonicSolver(*s.conn, l, order, LinearSolver::Auto, {}, estimate).iterative());
      EXPECT_TRUE(LagrangeHarmonicSolver(*s.conn, l, order, LinearSolver::Auto, {}, 0.999 * estimate).iterative());
      EXPECT_TRUE(LagrangeHarmonicSolver(*s.conn, l, order, LinearSolver::Auto, {}, 0.999 * atLeast).iterative());
      EXPECT_FALSE(LagrangeHarmonicSolver(*s.conn, l, order, LinearSolver::Direct, {}, 0).iterative());
    }
}

/// The fan's first quadrilateral problem (0 on the rim arc p1 → p2, 1 on p3 → p4, corners at the quarter points),
/// extended to the dofs of `order`.
void fanProblem(const test::Surface& s, int d, int order, std::vector<char>& fixed, Eigen::VectorXd& values) {
  fixed.assign(d + 1, 0);
  values = Eigen::VectorXd::Zero(d + 1);
  for (int k = 0; k <= d / 4; ++k) fixed[1 + k] = 1;
  for (int k = d / 2; k <= 3 * d / 4; ++k) fixed[1 + k] = 1, values[1 + k] = 1;
  extendDirichletData(*s.conn, order, fixed, values);
}

// The free-dof block's nonzeros counted from the mesh are the assembled block's (the count decides whether auto
// assembles it at all), and its lower-triangle assembly is the lower triangle of the whole block, bit for bit.
TEST(IterativeHarmonic, FreeDofBlockCountedAndAssembledAsItsLowerTriangle) {
  const GeneratedSurface polygon = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.2);
  const GeneratedSurface ring = coneFrustumMesh(1.0, 2.0, 1.5, 32);
  for (const auto& s : {makeSurface(polygon), makeSurface(ring), fanDisk(400)})
    for (int order : {1, 2}) {
      const Eigen::VectorXd l = edgeLengths(*s.conn, s.mesh.V);
      const int n = lagrangeDofCount(*s.conn, order);
      std::vector<char> fixed(n, 0);
      for (int d = 0; d < n; d += 3) fixed[d] = 1;  // every third dof: blocks cut across faces and edges
      std::vector<int> blockOf(n, -1);
      int m = 0;
      for (int d = 0; d < n; ++d)
        if (!fixed[d]) blockOf[d] = m++;
      const Eigen::SparseMatrix<double> whole = lagrangeStiffnessBlock(*s.conn, l, order, blockOf, m);
      const Eigen::SparseMatrix<double> lower = lagrangeStiffnessBlock(*s.conn, l, order, blockOf, m, true);
      const Eigen::SparseMatrix<double> expected = whole.triangularView<Eigen::Lower>();
      EXPECT_EQ(lagrangeLowerNonZeros(*s.conn, order, fixed), static_cast<double>(lower.nonZeros())) << order;
      EXPECT_EQ(lower.nonZeros(), expected.nonZeros()) << order;
      EXPECT_EQ((lower - expected).norm(), 0.0) << order;
      EXPECT_EQ(lagrangeLowerNonZeros(*s.conn, order), 0.5 * (lagrangeStiffnessNonZeros(*s.conn, order) + n));
    }
}

// Around a hub vertex every column of the factor has a hub row, and CHOLMOD's relaxed supernodes pad them: on the
// fan's P2 matrix the supernodal factor holds 2.9x the entries of the simplicial one, 1.65x its bytes (measured at
// d = 3000 and at 1M), with 7 flops a factor entry, far below CHOLMOD's switch to supernodal (40).
// simplicialWhenThin lets CHOLMOD choose: the simplicial factor there, the supernodal one on an ordinary mesh.
TEST(IterativeHarmonic, ThinSupernodesAroundAHubFactorSimplicial) {
  const int d = 3000;
  const auto fan = fanDisk(d);
  const GeneratedSurface polygon = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.06);
  const auto ordinary = makeSurface(polygon);
  for (const test::Surface* s : {&fan, &ordinary}) {
    const Eigen::SparseMatrix<double> K = lagrangeStiffness(*s->conn, edgeLengths(*s->conn, s->mesh.V), 2);
    Eigen::SparseMatrix<double> A = K;
    A.diagonal().array() += 1e-3 * A.diagonal().array();  // positive definite; the pattern is K's
    CholeskyOptions thin;
    thin.simplicialWhenThin = true;
    SparseCholesky supernodal, chosen(thin);
    supernodal.analyzePattern(A);
    chosen.analyzePattern(A);
    if (s == &fan) {
      EXPECT_FALSE(chosen.supernodalFactor());
      EXPECT_LT(chosen.factorBytes(), 0.7 * supernodal.factorBytes());
    } else {
      EXPECT_TRUE(chosen.supernodalFactor());
      EXPECT_EQ(chosen.factorBytes(), supernodal.factorBytes());
    }
    chosen.factorize(A);
    supernodal.factorize(A);
    const Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1, 1);
    EXPECT_LT((chosen.solve(b) - supernodal.solve(b)).norm(), 1e-9 * supernodal.solve(b).norm());
  }
}

// A fan whose whole P2 matrix, with its reduced copy, does not fit the budget: auto solves each problem by Cholesky
// on its free dofs within it (the whole-matrix path would be refused, and auto used to fall to the iterative
// solver), and its function is the whole-matrix Cholesky's to rounding.
TEST(IterativeHarmonic, AutoSolvesAFanOnItsFreeDofsWithinTheBudget) {
  const int d = 20000;
  const auto s = fanDisk(d);
  const Eigen::VectorXd l = edgeLengths(*s.conn, s.mesh.V);
  std::vector<char> fixed;
  Eigen::VectorXd values;
  fanProblem(s, d, 2, fixed, values);
  const double nonZeros = lagrangeStiffnessNonZeros(*s.conn, 2), dofs = lagrangeDofCount(*s.conn, 2);
  const double wholeAtLeast = 30 * nonZeros + 40 * dofs + 6 * (nonZeros + dofs);
  const double budget = 0.6 * wholeAtLeast;
  LagrangeHarmonicSolver freeDofs(*s.conn, l, 2, LinearSolver::Auto, {}, budget);
  const Eigen::VectorXd u = freeDofs.solve(fixed, values);
  EXPECT_EQ(freeDofs.stats().cgSolves, 0);
  EXPECT_EQ(freeDofs.stats().factorCount, 1);
  EXPECT_GT(freeDofs.stats().directMemoryEstimate, 0.0);
  EXPECT_LE(freeDofs.stats().directMemoryEstimate, budget);
  LagrangeHarmonicSolver whole(*s.conn, l, 2, LinearSolver::Direct);
  const Eigen::VectorXd reference = whole.solve(fixed, values);
  EXPECT_LT((u - reference).lpNorm<Eigen::Infinity>(), 1e-10);
  for (int v = 0; v < static_cast<int>(fixed.size()); ++v)
    if (fixed[v]) ASSERT_EQ(u[v], values[v]);
  // Below the problem's own estimate: the iterative solver, never a factorization over the budget.
  LagrangeHarmonicSolver tight(*s.conn, l, 2, LinearSolver::Auto, {}, 0.99 * freeDofs.stats().directMemoryEstimate);
  tight.solve(fixed, values);
  EXPECT_EQ(tight.stats().factorCount, 0);
  EXPECT_EQ(tight.stats().cgSolves, 1);
}

// Falling to the iterative solver does not assemble again: at P1 the matrix auto assembled and analysed is the
// multigrid's operator and is handed over for every problem (the iterative solver alone assembles one a problem,
// freed after its set-up).
TEST(IterativeHarmonic, IterativeSolvesReuseTheAssembledMatrix) {
  const GeneratedSurface polygon = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.05);
  const auto s = makeSurface(polygon);
  const Eigen::VectorXd l = edgeLengths(*s.conn, s.mesh.V);
  const int n = s.conn->nVertices();
  std::vector<char> fixed(n, 0);
  for (int v : s.conn->boundaryLoops()[0]) fixed[v] = 1;
  Eigen::VectorXd values = Eigen::VectorXd::Zero(n);
  for (int k = 0; k < n; k += 2) values[k] = 1;
  const LagrangeHarmonicSolver roomy(*s.conn, l, 1, LinearSolver::Auto, {}, 1e12);
  const double analysed = roomy.stats().directMemoryEstimate;
  const double nonZeros = lagrangeStiffnessNonZeros(*s.conn, 1);
  const double fromMesh = 30 * nonZeros + 40 * n + 6 * (nonZeros + n);
  ASSERT_LT(fromMesh, analysed);  // a budget between them: assembled, analysed, then refused
  LagrangeHarmonicSolver fallen(*s.conn, l, 1, LinearSolver::Auto, {}, 0.5 * (fromMesh + analysed));
  LagrangeHarmonicSolver iterative(*s.conn, l, 1, LinearSolver::Iterative);
  for (LagrangeHarmonicSolver* solver : {&fallen, &iterative}) {
    solver->solve(fixed, values);
    solver->solve(fixed, Eigen::VectorXd::Zero(n) + values * 0.5);
    EXPECT_EQ(solver->stats().cgSolves, 2);
    EXPECT_EQ(solver->stats().factorCount, 0);
  }
  EXPECT_EQ(fallen.stats().assemblies, 1);
  EXPECT_EQ(iterative.stats().assemblies, 2);
  EXPECT_EQ(fallen.stats().analyzeCount - iterative.stats().analyzeCount, 1);  // the whole matrix's analysis
}

}  // namespace

namespace {

using conformod::test::runCli;

// --solver through the CLI: the JSON says which solver ran; bad values and inapplicable surfaces are refused.
TEST(IterativeHarmonicCli, SolverFlag) {
  const std::string dir = conformod::test::scratchDir("iterative_harmonic_cli");
  ASSERT_EQ(runCli({"generate", "disk", dir + "/disk.obj", "--angles", "0,1,2.5,4", "--max-edge", "0.1"}).exitCode, 0);
  const auto iterative = runCli({"module", dir + "/disk.obj", "--corners", "auto", "--solver", "iterative", "--json"});
  ASSERT_EQ(iterative.exitCode, 0) << iterative.err;
  const auto j = nlohmann::json::parse(iterative.out);
  EXPECT_EQ(j["solver"]["method"], "conjugate_gradient_multigrid");
  EXPECT_GT(j["solver"]["cg_iterations"].get<int>(), 0);
  EXPECT_EQ(j["solver"]["factorizations"], 0);
  const auto automatic = runCli({"module", dir + "/disk.obj", "--corners", "auto", "--json"});
  ASSERT_EQ(automatic.exitCode, 0) << automatic.err;
  EXPECT_EQ(nlohmann::json::parse(automatic.out)["solver"]["method"], "cholesky");  // small mesh: Cholesky
  // Same problem, both solvers: the brackets agree to the stopping tolerance.
  EXPECT_NEAR(j["module"].get<double>(), nlohmann::json::parse(automatic.out)["module"].get<double>(), 1e-9);
  EXPECT_EQ(runCli({"module", dir + "/disk.obj", "--solver", "cg"}).exitCode, 2);
  ASSERT_EQ(runCli({"generate", "circle-domain", dir + "/cd.obj", "--holes", "0.4,0,0.2,-0.4,0,0.2", "--max-edge",
                    "0.1"}).exitCode, 0);
  const auto circle = runCli({"module", dir + "/cd.obj", "--solver", "direct"});
  EXPECT_EQ(circle.exitCode, 4);
  EXPECT_NE(circle.err.find("--solver direct: applies to quadrilaterals and annuli"), std::string::npos) << circle.err;
}

}  // namespace
