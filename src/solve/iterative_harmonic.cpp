#include "conformod/solve/iterative_harmonic.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <string>

#include "../elapsed.h"
#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/solve/algebraic_multigrid.h"
#include "conformod/solve/harmonic.h"
#include "conformod/solve/lagrange_elements.h"
#include "free_dof_cholesky.h"

namespace conformod {

const char* toString(LinearSolver solver) {
  switch (solver) {
    case LinearSolver::Auto: return "auto";
    case LinearSolver::Direct: return "direct";
    case LinearSolver::Iterative: return "iterative";
  }
  return "auto";
}

LinearSolver parseLinearSolver(const std::string& name) {
  for (LinearSolver s : {LinearSolver::Auto, LinearSolver::Direct, LinearSolver::Iterative})
    if (name == toString(s)) return s;
  throw InvalidRequestError("linear solver '" + name + "' is not one of auto, direct, iterative");
}

ConjugateGradientOptions conjugateGradientForTolerance(double refineTolerance, double share) {
  ConjugateGradientOptions cg;
  if (refineTolerance > 0) cg.relativeEnergyTolerance = std::min(cg.relativeEnergyTolerance, share * refineTolerance);
  return cg;
}

namespace {

/// The P1 matrix with the rows and columns of fixed vertices replaced by the identity (explicit zeros dropped):
/// the operator of the free vertices, as multigrid needs it.
Eigen::SparseMatrix<double> reducedP1(Eigen::SparseMatrix<double> K1, const std::vector<char>& isFixed) {
  for (Eigen::Index j = 0; j < K1.outerSize(); ++j)
    for (Eigen::SparseMatrix<double>::InnerIterator it(K1, j); it; ++it)
      if (isFixed[it.row()] || isFixed[j]) it.valueRef() = it.row() == j ? 1.0 : 0.0;
  K1.prune(0.0);
  return K1;
}

/// Jacobi weight of the P2 two-level preconditioner's fine part (additive with the P1 coarse correction).
constexpr double kJacobiWeight = 1.0;

/// Edge bubbles coupled at least this strongly (|k_ef| / √(k_ee·k_ff)) get multigrid instead of Jacobi. Needle
/// triangles make chains of them coupled at 0.5 against ~1/θ (θ the needles' angle): a one-dimensional Laplacian
/// that Jacobi takes ~1/θ iterations to resolve. On the sample scans 4–18 % of the edges pass it, and the iteration
/// counts drop there too (disk_face_bff 101 → 60 for its two solves).
constexpr double kStrongBubbleCoupling = 0.45;

/// The free edge dofs whose bubbles are strongly coupled, and smoothed-aggregation multigrid on their block of K
/// (null when there are none).
struct StrongBubbles {
  std::vector<int> dofs;
  std::unique_ptr<SmoothedAggregationMultigrid> multigrid;
  bool assembled = false;  // their block of K was assembled
};

StrongBubbles strongBubbles(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, const std::vector<char>& isFixed) {
  StrongBubbles b;
  const std::vector<char> strong = strongEdgeBubbles(mesh, lengths, isFixed, kStrongBubbleCoupling);
  std::vector<int> blockOf(isFixed.size(), -1);
  for (int e = 0; e < mesh.nEdges(); ++e)
    if (strong[e]) blockOf[mesh.nVertices() + e] = static_cast<int>(b.dofs.size()), b.dofs.push_back(mesh.nVertices() + e);
  if (b.dofs.empty()) return b;
  b.multigrid = std::make_unique<SmoothedAggregationMultigrid>(
      lagrangeStiffnessBlock(mesh, lengths, 2, blockOf, static_cast<int>(b.dofs.size())));
  b.assembled = true;
  return b;
}

}  // namespace

struct IterativeHarmonicSolver::Impl {
  const SurfaceMesh& mesh;
  const Eigen::VectorXd& lengths;
  int order;
  ConjugateGradientOptions options;
  Eigen::SparseMatrix<double> p1;   // the cotan Laplacian if handed over (every solve reduces a copy), or empty
  Eigen::VectorXf inverseDiagonal;  // P2: 1 / diag(K) (single precision: a preconditioner needs no more)
  std::vector<std::array<int, 2>> edgeEnds;  // P2: each edge's vertices, for the P1 ↔ P2 transfer
};

IterativeHarmonicSolver::IterativeHarmonicSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                                 const ConjugateGradientOptions& options,
                                                 Eigen::SparseMatrix<double> p1Laplacian)
    : impl_(new Impl{mesh, lengths, order, options, std::move(p1Laplacian), {}, {}}) {
  (void)lagrangeDofCount(mesh, order);  // validates the order
  if (impl_->p1.rows() != 0 && impl_->p1.rows() != mesh.nVertices())
    throw InvalidRequestError("iterative harmonic solver: the P1 Laplacian does not match the mesh");
  if (order == 2) {
    impl_->inverseDiagonal = lagrangeStiffnessDiagonal(mesh, lengths, order).cwiseInverse().cast<float>();
    impl_->edgeEnds.resize(mesh.nEdges());
    for (int e = 0; e < mesh.nEdges(); ++e)
      impl_->edgeEnds[e] = {mesh.tailVertex(mesh.edgeHalfedge(e)), mesh.tipVertex(mesh.edgeHalfedge(e))};
  }
}

IterativeHarmonicSolver::~IterativeHarmonicSolver() = default;

Eigen::VectorXd IterativeHarmonicSolver::solve(const std::vector<char>& isFixed, Eigen::VectorXd values,
                                               const Eigen::VectorXd& c, double constantEnergy,
                                               const Eigen::VectorXd* start) {
  const Impl& m = *impl_;
  const int n = lagrangeDofCount(m.mesh, m.order), nV = m.mesh.nVertices();
  if (static_cast<int>(isFixed.size()) != n || values.size() != n || (c.size() != 0 && c.size() != n) ||
      (start && start->size() != n))
    throw InvalidRequestError("iterative harmonic solve: argument sizes do not match the operator");
  auto t0 = std::chrono::steady_clock::now();
  auto mask = [&](Eigen::VectorXd& y) {
    for (int i = 0; i < n; ++i)
      if (isFixed[i]) y[i] = 0;
  };
  const std::vector<char> vertexFixed(isFixed.begin(), isFixed.begin() + nV);
  // The P1 Laplacian handed over is kept for every problem; otherwise each assembles its own, which lives only
  // through the set-up (keeping it would add its 12 bytes a nonzero to the whole solve's peak).
  if (m.p1.rows() == 0) ++stats_.assemblies;
  const SmoothedAggregationMultigrid multigrid(
      reducedP1(m.p1.rows() ? m.p1 : cotanLaplacian(m.mesh, m.lengths), vertexFixed));
  const StrongBubbles chains = m.order == 2 ? strongBubbles(m.mesh, m.lengths, isFixed) : StrongBubbles{};
  stats_.assemblies += chains.assembled ? 1 : 0;
  stats_.analyzeSeconds += detail::secondsSince(t0);
  ++stats_.analyzeCount;
  stats_.multigridLevels = std::max(stats_.multigridLevels, multigrid.levels());

  t0 = std::chrono::steady_clock::now();
  // u holds the boundary values exactly; the iteration moves only its free dofs (every direction is masked).
  Eigen::VectorXd u = std::move(values);  // its storage becomes the solution's (one dof vector less at the peak)
  for (int i = 0; i < n; ++i)
    if (!isFixed[i]) u[i] = start ? (*start)[i] : 0.0;
  double energyAtStart = constantEnergy;
  {
    Eigen::VectorXd Ku;
    applyLagrangeStiffness(m.mesh, m.lengths, m.order, u, Ku);
    energyAtStart += u.dot(Ku) + (c.size() ? 2 * u.dot(c) : 0.0);
  }
  const LinearOperator A = [&](const Eigen::VectorXd& x, Eigen::VectorXd& y) {
    // Face by face for both orders: the first call's x carries the boundary values, whose couplings the reduced
    // matrix of multigrid has dropped.
    applyLagrangeStiffness(m.mesh, m.lengths, m.order, x, y);
    mask(y);
  };
  Eigen::VectorXd coarseR(nV), coarseZ, chainR(chains.dofs.size()), chainZ;
  const LinearOperator M = [&](const Eigen::VectorXd& r, Eigen::VectorXd& z) {
    if (m.order == 1) {
      multigrid.apply(r, z);
      mask(z);
      return;
    }
    // Two-level: z = ω D⁻¹ r + I·MG(Iᵀ r), I the P1 → P2 interpolation (edge node = mean of its endpoints).
    coarseR = r.head(nV);
    for (int e = 0; e < m.mesh.nEdges(); ++e) {
      coarseR[m.edgeEnds[e][0]] += 0.5 * r[nV + e];
      coarseR[m.edgeEnds[e][1]] += 0.5 * r[nV + e];
    }
    for (int v = 0; v < nV; ++v)
      if (vertexFixed[v]) coarseR[v] = 0;
    multigrid.apply(coarseR, coarseZ);
    z = kJacobiWeight * m.inverseDiagonal.cast<double>().cwiseProduct(r);
    if (chains.multigrid) {  // the strongly coupled bubbles: multigrid on their block instead of Jacobi
      for (std::size_t k = 0; k < chains.dofs.size(); ++k) chainR[k] = r[chains.dofs[k]];
      chains.multigrid->apply(chainR, chainZ);
      for (std::size_t k = 0; k < chains.dofs.size(); ++k) z[chains.dofs[k]] = chainZ[k];
    }
    z.head(nV) += coarseZ;
    for (int e = 0; e < m.mesh.nEdges(); ++e)
      z[nV + e] += 0.5 * (coarseZ[m.edgeEnds[e][0]] + coarseZ[m.edgeEnds[e][1]]);
    mask(z);
  };
  // Minimising uᵀKu + 2uᵀc over the free dofs: the residual is −c − Ku there, i.e. b = −c (masked) less A(u).
  Eigen::VectorXd b = c.size() ? Eigen::VectorXd(-c) : Eigen::VectorXd::Zero(n);
  mask(b);
  const ConjugateGradientReport report = conjugateGradient(A, M, std::move(b), u, energyAtStart, m.options);
  if (!u.allFinite()) throw NumericalError("iterative harmonic solve produced non-finite values");
  stats_.solveSeconds += detail::secondsSince(t0);
  ++stats_.solveCount;
  ++stats_.cgSolves;
  stats_.cgIterations += report.iterations;
  stats_.cgRelativeEnergyExcess = std::max(stats_.cgRelativeEnergyExcess, report.relativeEnergyExcess);
  return u;
}

namespace {

/// The direct solver's memory besides its factor: HarmonicSolver's matrix and its reduced copy (a value and a row
/// index a nonzero each), CHOLMOD's permuted copy of the lower triangle while it factorizes, and the dof vectors of
/// a solve (right-hand side, solution, values, flags).
double directMatrixBytes(double nonZeros, double dofs) { return 30.0 * nonZeros + 40.0 * dofs; }

}  // namespace

struct LagrangeHarmonicSolver::Impl {
  const SurfaceMesh& mesh;
  const Eigen::VectorXd& lengths;
  int order;
  LinearSolver choice;
  ConjugateGradientOptions cg;
  double budget;
  std::unique_ptr<HarmonicSolver> direct;          // the whole matrix, one analysis for every problem
  std::unique_ptr<IterativeHarmonicSolver> iterative;
  bool freeDofPath = false;                         // each problem by Cholesky on its free dofs, if it fits
  bool freeDofRefused = false;                      // a problem's analysed block did not fit
  double wholeFactorBytes = 0;                      // the whole matrix's analysed factor (0: not analysed)
  double p1FactorPerEntry = -1;                     // P1's analysed factor bytes per lower entry (-1: not yet)
  double directMemoryEstimate = 0;                  // the whole matrix's
  double freeDofEstimate = 0;                       // the largest problem's on its free dofs
  FactorizationStats freeDofStats;                  // and the assemblies of the whole matrix
  mutable FactorizationStats stats;

  void chooseWholeOrFreeDofs();
  void assembleWhole() {
    direct = std::make_unique<HarmonicSolver>(lagrangeStiffness(mesh, lengths, order));
    ++freeDofStats.assemblies;
  }
  IterativeHarmonicSolver& iterativeSolver(Eigen::SparseMatrix<double> p1 = {}) {
    if (!iterative) iterative = std::make_unique<IterativeHarmonicSolver>(mesh, lengths, order, cg, std::move(p1));
    return *iterative;
  }
  /// A block's factor as predicted before assembling it (the analysis of the block decides): after an analysis of
  /// the whole matrix, that factor (the block's in the same ordering is never larger; AMD's own is about as
  /// large); otherwise the P1 Laplacian's analysed factor per lower-triangle entry times the block's entries (P1's
  /// pattern is a sixth of P2's, so its analysis costs a fraction of the block's). Planar meshes fill ~10x their
  /// lower triangle and a fan ~1.2x: a factor taken as the block alone let a 1.8M-dof annulus assemble and analyse
  /// a block whose factor was 1.6 GB.
  double predictedFactorBytes(double blockNonZeros) {
    if (wholeFactorBytes > 0) return wholeFactorBytes;
    if (p1FactorPerEntry < 0) {
      CholeskyOptions thin;
      thin.simplicialWhenThin = true;
      SparseCholesky p1(thin);
      p1.analyzePattern(cotanLaplacian(mesh, lengths));
      ++freeDofStats.assemblies;
      p1FactorPerEntry = p1.factorBytes() / lagrangeLowerNonZeros(mesh, 1);
      freeDofStats += p1.stats();
    }
    return p1FactorPerEntry * blockNonZeros;
  }
  /// The free-dof path's problem, or null when its memory, predicted from the mesh or then analysed, is over the
  /// budget.
  std::unique_ptr<detail::FreeDofCholesky> freeDofSolver(const std::vector<char>& isFixed);
};

/// Auto: the whole matrix when its memory (from the mesh, then analysed) is within the budget; else, at P1, the
/// iterative solver with the assembled matrix (it is the multigrid's operator); at P2 each problem on its free dofs.
void LagrangeHarmonicSolver::Impl::chooseWholeOrFreeDofs() {
  const double nonZeros = lagrangeStiffnessNonZeros(mesh, order), dofs = lagrangeDofCount(mesh, order);
  const double matrices = directMatrixBytes(nonZeros, dofs);
  directMemoryEstimate = matrices + 6.0 * (nonZeros + dofs);  // a factor at least the lower triangle
  freeDofPath = directMemoryEstimate > budget;
  if (freeDofPath) return;
  assembleWhole();
  wholeFactorBytes = direct->analyzedFactorBytes();
  directMemoryEstimate = matrices + wholeFactorBytes;
  if (directMemoryEstimate <= budget) return;
  freeDofStats += direct->stats();  // the analysis stays counted
  if (order == 1) iterativeSolver(direct->releaseLaplacian());
  else freeDofPath = true;
  direct.reset();
}

std::unique_ptr<detail::FreeDofCholesky> LagrangeHarmonicSolver::Impl::freeDofSolver(const std::vector<char>& isFixed) {
  // Before assembling: the block's entries counted from the mesh, and its factor predicted, at least the block.
  const double nonZeros = lagrangeLowerNonZeros(mesh, order, isFixed);
  double free = 0;
  for (char f : isFixed) free += f ? 0 : 1;
  const double matrices = detail::FreeDofCholesky::matrixBytes(nonZeros, free, isFixed.size(), false);
  const double bound = matrices + std::max(12.0 * nonZeros, predictedFactorBytes(nonZeros));
  if (bound > budget) {
    freeDofEstimate = std::max(freeDofEstimate, bound);
    return nullptr;
  }
  auto solver = std::make_unique<detail::FreeDofCholesky>(mesh, lengths, order, isFixed);
  freeDofStats.assemblies += 1;
  const double estimate = solver->memoryEstimate();
  freeDofEstimate = std::max(freeDofEstimate, estimate);
  if (estimate > budget) {  // the other problems' blocks are about as large: they go to the iterative solver too
    freeDofStats += solver->stats();
    freeDofRefused = true;
    return nullptr;
  }
  return solver;
}

LagrangeHarmonicSolver::LagrangeHarmonicSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                               LinearSolver choice, const ConjugateGradientOptions& cg,
                                               double directMemoryBudget)
    : impl_(std::make_unique<Impl>(Impl{mesh, lengths, order, choice, cg, directMemoryBudget, {}, {}, false, false, 0, -1, 0, 0, {}, {}})) {
  (void)lagrangeDofCount(mesh, order);  // validates the order
  if (choice == LinearSolver::Auto) impl_->chooseWholeOrFreeDofs();
  else if (choice == LinearSolver::Iterative) impl_->iterativeSolver();
  else impl_->assembleWhole();
}

LagrangeHarmonicSolver::~LagrangeHarmonicSolver() = default;

Eigen::VectorXd LagrangeHarmonicSolver::solve(const std::vector<char>& isFixed, Eigen::VectorXd values,
                                              const Eigen::VectorXd& c, double constantEnergy,
                                              const Eigen::VectorXd* start) {
  Impl& m = *impl_;
  if (m.direct) return m.direct->solve(isFixed, values, c);
  if (m.freeDofPath && !m.freeDofRefused) {
    if (static_cast<int>(isFixed.size()) != lagrangeDofCount(m.mesh, m.order))
      throw InvalidRequestError("harmonic solve: argument sizes do not match the operator");
    if (auto solver = m.freeDofSolver(isFixed)) {
      Eigen::VectorXd u = solver->solve(std::move(values), c);
      m.freeDofStats += solver->stats();
      return u;
    }
  }
  return m.iterativeSolver().solve(isFixed, std::move(values), c, constantEnergy, start);
}

bool LagrangeHarmonicSolver::iterative() const { return impl_->iterative != nullptr || impl_->freeDofPath; }

const FactorizationStats& LagrangeHarmonicSolver::stats() const {
  const Impl& m = *impl_;
  m.stats = m.freeDofStats;
  if (m.direct) m.stats += m.direct->stats();
  if (m.iterative) m.stats += m.iterative->stats();
  m.stats.directMemoryEstimate = m.freeDofPath ? m.freeDofEstimate : m.directMemoryEstimate;
  return m.stats;
}

}  // namespace conformod
