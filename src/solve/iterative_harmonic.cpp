#include "conformod/solve/iterative_harmonic.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "../elapsed.h"
#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/solve/algebraic_multigrid.h"
#include "conformod/solve/harmonic.h"
#include "conformod/solve/lagrange_elements.h"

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

ConjugateGradientOptions conjugateGradientForTolerance(double refineTolerance) {
  ConjugateGradientOptions cg;
  if (refineTolerance > 0) cg.relativeEnergyTolerance = std::min(cg.relativeEnergyTolerance, 0.01 * refineTolerance);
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
  return b;
}

}  // namespace

struct IterativeHarmonicSolver::Impl {
  const SurfaceMesh& mesh;
  const Eigen::VectorXd& lengths;
  int order;
  ConjugateGradientOptions options;
  Eigen::VectorXf inverseDiagonal;  // P2: 1 / diag(K) (single precision: a preconditioner needs no more)
};

IterativeHarmonicSolver::IterativeHarmonicSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                                 const ConjugateGradientOptions& options)
    : impl_(new Impl{mesh, lengths, order, options, {}}) {
  (void)lagrangeDofCount(mesh, order);  // validates the order
  if (order == 2) impl_->inverseDiagonal = lagrangeStiffnessDiagonal(mesh, lengths, order).cwiseInverse().cast<float>();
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
  const SmoothedAggregationMultigrid multigrid(reducedP1(cotanLaplacian(m.mesh, m.lengths), vertexFixed));
  const StrongBubbles chains = m.order == 2 ? strongBubbles(m.mesh, m.lengths, isFixed) : StrongBubbles{};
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
      const int h = m.mesh.edgeHalfedge(e);
      coarseR[m.mesh.tailVertex(h)] += 0.5 * r[nV + e];
      coarseR[m.mesh.tipVertex(h)] += 0.5 * r[nV + e];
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
    for (int e = 0; e < m.mesh.nEdges(); ++e) {
      const int h = m.mesh.edgeHalfedge(e);
      z[nV + e] += 0.5 * (coarseZ[m.mesh.tailVertex(h)] + coarseZ[m.mesh.tipVertex(h)]);
    }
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
  std::unique_ptr<HarmonicSolver> direct;
  std::unique_ptr<IterativeHarmonicSolver> iterative;
  double directMemoryEstimate = 0;
  mutable FactorizationStats stats;
};

LagrangeHarmonicSolver::LagrangeHarmonicSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                                               LinearSolver choice, const ConjugateGradientOptions& cg,
                                               double directMemoryBudget)
    : impl_(std::make_unique<Impl>()) {
  bool iterative = choice == LinearSolver::Iterative;
  if (choice == LinearSolver::Auto) {
    // From the mesh: the matrices, and a factor at least the matrix's lower triangle. Then, if that fits, the
    // symbolic analysis's exact factor size (the analysis is kept for the factorizations).
    const double nonZeros = lagrangeStiffnessNonZeros(mesh, order), dofs = lagrangeDofCount(mesh, order);
    const double matrices = directMatrixBytes(nonZeros, dofs);
    impl_->directMemoryEstimate = matrices + 6.0 * (nonZeros + dofs);
    iterative = impl_->directMemoryEstimate > directMemoryBudget;
    if (!iterative) {
      impl_->direct = std::make_unique<HarmonicSolver>(lagrangeStiffness(mesh, lengths, order));
      impl_->directMemoryEstimate = matrices + impl_->direct->analyzedFactorBytes();
      iterative = impl_->directMemoryEstimate > directMemoryBudget;
      if (iterative) impl_->direct.reset();
    }
  }
  if (iterative) impl_->iterative = std::make_unique<IterativeHarmonicSolver>(mesh, lengths, order, cg);
  else if (!impl_->direct) impl_->direct = std::make_unique<HarmonicSolver>(lagrangeStiffness(mesh, lengths, order));
}

LagrangeHarmonicSolver::~LagrangeHarmonicSolver() = default;

Eigen::VectorXd LagrangeHarmonicSolver::solve(const std::vector<char>& isFixed, Eigen::VectorXd values,
                                              const Eigen::VectorXd& c, double constantEnergy,
                                              const Eigen::VectorXd* start) {
  if (impl_->iterative) return impl_->iterative->solve(isFixed, std::move(values), c, constantEnergy, start);
  return impl_->direct->solve(isFixed, values, c);
}

bool LagrangeHarmonicSolver::iterative() const { return impl_->iterative != nullptr; }

const FactorizationStats& LagrangeHarmonicSolver::stats() const {
  impl_->stats = impl_->iterative ? impl_->iterative->stats() : impl_->direct->stats();
  impl_->stats.directMemoryEstimate = impl_->directMemoryEstimate;
  return impl_->stats;
}

}  // namespace conformod
