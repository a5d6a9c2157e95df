#pragma once
/// \file sampling_uncertainty.h
/// Sampling uncertainty: an estimate of how far each invariant of a mesh is from the invariant of the smooth surface
/// the mesh samples (docs/sampling-uncertainty.md). The brackets of quadrilaterals, annuli and tori are rigorous for
/// the piecewise-linear (PL) surface; two meshings of one smooth surface are two PL surfaces whose invariants differ
/// by O(h²). The module is computed a second time on the interpolatory subdivision of the mesh
/// (mesh/interpolatory_subdivision.h: old vertices kept, new ones on the smooth surface and boundary curves through
/// them, the boundary broken at the quadrilateral's corners and at the kinks of polygonal loops, so a polygon stays
/// itself), and the pair of values is extrapolated (error_estimate.h, order 2):
///   x* ≈ x_{h/2} + (x_{h/2} − x_h) / 3,   uncertainty = kSamplingSafety · |x_reported − x*|
/// where x_h, x_{h/2} are solved with the same elements (P1 by default: the fine P1 solve has as many unknowns as
/// the mesh's P2 one) and x_reported is the module the report gives (P2 by default). The interval of the smooth
/// value is the PL bracket widened by the uncertainty on both sides (shape_distance.h, "--of smooth").
///
/// Circle domains: their error estimate (circle_domain_estimate.h) is relative to the smooth surface through the
/// mesh's vertices (the same subdivision), so their sampling uncertainty is 0 on top of it ("error_estimate"), or
/// unknown (NaN) without the estimate, unless some boundary vertices are *linearly interpolated samples*: a run of
/// 1..kMaxInterpolatedRun consecutive loop vertices on the straight segment between their two neighbouring samples
/// (a mesher's Steiner points on a chord, the new vertices of a midpoint subdivision), where the loop turns by at
/// most kChordMaxTurning at both ends (measured between samples; a polygon's corners turn more, and its straight
/// sides stay sides). Such vertices say nothing about the curve between the
/// samples: the surface may be the polygon or the smooth curve through the other samples. Both readings are
/// covered: the circle domain is solved again with those vertices moved onto the curve through the other samples
/// (withInterpolatedBoundarySamplesOnCurves), uncertainty = |x_mesh − x_curved| and side = sign(x_curved − x_mesh):
/// the smooth interval is the hull of both readings with the error estimate u, [x − u, x + u + s] or
/// [x − u − s, x + u] (no safety factor: x_curved is a second reading, not an extrapolation;
/// "interpolated_boundary_samples"; docs/sampling-uncertainty.md "Circle domains"). Not detected:
/// chords mapped by a non-affine map afterwards (a 3D inversion of such a mesh bends them into arcs).
///
/// Validated, not assumed: bench/bench_sampling_uncertainty + bench/sampling_uncertainty.py (designed-on and
/// held-out surfaces with exact smooth values), tests/test_sampling_uncertainty.cpp.

#include <string>
#include <vector>

#include "conformod/invariants/module.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

/// Order of the error of the mesh's value against the smooth surface's (discretisation and PL approximation).
inline constexpr double kSamplingErrorOrder = 2;
/// Factor on |x_reported − x*|; derived on the designed-on set (docs/sampling-uncertainty.md "Safety factor").
inline constexpr double kSamplingSafety = 1.9;

/// The mesh size from which the estimate covers: on the designed-on and held-out sets every invariant of a mesh with
/// at least this many vertices is covered; the 3 misses of 93 are meshes of 36, 70 and 84 vertices (revolution
/// annuli with 12–14 vertices around, where the error decays by only 1.3–1.4 under subdivision instead of 4).
inline constexpr int kSamplingValidatedVertices = 100;

/// Relative tolerance of "on the segment" for a linearly interpolated boundary sample (|cross| <= tol · |pq|²):
/// rounding of coordinates that were computed as p + t (q − p); a sample of a curve with turning angle θ has 2θ.
inline constexpr double kInterpolatedSampleTolerance = 1e-9;
/// Longest run of consecutive interpolated boundary samples read as a chord of a curve (3: a chord with a Steiner
/// point, midpoint-subdivided); longer straight runs are straight sides.
inline constexpr int kMaxInterpolatedRun = 3;
/// Largest turning angle (between samples) at either end of a chord read as a chord of a curve: 1 rad, a loop of 7
/// samples; a hexagon's corners (π/3) and sharper ones keep their sides straight.
inline constexpr double kChordMaxTurning = 1.0;

struct SamplingOptions {
  /// Lagrange order of the mesh/subdivision pair (quadrilaterals, annuli): 1 or 2. Tori are P1 throughout.
  int order = 1;
};

struct SamplingUncertainty {
  bool computed = false;
  /// "subdivision" (the second solve), "error_estimate" (circle domains: included in their uncertainty, 0 here),
  /// "interpolated_boundary_samples" (circle domains with such samples: the second reading, file comment),
  /// "given_metric" (the edge lengths are the input, e.g. lengths_from uv: the mesh is the surface, 0),
  /// "none" (circle domain without the error estimate: NaN).
  std::string source = "none";
  std::vector<double> uncertainty;    ///< per invariant, estimate of |x_reported − x_smooth| (>= 0; NaN: unknown)
  /// Per invariant, the side of x_reported the smooth value lies on: +1 above, −1 below, 0 either (the default;
  /// empty: 0 for all). Nonzero only for "interpolated_boundary_samples" (the side of the second reading).
  std::vector<int> side;
  std::vector<double> extrapolated;   ///< per invariant, the Richardson value x* (empty for circle domains)
  std::vector<double> coarseValues;   ///< the mesh's values with the pair's elements
  std::vector<double> fineValues;     ///< the subdivision's values
  /// A Schottky double's reflection spectrum (period_matrix.h reflectionSpectrumEnergies), estimated as the
  /// invariants are; empty for the other surfaces.
  std::vector<double> reflectionUncertainty;
  int order = 0;                      ///< elements of the pair
  int fineVertices = 0;
  int interpolatedBoundaryVertices = 0;  ///< circle domains: linearly interpolated boundary samples moved (above)
  bool belowValidatedSize = false;    ///< the mesh has fewer than kSamplingValidatedVertices vertices
  double safety = kSamplingSafety;
  double seconds = 0;                 ///< the extra solves' time
};

/// The mesh of the second solve: the interpolatory subdivision of normalizedMesh(mesh) with the boundary broken at
/// the quadrilateral's corners and the loops' kinks (boundaryKinks); old vertices keep their ids and input ids.
TriangleMesh smoothRefinement(const TriangleMesh& mesh, const SurfaceMesh& conn, const ModuleReport& report);

/// `mesh` with its linearly interpolated boundary samples (file comment) moved onto the curve through the other
/// samples: the mean of their nearest points on the circles through the two samples before and after each chord
/// (exact on circles; a sample triple on a line keeps that side straight). `moved`: how many vertices moved.
TriangleMesh withInterpolatedBoundarySamplesOnCurves(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                     int* moved = nullptr);

/// Sampling uncertainty of `report` = computeModule(mesh, conn, report.request).
/// \throw NumericalError if a solve on the subdivision fails; InvalidRequestError for an order other than 1 or 2.
SamplingUncertainty estimateSamplingUncertainty(const TriangleMesh& mesh, const SurfaceMesh& conn,
                                                const ModuleReport& report, const SamplingOptions& options = {});

}  // namespace conformod
