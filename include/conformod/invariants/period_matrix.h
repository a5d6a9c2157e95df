#pragma once
/// \file period_matrix.h
/// Period matrix Ω of a closed surface of genus g ≥ 1 (docs/period-matrices.md; docs/math.md "Period matrices").
///
/// Method: a canonical homology basis (homology_basis.h: tree–cotree, integer symplectic change of basis); the
/// harmonic representatives h_m = α_m + df_m of the 2g canonical cocycles (cotan P1, one factorization); the
/// Gram matrix Q_h of their Dirichlet energies. The energy of the harmonic form with a-periods p and b-periods q
/// is vᵀ Q v, v = (p, q), with Q = Q(Ω) of siegel_reduction.h. Q_h ≥ Q (P1 energies are upper bounds, MATH
/// "Rigorous bounds") and Q ≥ Q* = Jᵀ Q_h⁻¹ J (the conjugate forms *h: Cauchy–Schwarz against ∫ ω ∧ h).
///
/// Estimate: the primal reading of Q_h (Y_p = Q_bb⁻¹, X_p = −Y_p Q_ba) and the dual one (the same reading of Q*:
/// Y_d = Q_aa − Q_ab Q_bb⁻¹ Q_ba, X_d = X_pᵀ) bracket Y (Y_p ≤ Y ≤ Y_d). Ω is read off the geometric mean
/// Q_h # Q*, the symplectic form midway between the bounds (σ(Q) = Jᵀ Q⁻¹ J is an isometry of the positive cone
/// swapping them, so their midpoint is fixed by σ, i.e. symplectic). Unlike the entrywise average of the primal
/// and dual Ω it commutes with Sp(2g, Z), so Ω's spectrum does not depend on the basis (the vertex numbering);
/// for g = 1 it is the torus's τ = (−M12 + i√det M)/M22. `asymmetry` = max |X_p − X_pᵀ| is the primal reading's
/// defect.
///
/// Enclosure (rigorous for the polyhedral surface, up to a rounding margin of 1e-11 relative): every Ω whose form
/// satisfies Q(Ω) ≤ Q_h lies in the reported boxes; for g = 1 the feasible set is exactly the disk with diameter
/// [X_p + iY_p, X_p + iY_d]. Energy spectrum: the smallest values of Q on Z^{2g} \ {0} (±v once), each bracketed by
/// the same order statistic of Q* and Q_h; it is invariant under Sp(2g, Z), i.e. it does not depend on the basis.

#include <Eigen/Core>
#include <complex>
#include <optional>
#include <vector>

#include "conformod/invariants/planar_map.h"
#include "conformod/invariants/reflection_basis.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/solve/sparse_cholesky.h"

namespace conformod {

struct PeriodMatrixOptions {
  int spectrumSize = 8;  ///< energies in the spectrum
  /// The reflection of a Schottky double (schottky_double.h): Ω is also reported in a basis adapted to it.
  const MeshReflection* reflection = nullptr;
  /// Finite elements of the harmonic forms: 1 (cotan, the default: fastest) or 2 (Whitney form + P2 potential).
  int order = 1;
};

/// Entrywise enclosure of a real g by g matrix.
struct MatrixBox {
  Eigen::MatrixXd lo, hi;
  bool contains(const Eigen::MatrixXd& m, double slack = 0) const;
};

struct SpectrumValue {
  double energy = 0;       ///< of Q(Ω) for the estimate Ω
  Interval bounds;         ///< rigorous: the same order statistic of Q* and of Q_h
  Eigen::VectorXi periods; ///< (p, q) in the unreduced canonical basis attaining `energy`
};

/// Ω of a Schottky double in the reflection-adapted basis (reflection_basis.h): Ω = H/2 + iT.
struct ReflectionAdaptedPeriods {
  ReflectionAdaptedBasis basis;
  Eigen::MatrixXcd omega;     ///< transform·Ω (Re = H/2 up to rounding)
  MatrixBox re, im;           ///< its enclosure (from Nᵀ Q_h N)
  Eigen::MatrixXi transform;  ///< M in Sp(2g, Z) with omega = M·(the unreduced Ω)
  /// The canonical form H'/2 + iT' (reflection_basis.h canonicalReflectionForm), its enclosure and the transform
  /// from the unreduced Ω: what tells the bordered surface from the others with the same double, up to ties in
  /// Minkowski's conditions.
  CanonicalReflectionForm canonicalForm;
  Eigen::MatrixXcd canonical;
  MatrixBox canonicalRe, canonicalIm;
  Eigen::MatrixXi canonicalTransform;  ///< canonical = canonicalTransform·(the unreduced Ω)
  /// The reflection spectrum: the smallest values of T⁻¹ on Z^g \ {0}, i.e. the energies of the harmonic forms
  /// whose periods vanish on every reflection-invariant cycle (basis-free); brackets from the b-blocks of the
  /// adapted Q* and Q_h; `periods` (0, q) in the unreduced canonical basis.
  std::vector<SpectrumValue> spectrum;
};

struct PeriodMatrixResult {
  int genus = 0;
  Eigen::MatrixXcd omega;         ///< unreduced, in the canonical basis: from Q_h # Q* (symmetric)
  double asymmetry = 0;           ///< max |X_p − X_pᵀ| of the primal estimate
  MatrixBox re, im;               ///< enclosure of Ω (unreduced basis)
  Eigen::MatrixXcd reduced;       ///< Siegel-reduced Ω = transform·omega (siegel_reduction.h)
  Eigen::MatrixXi transform;      ///< M in Sp(2g, Z)
  MatrixBox reducedRe, reducedIm; ///< enclosure of the reduced Ω (from Nᵀ Q_h N)
  Eigen::MatrixXd gram;           ///< Q_h, the P1 energy Gram matrix (upper bound, with the rounding margin)
  Eigen::MatrixXd gramLower;      ///< Q* = Jᵀ Q_h⁻¹ J (lower bound)
  std::vector<SpectrumValue> spectrum;
  std::optional<ReflectionAdaptedPeriods> adapted;  ///< for a double given its reflection
  std::vector<std::vector<int>> loops;  ///< tree–cotree loops γ_k, vertex cycles (internal ids)
  Eigen::MatrixXi cycles;               ///< rows: a_1..a_g, b_1..b_g as integer combinations of the loops
  PlanarMap map;                        ///< empty: a period matrix has no planar image
  int vertices = 0;
  int order = 1;                ///< finite elements used (1 or 2)
  int refinementRounds = 0;     ///< midpoint subdivisions done for --refine-to
  bool refinementLimited = false;  ///< stopped at the vertex limit before the tolerance
  FactorizationStats solver;
};

/// Ω of a closed connected surface given by connectivity and edge lengths (#E, indexed by conn's edges).
/// \throw TopologyError unless conn is closed, connected, of genus ≥ 1; NumericalError if a solve fails or the
/// homology basis cannot be made symplectic (a bug, never a property of the input).
PeriodMatrixResult computePeriodMatrix(const SurfaceMesh& conn, const Eigen::VectorXd& lengths,
                                       const PeriodMatrixOptions& options = {});

/// The reflection spectrum's energies (empty unless r is a double with its reflection).
std::vector<double> reflectionSpectrumEnergies(const PeriodMatrixResult& r);

/// max over the spectrum (and a double's reflection spectrum) of (hi − lo)/energy: the refinement's stop criterion
/// (basis-free).
double spectrumRelativeWidth(const PeriodMatrixResult& r);

/// The enclosure of Ω implied by Q(Ω) ≤ Q_upper (exposed for tests): boxes of X and Y.
std::pair<MatrixBox, MatrixBox> periodMatrixEnclosure(const Eigen::MatrixXd& upper);

}  // namespace conformod
