#pragma once
/// \file hyperbolic_flow.h
/// The hyperbolic metric with geodesic boundary of a bordered surface with χ < 0 (genus 0 with n >= 3 loops, or any
/// genus g >= 1 with n >= 1 loops), by discrete
/// conformal vertex scaling in hyperbolic background geometry (Bobenko, Pinkall, Springborn 2015, *Discrete
/// conformal maps and ideal hyperbolic polyhedra*, §6), and the lengths of its boundary geodesics: conformal
/// invariants that order the loops (docs/math.md "Hyperbolic lengths").
///
/// Metric: with ℓ_ij the Euclidean reference lengths and u (#V) the unknowns, the hyperbolic edge lengths are
///   sinh(l̃_ij / 2) = ℓ_ij · e^{(u_i + u_j)/2}.
/// A Möbius transformation of the plane or an inversion of space is a vertex scaling of ℓ, so it changes u but
/// not the solution metric: the result is exactly invariant under them (and under rescaling).
///
/// Solve: Newton with a backtracking (Armijo) line search (and, where the angle error sits at a few vertices, a local
/// Newton solve for them with the others fixed) on the convex energy
///   E(u) = Σ_i Θ_i u_i + Σ_T f_T(u),  ∂E/∂u_i = Θ_i − (angle sum at i),
/// targets Θ_i = 2π inside and π on the boundary (boundary loops become geodesics), Hessian positive definite
/// (no gauge, nothing pinned), factored by CHOLMOD (solve/sparse_cholesky.h).
///
/// Triangulation: fixed, the input one. A triangle whose hyperbolic lengths violate the triangle inequality gets
/// the convex extension of BPS 2015 §6 (angles π, 0, 0, no Hessian term), which keeps E convex and C¹.
/// No edge flips, for two reasons:
///  - an isometric (Euclidean) flip of the input is not a vertex scaling, so it would break the exact Möbius
///    invariance above (the Euclidean flow does start from such flips);
///  - Ptolemy flips of ℓ under the hyperbolic Delaunay criterion (Gu, Guo, Luo, Sun, Wu 2018, *A discrete
///    uniformization theorem for polyhedral surfaces II*: α_k + α_l ≤ the other four angles of the edge's two
///    triangles, i.e. β_k + β_l ≤ π) change the discrete conformal class of a fixed triangulation: on the exact
///    pillowcase pair of pants (tests) they move the boundary lengths from (1, 2, 3) to (1.19, 2.08, 2.97) at 8
///    segments per side. So the fixed-triangulation (BPS) solution is the one computed.
/// The exact pillowcase stays non-degenerate; some real scans keep a few triangles in the convex extension at the
/// solution (HyperbolicFlowStats::degenerateTriangles). Where such a triangle is an ear (a boundary vertex with one
/// face, angle π there), E is flat in that vertex's u below a threshold; the result puts u at the threshold (the
/// ear on the geodesic of its third side), so u, the lengths and the loop lengths do not depend on the Newton path.

#include <Eigen/Core>
#include <Eigen/SparseCore>
#include <functional>
#include <string>
#include <vector>

#include "conformod/geometry/intrinsic_triangulation.h"
#include "conformod/mesh/surface_mesh.h"

namespace conformod {

/// Clausen function Cl₂(θ) = −∫₀^θ log|2 sin(t/2)| dt (2π-periodic, odd), to ~1 ulp of its magnitude.
double clausen2(double theta);
/// Lobachevsky function Л(x) = −∫₀^x log|2 sin t| dt = ½ Cl₂(2x).
double lobachevsky(double x);

/// Angles (α_a, α_b, α_c) of the hyperbolic triangle with side lengths a, b, c, α_a opposite a:
/// tan(α_a/2) = √(sinh(p−b) sinh(p−c) / (sinh p sinh(p−a))), p the half perimeter. If the triangle inequality
/// fails, the angle opposite the too-long side is π and the others 0 (convex extension); `degenerate` says so.
Eigen::Vector3d hyperbolicTriangleAngles(double a, double b, double c, bool* degenerate = nullptr);

struct HyperbolicFlowOptions {
  double angleTolerance = 1e-11;  ///< stop when max_i |Θ_i − angle sum_i| (all vertices) is below this
  int maxNewtonSteps = 100;
  /// Start from the intrinsic Delaunay triangulation of the input (isometric flips, the same surface) instead of the
  /// input triangulation: robust on sliver meshes, but exact Möbius invariance then holds only up to discretisation.
  bool intrinsicDelaunayStart = false;
  /// Optional start (#V log scale factors, e.g. a coarser solution prolonged to a refinement); empty: the constant
  /// Gauss–Bonnet start. The energy is strictly convex, so the start changes the cost, not the solution.
  Eigen::VectorXd initialU;
  std::function<void(const std::string&)> log;  ///< optional, one line per Newton step; library code never prints
  /// Optional early stop for solves that only need to be far more accurate than a known error (the error estimate's
  /// fine solve): called after every accepted Newton step with u and the angle error; returning true ends the solve
  /// there as converged (HyperbolicFlowStats::stoppedEarly; finalAngleError is then above angleTolerance).
  std::function<bool(const Eigen::VectorXd& u, double angleError)> acceptEarly;
  /// Where the Levenberg ladder of the first factorization starts (shift / max |diagonal|), e.g. a coarser solve's
  /// HyperbolicFlowStats::relativeShift for its refinement, whose near-degenerate triangles make the rounded Hessian
  /// indefinite the same way; 0: unshifted first.
  double initialRelativeShift = 0;
};

struct HyperbolicFlowStats {
  int newtonSteps = 0;
  int lineSearchHalvings = 0;
  int hessianShifts = 0;           ///< factorizations retried with a diagonal shift (rounded Hessian indefinite)
  int factorizations = 0;          ///< numeric Cholesky factorizations, the retried ones included
  int localCorrections = 0;        ///< solves for a few vertices with the others fixed (no factorization)
  int degenerateTriangles = 0;     ///< triangles in the convex extension at the solution
  double finalAngleError = 0;      ///< max_i |Θ_i − angle sum_i| at the solution
  double seconds = 0;
  bool stoppedEarly = false;       ///< HyperbolicFlowOptions::acceptEarly ended the solve before angleTolerance
  double relativeShift = 0;        ///< the Levenberg shift (relative to the max |diagonal|) of the last factorization
};

/// Energy, gradient and Hessian of the flow at u on a fixed triangulation (exposed for tests).
struct HyperbolicEnergy {
  double energy = 0;
  Eigen::VectorXd gradient;              ///< #V: Θ_i − angle sum_i
  Eigen::SparseMatrix<double> hessian;   ///< #V by #V, symmetric positive (semi-)definite
  double area = 0;                       ///< Σ_T (π − α_i − α_j − α_k)
  int degenerateTriangles = 0;
};

/// \param tri triangulation with reference lengths ℓ (#E'); \param u #V log scale factors.
HyperbolicEnergy hyperbolicEnergy(const IntrinsicTriangulation& tri, const Eigen::VectorXd& u);

struct HyperbolicMetricResult {
  Eigen::VectorXd u;                     ///< #V log scale factors of the solution
  IntrinsicTriangulation triangulation;  ///< the input triangulation with reference lengths ℓ
  Eigen::VectorXd lengths;               ///< #E hyperbolic edge lengths l̃
  std::vector<double> loopLengths;       ///< per mesh.boundaryLoops(): Σ of l̃ over the loop's edges
  double area = 0;                       ///< hyperbolic area (Gauss–Bonnet: −2πχ = 2π(2g + n − 2))
  double maxGeodesicCurvature = 0;       ///< max over boundary vertices of |π − angle sum| (discrete k_g)
  HyperbolicFlowStats stats;
};

/// Hyperbolic metric with geodesic boundary in the discrete conformal class of the Euclidean metric
/// `lengths` (#E, indexed like mesh edges) on `mesh` (connectivity only: no embedding needed).
/// \throw TopologyError unless the surface is connected, bordered and of Euler characteristic < 0 (an annulus or a
///        disk has no geodesic-boundary metric);
///        InvalidInputError for a non-positive or non-finite length;
///        NumericalError if Newton does not converge within maxNewtonSteps (message carries the reached error).
HyperbolicMetricResult hyperbolicMetric(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths,
                                        const HyperbolicFlowOptions& options = {});

/// Σ of l̃ = 2 asinh(ℓ_ij e^{(u_i+u_j)/2}) over each boundary loop (per mesh.boundaryLoops()) for the Euclidean edge
/// lengths `lengths` (#E) and log scale factors u (#V): HyperbolicMetricResult::loopLengths at u.
std::vector<double> hyperbolicLoopLengths(const SurfaceMesh& mesh, const Eigen::VectorXd& lengths,
                                          const Eigen::VectorXd& u);

/// Length of the closed geodesic of the annulus {r < |z| < 1} in its complete hyperbolic metric:
/// L = 2π² / ln(1/r) (docs/math.md "Hyperbolic lengths"), increasing in r. \pre 0 < r < 1.
double annulusCoreGeodesicLength(double r);

}  // namespace conformod
