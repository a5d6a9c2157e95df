#pragma once
/// \file circle_domain_estimate.h
/// Discretisation-error estimate of every circle-domain invariant (centres, radii, the invariant vector r1, c2,
/// r2, c3x, c3y, r3, ...) relative to the smooth surface the mesh samples: the circle domain is computed a second
/// time on the interpolatory subdivision of the mesh (mesh/interpolatory_subdivision.h: old vertices kept, new ones
/// on the surface and boundary curves fitted through their neighbours, mesh size h/2), so both error sources, the
/// discrete flow and the piecewise-linear approximation of the surface, shrink by ~4, and the two values of each
/// quantity are combined by Richardson extrapolation (error_estimate.h) with order p = kCircleDomainErrorOrder.
///
/// The subdivided mesh keeps the old vertices first, so the coarse run's loop roles are passed to the second run
/// explicitly (outer, concentric and axis loops by a vertex; free circles matched by their smallest input id):
/// each invariant is compared with itself even where the labelling rule would order two loops differently.
///
/// Reported value and error: the *coarse* value (the one the map, the circles and the picture show) with the
/// estimate of its own error, kCircleDomainErrorSafety · |x_h − x_{h/2}| · 2^p / (2^p − 1). Validated in
/// tests/test_circle_domain_estimate.cpp against the smooth exact values of exact circle domains (planar, Möbius
/// images, univalent images, spherical lifts, rolls onto a cylinder, inversions) over three mesh sizes; the measured
/// coverage, order and the choice of the safety factor are in docs/estimate-validation.md.

#include <string>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

/// Convergence order of the invariants' error (against the smooth domain) under interpolatory subdivision (measured
/// median 2.04, see the test).
inline constexpr double kCircleDomainErrorOrder = 2;
/// Factor on the Richardson estimate, from the measured spread of the error's decay. With ρ = e_{h/2} / e_h the ratio
/// of the true errors on a mesh and on its subdivision, the estimate is safety · (4/3) · |1 − ρ| times the true error
/// (ρ = 1/4 for an exact order 2). It covers the error where |1 − ρ| >= 3 / (4 · safety) and overstates it more than
/// 10× where |1 − ρ| > 7.5 / safety. Measured on the test's domains (201 pairs (h, h/2) and (h/2, h/4),
/// bench/bench_circle_domain_coverage --set test --third, with the O(h⁶) boundary scheme of the subdivision):
/// |1 − ρ| has 5 % quantile 0.443, median 0.76, 99 % quantile 1.88; 0.75 / 0.443 = 1.69 → 1.7 covers down to the
/// 5 % quantile and overstates only above the 99 % one (7.5 / 1.7 = 4.4). (An O(h⁴) boundary scheme spreads
/// wider, 5 % quantile 0.337 and 99 % 3.3, and would need 2.25.)
inline constexpr double kCircleDomainErrorSafety = 1.7;

/// The mesh size from which the estimate was validated not to overstate the error more than 10×: on the three sets
/// of exact domains (unit-disk circle domains with holes of ~40 % of the area, their conformal images), none of the
/// invariants of meshes with at least this many vertices is overstated more than 10×; below it 4 of 846 are (0.5 %,
/// up to 300×: the subdivision's reconstruction of a curved surface or of a strongly distorted loop is then as far
/// from the smooth one as the discretisation error). docs/math.md "Error estimate".
inline constexpr int kCircleDomainEstimateValidatedVertices = 800;

/// The estimated error of a circle-domain quantity computed as `coarse` on the mesh and `fine` on its interpolatory
/// subdivision (the formula, its order and safety factor: docs/math.md "Error estimate").
double circleDomainUncertainty(double coarse, double fine);

/// Interpolatory subdivision of `mesh` (mesh/interpolatory_subdivision.h; subdivideMidpoint's connectivity):
/// internal vertices 0..#V−1 keep their ids, positions and input ids; the new vertices get input ids above every input id, so every boundary loop keeps its
/// smallest input id (its name) and every diagnostic naming a vertex still names an input vertex. `corners`
/// (internal ids): where the boundary curves may have corners (subdivideInterpolatory).
TriangleMesh subdivideTriangleMesh(const TriangleMesh& mesh, const std::vector<int>& corners = {});

/// The mesh of the estimate's second solves (the hyperbolic lengths' and the circle domain's), built once per run.
struct EstimateMesh {
  TriangleMesh mesh;  ///< old vertices first, with their ids
  SurfaceMesh conn;
};
/// The one place that chooses the estimate's fine mesh: today the midpoint subdivision (subdivideTriangleMesh).
EstimateMesh estimateFineMesh(const TriangleMesh& mesh);

/// Runs `solve` (a second solve on `fine`) and names that mesh in the message of a NumericalError it throws (which
/// stage of that solve stopped, and how far it got, is in the message already), rethrown as a NumericalError.
template <class Solve>
auto solveOnSubdivision(const Solve& solve, const EstimateMesh& fine) {
  try {
    return solve();
  } catch (const NumericalError& e) {
    throw NumericalError("error estimate, solve on the " + std::to_string(fine.mesh.V.rows()) +
                         "-vertex subdivision: " + e.what());
  }
}

/// A vertex function of `coarse` carried to `fine`, the warm start of the fine solves: old vertices keep their
/// values, each edge midpoint gets the mean of its edge's ends (subdivideMidpoint's face layout, generators.h).
/// The log scale factors of both flows are smooth, so this start is within O(h²) of the fine solution.
/// Returns an empty vector (a cold start) if `fine` does not have that layout.
Eigen::VectorXd prolongToSubdivision(const Eigen::VectorXd& u, const TriangleMesh& coarse, const TriangleMesh& fine);

/// Options for a run on a refinement of `mesh` (old vertices first) that gives the loops the roles they have in
/// `reference`: outer, concentric and axis loops passed by one of their vertices, the free loops in loop order
/// (no hyperbolic solve: the roles are known; CircleDomainOptions::hyperbolicLabelling); no nested estimate.
CircleDomainOptions optionsWithRolesOf(const CircleDomainResult& reference, const SurfaceMesh& conn,
                                       const CircleDomainOptions& options);

/// The invariant vector of `other` (a run with the roles of optionsWithRolesOf) in the circle order of
/// `reference`: free circles are matched by their smallest input id.
/// \throw NumericalError if a loop of `reference` has no counterpart in `other`.
std::vector<double> invariantsInOrderOf(const CircleDomainResult& other, const CircleDomainResult& reference);

/// Fills result.uncertainty, every circle's centre/radius uncertainty and result.estimate from a second solve on
/// the interpolatory subdivision `fine` = estimateFineMesh(mesh), warm-started from result.u and with the roles of result.
/// \pre result = computeCircleDomain(mesh, conn, options without the estimate).
/// \throw NumericalError if the second flow does not converge (the same failure as the first, on a finer mesh).
void estimateCircleDomainError(CircleDomainResult& result, const TriangleMesh& mesh, const SurfaceMesh& conn,
                               const CircleDomainOptions& options, const EstimateMesh& fine);

}  // namespace conformod
