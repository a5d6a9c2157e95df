#pragma once
/// \file conjugate_gradient.h
/// Preconditioned conjugate gradient for minimising a quadratic energy E(x) = xᵀAx − 2bᵀx + E0 (A symmetric positive
/// definite), stopped on the energy instead of the residual: the iterate's energy exceeds the minimum by
/// ‖x − x*‖²_A = Σ_{j ≥ k} α_j (r_j, z_j), estimated from the next `delay` steps (Strakoš and Tichý 2002,
/// *On error estimation in the conjugate gradient method and why it works in finite precision computations*).
/// Whatever x it returns, any bound computed from the energy of x itself stays valid; the estimate only says how
/// close to the discrete minimum it is.

#include <Eigen/Core>
#include <functional>

namespace conformod {

struct ConjugateGradientOptions {
  /// Stop when the estimated excess E(x_k) − E(x*) is below this fraction of E(x_k) (1e-10: far below any
  /// bracket width a mesh of a million vertices reaches, ~1e-4).
  double relativeEnergyTolerance = 1e-10;
  int delay = 4;             ///< steps summed by the excess estimate
  int maxIterations = 2000;  ///< the result reports converged = false after this many
};

struct ConjugateGradientReport {
  int iterations = 0;
  double relativeEnergyExcess = 0;  ///< estimate of (E(x) − E(x*)) / E(x) at the returned x (an upper estimate:
                                    ///< it is the excess of the iterate `delay` steps earlier)
  bool converged = false;
};

using LinearOperator = std::function<void(const Eigen::VectorXd& x, Eigen::VectorXd& y)>;

/// Minimises from the given x (#n; updated in place; b is taken over as the residual's storage). \param A y = A x. \param M z = M⁻¹ r (symmetric positive
/// definite). \param energyAtStart E(x) for the given x: the excess is measured relative to E(x_k) = E(x_0) − the
/// decreases so far.
ConjugateGradientReport conjugateGradient(const LinearOperator& A, const LinearOperator& M, Eigen::VectorXd b,
                                          Eigen::VectorXd& x, double energyAtStart,
                                          const ConjugateGradientOptions& options = {});

}  // namespace conformod
