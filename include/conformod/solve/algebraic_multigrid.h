#pragma once
/// \file algebraic_multigrid.h
/// Smoothed-aggregation algebraic multigrid (Vaněk, Mandel, Brezina 1996, *Algebraic multigrid by smoothed
/// aggregation for second and fourth order elliptic problems*) as a preconditioner for the conjugate gradient on
/// symmetric positive-definite mesh Laplacians: one V-cycle with a forward Gauss–Seidel sweep before and a
/// backward one after the coarse correction (so the preconditioner is symmetric), a direct solve on the coarsest
/// level. Memory: about 1.5× the matrix, against a Cholesky factor's ~25× at a million unknowns.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <memory>
#include <vector>

namespace conformod {

struct MultigridOptions {
  double strengthThreshold = 0.08;  ///< j is a strong neighbour of i when |a_ij| >= θ·sqrt(a_ii a_jj)
  int coarsestSize = 2000;           ///< levels stop at this many unknowns (then a direct solve)
  int maxLevels = 20;
};

class SmoothedAggregationMultigrid {
 public:
  /// \param A #n by #n symmetric positive definite, both triangles stored (rows with no off-diagonal entries,
  /// e.g. Dirichlet rows set to the identity, are left to the smoother). \throw NumericalError if the coarsest
  /// level is not positive definite.
  explicit SmoothedAggregationMultigrid(Eigen::SparseMatrix<double> A, const MultigridOptions& options = {});
  ~SmoothedAggregationMultigrid();
  SmoothedAggregationMultigrid(SmoothedAggregationMultigrid&&) noexcept;
  SmoothedAggregationMultigrid& operator=(SmoothedAggregationMultigrid&&) noexcept;

  /// z ≈ A⁻¹ r: one V-cycle from z = 0 (a fixed symmetric positive-definite linear map of r). #n each.
  void apply(const Eigen::VectorXd& r, Eigen::VectorXd& z) const;
  const Eigen::SparseMatrix<double>& matrix() const;
  int levels() const;
  /// Nonzeros stored by all levels (their matrices and prolongators): the set-up's size, at most a constant times
  /// the matrix's nonzeros whatever its degree distribution (rows of P are bounded).
  std::size_t storedNonZeros() const;
  /// Prolongator rows (all levels) left unsmoothed because they meet more than 32 aggregates (hub vertices); 0
  /// on ordinary meshes, whose multigrid is then the plain smoothed aggregation.
  int unsmoothedRows() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace conformod
