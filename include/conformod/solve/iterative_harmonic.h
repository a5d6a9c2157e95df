#pragma once
/// \file iterative_harmonic.h
/// The harmonic problems of lagrange_elements.h solved by a preconditioned conjugate gradient, for meshes whose
/// Cholesky factor would not fit in memory (a P2 factor needs ~1 KB per vertex at 200K vertices, growing like
/// n log n; a million-vertex P1 factor ~0.7 GB). Memory is O(#dofs) with a small constant: P2 is applied face by face
/// without assembling its matrix, and the preconditioner is smoothed-aggregation multigrid on the P1 (cotan)
/// Laplacian: for P1 directly, for P2 as the coarse space of a two-level method (P1 ⊂ P2: vertex values, edge
/// nodes at the mean of their endpoints) plus, additively, Jacobi on the P2 dofs except the edge bubbles that are
/// strongly coupled to another (chains of needle triangles, such as a fan around a hub vertex), which get
/// smoothed-aggregation multigrid on their block of K (the P2 space splits stably into P1 and the edge bubbles, so
/// the iteration count does not grow with the mesh).
///
/// Exactness: the boundary values are set exactly and the iteration only changes the free dofs, so every iterate
/// is a conforming function with the problem's boundary conditions. The brackets use the energies of the
/// computed functions (dirichletEnergyEnclosure), so an inexact solve can only widen them, never invalidate them.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <string>
#include <vector>

#include "conformod/mesh/surface_mesh.h"
#include "conformod/solve/conjugate_gradient.h"
#include "conformod/solve/sparse_cholesky.h"

namespace conformod {

/// Which linear solver the finite-element harmonic problems use.
enum class LinearSolver {
  Auto,       ///< Cholesky while its memory, estimated before choosing, is within kDirectMemoryBudget; else iterative
  Direct,     ///< CHOLMOD's supernodal Cholesky (HarmonicSolver)
  Iterative,  ///< conjugate gradient with multigrid (IterativeHarmonicSolver)
};

/// Auto's budget for the direct solver's memory: its matrices (the stiffness, its reduced copy, CHOLMOD's permuted
/// copy while factorizing), the dof vectors of a solve and the Cholesky factor, whose size the symbolic analysis
/// gives before any numeric storage exists. First a bound from the mesh alone (the matrices' nonzeros counted from
/// the faces, the factor at least their lower triangle): above the budget the whole matrix is never assembled.
/// Otherwise it is assembled and analysed, and the analysed size decides. When the whole matrix does not fit, each
/// problem may still be solved by Cholesky on its free dofs (the lower triangle of their block, assembled and
/// analysed per problem, nothing kept between problems), decided the same way: its entries counted from the mesh and
/// its factor predicted (the whole matrix's, or the P1 Laplacian's per entry) before assembling, then its analysis.
/// Within the budget, every `module` run of a quadrilateral or annulus measured stays under 1 GB (bench/RESULTS.md,
/// "Fan disks directly (session 9)"); the iterative solver needs a few hundred bytes a dof whatever the mesh.
constexpr double kDirectMemoryBudget = 640.0 * 1024 * 1024;

/// "auto", "direct", "iterative"; parseLinearSolver throws InvalidRequestError on anything else.
const char* toString(LinearSolver solver);
LinearSolver parseLinearSolver(const std::string& name);

/// The stopping rule for solves refined to a relative bracket width `refineTolerance` (0: none): an iterative solve
/// adds its energy excess to the bracket's relative width, so it stops at `share` of the tolerance (1 % unless the
/// caller budgets more; at most the default 1e-10).
ConjugateGradientOptions conjugateGradientForTolerance(double refineTolerance, double share = 0.01);

class IterativeHarmonicSolver {
 public:
  /// \param lengths #E intrinsic edge lengths (kept by reference: must outlive the solver). \param order 1 or 2
  /// (lagrange_elements.h).
  /// \param p1Laplacian the mesh's cotanLaplacian if already assembled, kept for every solve (empty: each solve
  /// assembles its own for its multigrid set-up only).
  IterativeHarmonicSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order,
                          const ConjugateGradientOptions& options = {}, Eigen::SparseMatrix<double> p1Laplacian = {});
  ~IterativeHarmonicSolver();

  /// HarmonicSolver::solve's problem on the #dofs of lagrangeDofCount (values taken over as the result's storage): minimises uᵀKu + 2uᵀc + constantEnergy
  /// with u fixed where isFixed. `constantEnergy` (σᵀKσ of the annulus' cut shifts; 0 otherwise) only makes the
  /// stopping rule relative to the true energy. \throw NumericalError if a preconditioner level is not positive
  /// definite.
  /// `start` (#dofs, optional): the iteration starts from its free values instead of 0.
  Eigen::VectorXd solve(const std::vector<char>& isFixed, Eigen::VectorXd values,
                        const Eigen::VectorXd& c = Eigen::VectorXd(), double constantEnergy = 0,
                        const Eigen::VectorXd* start = nullptr);

  /// cgSolves / cgIterations / cgRelativeEnergyExcess / multigridLevels, and setup + iteration times as
  /// analyzeSeconds (multigrid set-up) and solveSeconds.
  const FactorizationStats& stats() const { return stats_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  FactorizationStats stats_;
};

/// One entry point for the four harmonic problems of quadrilaterals and annuli: HarmonicSolver on the assembled
/// stiffness matrix or IterativeHarmonicSolver, as `choice` says (Auto: by the direct solver's estimated memory,
/// reported as stats().directMemoryEstimate: the whole matrix's, or the largest problem's on its free dofs when Auto
/// left the whole-matrix path; between them, Cholesky on each problem's free dofs).
class LagrangeHarmonicSolver {
 public:
  /// \param cg the iterative solver's stopping rule. \param directMemoryBudget Auto's budget (bytes;
  /// kDirectMemoryBudget unless a program has another limit).
  LagrangeHarmonicSolver(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths, int order, LinearSolver choice,
                         const ConjugateGradientOptions& cg = {}, double directMemoryBudget = kDirectMemoryBudget);
  ~LagrangeHarmonicSolver();
  /// `start`: the iterative solver's starting point (IterativeHarmonicSolver::solve); the direct one needs none.
  Eigen::VectorXd solve(const std::vector<char>& isFixed, Eigen::VectorXd values,
                        const Eigen::VectorXd& c = Eigen::VectorXd(), double constantEnergy = 0,
                        const Eigen::VectorXd* start = nullptr);
  /// Whether a solve may run the iterative solver (Auto off the whole-matrix path may still solve a problem by
  /// Cholesky on its free dofs).
  bool iterative() const;
  const FactorizationStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace conformod
