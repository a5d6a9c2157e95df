#pragma once
/// \file shape_distance.h
/// Distances between shape descriptors of the same class and loop count, and an honest equivalence verdict.
///
/// Metrics:
///  - DistanceMetric::L2: the paper's distance (Zeng, Lui, Gu, Yau), the Euclidean norm of the difference of the
///    invariant vectors, ‖a − b‖₂. For quadrilaterals it is not symmetric under reciprocity:
///    |h1 − h2| ≠ |1/h1 − 1/h2|, so the same pair of shapes gets a different distance when its corners are
///    relabelled by a quarter turn, and it weighs a thin strip (h = 50 vs 51) like a square (h = 1 vs 2).
///  - DistanceMetric::Log (default): Euclidean norm after mapping every radius/module entry x to log x (centre
///    coordinates unchanged). For quadrilaterals and annuli this is |log m1 − log m2|: symmetric under
///    reciprocity (h ↦ 1/h), scale-free, and for annuli 2π times the difference of the ring moduli
///    −log(r)/(2π). Both metrics satisfy the triangle inequality (each is a Euclidean norm of a fixed
///    coordinate transform of the invariant vector).
///  - Tori: Log is the hyperbolic (Poincaré) distance between the reduced τ's, minimised over their SL(2, Z) and
///    mirror images (moduliDistance, torus.h): the distance on the moduli space, which for τ = iy₁, iy₂ is
///    |log y₁ − log y₂| like the 1-D kinds. L2 is |τ₁ − τ₂| of the reduced values.
///
/// Equivalence (compareShapes) uses intervals, not just the distance: each entry of each descriptor is an
/// interval, on the log scale for radius entries:
///  - with a rigorous bracket (quadrilateral, annulus): the bracket itself;
///  - without one (circle domains): [x − u, x + u], u the Richardson error estimate of the entry
///    (circle_domain_estimate.h; relative to the piecewise-linear surface, validated against exact domains), so
///    verdicts for circle domains are estimates, not proofs (rigorous = false). An entry without an estimate
///    (--no-error-estimate, or a descriptor stored before the estimate) has u = +inf: never "yes" nor "no".
///    `discretizationAllowance` (default 0: none) optionally widens these intervals to a least half-width
///    (relative for radii, absolute for centres).
///  - No: some entry's two intervals are disjoint. For quadrilaterals and annuli this is rigorous: the two
///    piecewise-linear surfaces (with these labellings) are not conformally equivalent.
///  - Yes: every entry's intervals overlap and their hull is at most `tolerance` wide: every pair of values
///    consistent with both computations is within the tolerance (relative, for radii).
///  - Undecided: the intervals overlap but are too wide to tell (quadrilaterals/annuli: refine with --refine-to;
///    circle domains: a finer mesh; or raise the tolerance).
///  - Matched (circle domains, the default): the same interval rules on the coordinates of the closest loop
///    correspondence, each side's intervals propagated from its stored vector through that correspondence's
///    Möbius renormalisation, in the best-conditioned of three normalisations of it (its minimising role triple,
///    A's stored roles, B's stored roles); "no" only if no correspondence at all lets the intervals overlap
///    (docs/verdicts.md).
///  - Period matrices (classes "genus<g>/<loops>"): entry by entry on the energy spectra, each energy's rigorous
///    bracket as its interval (spectrum_distance.h).
///  - Tori (rigorous): each enclosure box lies within hyperbolic distance ρ of its τ (the farthest box corner), so
///    the moduli-space distance of the true values is within d ± (ρ₁ + ρ₂) by the triangle inequality: "no" when
///    d > ρ₁ + ρ₂, "yes" when d + ρ₁ + ρ₂ <= tolerance.

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "conformod/errors.h"
#include "conformod/invariants/planar_map.h"
#include "conformod/shape/shape_descriptor.h"

namespace conformod {

///  - DistanceMetric::Hyperbolic: labelling-free, the Euclidean norm of the difference of the loops' hyperbolic
///    lengths sorted in decreasing order (circle domains with >= 3 loops; circle_domain.h). It needs no Möbius
///    normalization; its verdict uses the length intervals L ± uncertainty (widened to the relative
///    discretization allowance) in place of the invariant vector's.
///  - DistanceMetric::Matched: labelling-free, the Log metric minimised over every correspondence of the loops and
///    the mirror image (circle_domain_matching.h): invariant under relabelling, Möbius maps and orientation
///    reversal, continuous across ties. Circle domains with 3..kMaxMatchedLoops loops; other kinds have a single
///    labelling up to what Log already identifies, so Matched is Log for them.
///  - DistanceMetric::Auto (the default): Matched for circle domains with 3..kMaxMatchedLoops loops, Log otherwise.
enum class DistanceMetric { L2, Log, Hyperbolic, Matched, Auto };
/// "l2" / "log" / "hyperbolic" / "matched" / "auto".
std::string toString(DistanceMetric metric);
/// \throw InvalidRequestError (InvalidValue) for anything but "l2" / "log" / "hyperbolic" / "matched" / "auto".
DistanceMetric distanceMetricFromString(const std::string& name);
/// The metric actually used for descriptors of d's class: Auto resolved, Matched is Log outside circle domains.
DistanceMetric resolvedMetric(DistanceMetric metric, const ShapeDescriptor& d);

/// \throw InvalidRequestError (CLI exit 4) if the descriptors differ in class or loop count, with a message
/// saying which (e.g. "cannot compare a quadrilateral (1 loop) with an annulus (2 loops): ...").
void requireComparable(const ShapeDescriptor& a, const ShapeDescriptor& b);

/// Distance of the invariant vectors (or of the sorted hyperbolic lengths). \throw InvalidRequestError as
/// requireComparable, or for DistanceMetric::Hyperbolic when a descriptor has no hyperbolic lengths.
double shapeDistance(const ShapeDescriptor& a, const ShapeDescriptor& b, DistanceMetric metric = DistanceMetric::Log);

/// Same as shapeDistance without the comparability check (\pre same class and size); for hot loops.
double shapeDistanceUnchecked(const ShapeDescriptor& a, const ShapeDescriptor& b, DistanceMetric metric);

/// What a verdict is about (docs/sampling-uncertainty.md):
///  - Smooth: the smooth surfaces the meshes sample. Each entry's interval (bracket, or x ± error estimate) is
///    widened by the descriptor's sampling uncertainty on both sides; never rigorous. A descriptor without a sampling
///    uncertainty makes the verdict "undecided". The default of `compare`, `index query/classify` and Python.
///  - Mesh: the piecewise-linear surfaces themselves (rigorous brackets for quadrilaterals, annuli and tori).
///    The library's default (ComparisonOptions), for descriptors built without a mesh at hand.
/// Circle domains: their error estimate is relative to the smooth surface through the vertices already; the smooth
/// verdict adds only the other reading of linearly interpolated boundary samples (sampling_uncertainty.h).
enum class VerdictOf { Smooth, Mesh };
/// "smooth" / "mesh".
std::string toString(VerdictOf of);
/// \throw InvalidRequestError (InvalidValue) for anything but "smooth" / "mesh".
VerdictOf verdictOfFromString(const std::string& name);

enum class Equivalence { Yes, No, Undecided };
/// "yes" / "no" / "undecided".
std::string toString(Equivalence e);

struct ComparisonOptions {
  DistanceMetric metric = DistanceMetric::Auto;
  /// Largest hull width (log scale for radii/modules, i.e. relative; absolute for centre coordinates) for "yes".
  /// 0.05: unrefined brackets of 10K–50K-vertex scans are 1–4 % wide, so an identical shape is "yes" without
  /// --refine-to; tighten it together with refinement for finer distinctions.
  double tolerance = 0.05;
  /// Circle domains (no rigorous bracket): least half-width of each invariant's interval (0: the error estimate
  /// alone), see the file comment.
  double discretizationAllowance = 0;
  VerdictOf of = VerdictOf::Mesh;  ///< front ends default to Smooth
};

struct ShapeComparison {
  double distance = 0;          ///< in options.metric
  Interval distanceBounds;      ///< range of the distance over all values inside both descriptors' intervals
  Equivalence equivalent = Equivalence::Undecided;
  bool rigorous = false;        ///< the verdict rests on rigorous brackets (quadrilateral / annulus / torus / period
                                ///< matrix, of the mesh)
  VerdictOf of = VerdictOf::Mesh;  ///< what the verdict is about
  std::string reason;           ///< one sentence explaining the verdict
  /// What could decide an undecided verdict (empty if nothing), naming request fields for the front end to render:
  /// explanation() joins it to `reason`.
  FieldText hint;
  DistanceMetric metric = DistanceMetric::Log;  ///< the metric used (resolvedMetric of the options')
  /// Matched metric: the minimising correspondence, one pair per loop in A's roles (outer, concentric, axis, then
  /// free): A's loop → B's loop, each named by its min_vertex.
  struct LoopPair {
    int a = -1, b = -1;
    std::string role;
  };
  std::vector<LoopPair> correspondence;
  bool mirrored = false;        ///< Matched: B matches A's mirror image (faces' orientation reversed)
};

/// The reason of a comparison and its hint, fields named by `name`: "<reason>; <hint>" ("...; refine (--refine-to)
/// or raise --tolerance" in the CLI's words).
std::string explanation(const ShapeComparison& c, FieldNamer name = &libraryFieldName);

/// The interval of invariant i of a descriptor (value space), the one place it is built: the rigorous bracket, or
/// x ± u (u the error estimate) widened to the allowance (relative for radii, absolute for centres), and never
/// narrower than kRoundingFloorUlps ulps of the value's scale (|x| for radii, max(1, |x|) for centres: the outer
/// circle is the unit), so rounding cannot decide a verdict.
/// With `smooth`, widened by the sampling uncertainty on the side(s) the smooth value may lie on (samplingSide: both
/// where 0 or absent) (\pre d.hasSamplingUncertainty()).
Interval invariantInterval(const ShapeDescriptor& d, std::size_t i, double allowance, bool smooth = false);
inline constexpr double kRoundingFloorUlps = 16;

/// The matched distance with one side's orbit built once, for scans over many descriptors (not thread-safe).
class MatchedDistance {
 public:
  /// \throw InvalidRequestError unless `query` is a circle domain with 3..kMaxMatchedLoops loops.
  explicit MatchedDistance(const ShapeDescriptor& query);
  ~MatchedDistance();
  MatchedDistance(const MatchedDistance&) = delete;
  MatchedDistance& operator=(const MatchedDistance&) = delete;
  /// The distance to `other` (same class), or +inf when it is >= cutoff.
  double operator()(const ShapeDescriptor& other, double cutoff = std::numeric_limits<double>::infinity()) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// \throw InvalidRequestError as requireComparable.
ShapeComparison compareShapes(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options = {});

}  // namespace conformod
