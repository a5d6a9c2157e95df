#pragma once
/// \file siegel_reduction.h
/// Period matrices Ω = X + iY (symmetric, Y positive definite) under Sp(2g, Z), and the energy form they define
/// (docs/math.md "Period matrices").
///
/// A transform M = [[A, B], [C, D]] (g by g blocks, Mᵀ J M = J, J = [[0, I], [−I, 0]]) acts by
/// M·Ω = (AΩ + B)(CΩ + D)⁻¹. The energy of the harmonic form with a-periods p and b-periods q is
/// E_Ω(p, q) = (q − Xp)ᵀ Y⁻¹ (q − Xp) + pᵀ Y p = vᵀ Q(Ω) v, v = (p, q); the transform changes the canonical basis
/// so that E_{M·Ω}(v) = E_Ω(N v) with N = [[Aᵀ, −Cᵀ], [−Bᵀ, Dᵀ]] (periodChange): Q(M·Ω) = Nᵀ Q(Ω) N.

#include <Eigen/Core>
#include <complex>
#include <vector>

namespace conformod {

/// Q(Ω) = [[X Y⁻¹ X + Y, −X Y⁻¹], [−Y⁻¹ X, Y⁻¹]] (2g by 2g, determinant 1, symplectic).
Eigen::MatrixXd energyForm(const Eigen::MatrixXcd& omega);

/// M·Ω = (AΩ + B)(CΩ + D)⁻¹.
Eigen::MatrixXcd applySymplectic(const Eigen::MatrixXi& M, const Eigen::MatrixXcd& omega);

/// N = [[Aᵀ, −Cᵀ], [−Bᵀ, Dᵀ]]: the change of period coordinates of M (E_{M·Ω}(v) = E_Ω(N v)).
Eigen::MatrixXi periodChange(const Eigen::MatrixXi& M);

struct SiegelReduction {
  Eigen::MatrixXcd omega;     ///< M·Ω, reduced
  Eigen::MatrixXi transform;  ///< M in Sp(2g, Z)
  int steps = 0;              ///< quasi-inversions applied
};

/// Largest genus whose Im Ω gets Minkowski's reduction (above it, LLL: a representative, not the canonical form).
inline constexpr int kMinkowskiMaxGenus = 8;

/// Siegel's reduction, repeated until nothing changes: Im Ω Minkowski-reduced for g ≤ kMinkowskiMaxGenus (LLL with
/// δ = 0.99, which is Minkowski's reduction for g ≤ 2; for g ≥ 3 by definition: b_k a shortest vector with b_1..b_k
/// extendable to a basis of Z^g, among the Fincke–Pohst short vectors of the LLL-reduced form), LLL-reduced
/// (δ = 0.99) above,
/// |Re Ω_ij| ≤ ½ (Re Ω_ij − round), and, when |Ω_11| < 1, the quasi-inversion Ω_11 ↦ −1/Ω_11 on the first
/// coordinate. For g = 1 this is the standard fundamental domain of SL(2, Z) (as reduceModulus, without mirroring).
/// \throw NumericalError if Ω is not symmetric with positive definite imaginary part, or the reduction cycles.
SiegelReduction reduceSiegel(const Eigen::MatrixXcd& omega);

/// One value of a positive definite quadratic form on Z^n \ {0}, v and −v counted once (first nonzero entry > 0).
struct LatticeValue {
  double value = 0;
  Eigen::VectorXi vector;
};
/// Every nonzero integer v (v and −v once) with vᵀ Q v ≤ bound (Fincke–Pohst enumeration), in no particular order.
/// \throw NumericalError if Q is not positive definite or there are more than 2,000,000 of them.
std::vector<LatticeValue> latticeVectorsBelow(const Eigen::MatrixXd& Q, double bound);
/// The `count` smallest values of vᵀ Q v over nonzero integer vectors (Fincke–Pohst enumeration), increasing.
/// \throw NumericalError if Q is not positive definite.
std::vector<LatticeValue> smallestLatticeValues(const Eigen::MatrixXd& Q, int count);

}  // namespace conformod
