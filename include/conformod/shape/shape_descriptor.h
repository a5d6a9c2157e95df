#pragma once
/// \file shape_descriptor.h
/// A ShapeDescriptor is what the shape layer knows about one surface: its topology class, its conformal
/// invariants, how precisely they are known, and the labelling that fixed them (which corners, which loop is
/// outer / concentric / axis). It is built from any ModuleReport (quadrilateral, annulus or circle domain), so
/// distances, the shape index and classification never look at a mesh again.
///
/// Invariant vector (docs/math.md "Conventions" and the section of each class):
///  - quadrilateral: [h], h the rectangle height for width 1 (corners p1..p4 as input ids);
///  - annulus: [r], the round-annulus inner radius (outer loop = longer loop in 3D);
///  - circle domain (n >= 3 loops): [r1, c2, r2, c3x, c3y, r3, ...] in the canonical normalization (mobius.h);
///  - torus (closed genus 1, class "torus/0"): [Re τ, Im τ], reduced with mirror images identified (torus.h);
///  - period matrix (closed genus >= 2, bordered genus >= 1; class "genus<g>/<loops>", e.g. "genus2/0", "genus1/1"):
///    the energy spectrum, the kPeriodMatrixSpectrumSize smallest energies of the harmonic forms with integer periods
///    (period_matrix.h; basis-free), increasing, each with its rigorous bracket in invariantBounds.
///
/// Precision:
///  - quadrilateral / annulus: `bounds` is the rigorous bracket of the module for the piecewise-linear surface
///    (docs/math.md "Rigorous bounds"); uncertainty[0] = max(hi − m, m − lo).
///  - circle domain: no rigorous bracket. uncertainty[i] is the Richardson error estimate of invariant i
///    (circle_domain_estimate.h: mesh vs its interpolatory subdivision, relative to the smooth surface sampled);
///    +inf when the estimate was skipped (--no-error-estimate) or the descriptor predates it (see
///    uncertaintySource). `quality` is the largest loop roundness; for 1-D kinds it is the bracket's relative
///    width (hi − lo)/m.
///  - torus: uncertainty = half-widths of a box about τ containing the rigorous enclosure box (bounds empty);
///    quality = max(box widths) / Im τ.
///  - period matrix: invariantBounds[i] is the rigorous bracket of energy i for the piecewise-linear surface (the same
///    order statistic of the dual and primal Gram matrices, docs/math.md "Period matrices"); uncertainty[i] =
///    max(hi − E, E − lo); quality = max (hi − lo)/E; bounds empty.
///  - samplingUncertainty (all kinds, when computed: describeWithSampling): the estimated distance of each invariant
///    from the smooth surface's (invariants/sampling_uncertainty.h); verdicts `--of smooth` widen the intervals above
///    by it (shape_distance.h VerdictOf).

#include <array>
#include <limits>
#include <utility>
#include <optional>
#include <string>
#include <vector>

#include "conformod/invariants/module.h"

namespace conformod {

struct CircleDomainResult;  // invariants/circle_domain.h

/// One boundary loop and the role it played in fixing the invariants.
struct LoopLabel {
  int minVertex = -1;     ///< smallest input vertex id on the loop: the loop's stable name
  int vertices = 0;       ///< vertices on the loop
  double length = 0;      ///< 3D length
  /// quadrilateral: "boundary"; annulus: "outer" / "inner"; circle domain: "outer", "concentric", "axis", "free".
  std::string role;
  double roundness = 0;   ///< circle domain: max radial deviation from the fitted circle (outer radius 1); else 0
  /// Circle domains with >= 3 loops: hyperbolic boundary length and its uncertainty (circle_domain.h); NaN when
  /// unknown (other kinds, --no-error-estimate for the uncertainty, index entries written before these fields).
  double hyperbolicLength = std::numeric_limits<double>::quiet_NaN();
  double hyperbolicLengthUncertainty = std::numeric_limits<double>::quiet_NaN();
};

/// Energies in a period-matrix descriptor: the spectrum the module computation reports.
inline constexpr std::size_t kPeriodMatrixSpectrumSize = PeriodMatrixOptions{}.spectrumSize;

struct ShapeDescriptor {
  ModuleKind kind = ModuleKind::Quadrilateral;
  int loopCount = 0;                       ///< boundary loops of the surface
  /// Period matrices: the genus of the surface itself (its class key "genus<g>/<loops>"); 0 for the other kinds.
  int genus = 0;
  std::vector<double> invariants;          ///< see the file comment; never empty for a valid descriptor
  std::vector<double> uncertainty;         ///< same length as invariants: half-width of each entry (>= 0, may be +inf)
  std::optional<Interval> bounds;          ///< quadrilateral / annulus: rigorous bracket of invariants[0]
  double quality = 0;                      ///< 1-D kinds: (hi − lo)/module; circle domain: max loop roundness
  std::vector<LoopLabel> loops;            ///< quadrilateral/annulus: topology order (decreasing length);
                                           ///< circle domain: outer, concentric, axis, then free circles
  std::optional<std::array<long long, 4>> corners;  ///< quadrilateral corners p1..p4 as input vertex ids
  /// Where `uncertainty` comes from: "bracket" (rigorous, quadrilateral / annulus), "richardson" (circle-domain
  /// error estimate), "none" (circle domain computed without the estimate: +inf), "roundness" (a circle-domain
  /// descriptor stored before the estimate existed; its loop roundness is no error bound, so it is read back
  /// with +inf uncertainty and the shape index recomputes it on the next add).
  std::string uncertaintySource = "bracket";
  /// Per invariant, the estimated distance from the mesh's value to the value of the smooth surface the mesh samples
  /// (invariants/sampling_uncertainty.h; 0 for circle domains, whose error estimate includes it). Empty, or NaN
  /// entries: unknown (not computed, or an index row stored before it), and a verdict about the smooth surface is
  /// then "undecided".
  std::vector<double> samplingUncertainty;
  /// Per invariant, the side of the invariant the smooth value lies on (SamplingUncertainty::side): +1 above, −1
  /// below, 0 either; empty: 0 for all. The smooth interval is widened by samplingUncertainty on that side only.
  std::vector<int> samplingSide;
  /// Period matrices: the rigorous bracket of each invariant (energy); empty for the other kinds.
  std::vector<Interval> invariantBounds;
  /// Period matrices, for display: the Siegel-reduced Ω (siegel_reduction.h) of the closed surface computed (the
  /// Schottky double's for a bordered surface: periodMatrixGenus() rows); empty for the other kinds.
  Eigen::MatrixXcd reducedPeriodMatrix;
  /// Bordered period-matrix surfaces (Schottky doubles with their reflection): the reflection spectrum, the
  /// smallest energies of the double's harmonic forms with zero periods on every reflection-invariant cycle
  /// (values of T⁻¹, Ω = H/2 + iT in the adapted basis; basis-free; period_matrix.h), increasing, with their rigorous
  /// brackets and (describeWithSampling) sampling uncertainties. It tells apart bordered surfaces whose doubles are
  /// isomorphic (annuli of moduli L and π²/L). Empty for the other kinds and for descriptors stored before it.
  std::vector<double> reflectionSpectrum;
  std::vector<Interval> reflectionSpectrumBounds;
  std::vector<double> reflectionSamplingUncertainty;  ///< empty or NaN entries: unknown
  /// The canonical form H'/2 + iT' of the adapted period matrix (reflection_basis.h canonicalReflectionForm), for
  /// display; empty when reflectionSpectrum is.
  Eigen::MatrixXcd canonicalReflectionForm;

  /// Period matrices: the genus of the closed surface whose Ω was computed, 2g + loops − 1 for a bordered surface
  /// (its Schottky double), g for a closed one; 0 for the other kinds.
  int periodMatrixGenus() const;
  /// Invariant vector length implied by kind and loop count: 1 for 1-D kinds, 3n − 6 for n >= 3 loops.
  static std::size_t expectedSize(ModuleKind kind, int loopCount);
  /// "quadrilateral/1", "annulus/2", "circle_domain/4", "torus/0", "genus2/0": the class two descriptors must share to
  /// be compared.
  std::string classKey() const;
  /// Whether invariant i is a radius/module (positive; compared on a log scale) rather than a centre coordinate.
  bool isRadiusEntry(std::size_t i) const;
  /// The labelling-free descriptor: the loops' hyperbolic lengths in decreasing order (with their uncertainties,
  /// +inf where unknown: an unknown uncertainty never decides a verdict). Empty unless every loop has a length.
  std::vector<std::pair<double, double>> sortedHyperbolicLengths() const;
  /// Whether every invariant has a known sampling uncertainty.
  bool hasSamplingUncertainty() const;
};

/// Descriptor of a computed module. Circle-domain reports are read through report.circleDomain (roles and
/// roundness per loop); a circle-domain report without it gets infinite uncertainties (any equivalence verdict
/// is then "undecided").
/// \throw InvalidRequestError if the report has no invariants or a non-finite one.
ShapeDescriptor describe(const ModuleReport& report);
/// The same with the sampling uncertainty (invariants/sampling_uncertainty.h: a second solve on the smooth
/// refinement of `mesh`), what verdicts about the smooth surface need; 0 when the request gives the metric
/// (ModuleRequest::intrinsicLengths: the cone metric is the surface, nothing is sampled). \pre report = computeModule(mesh, conn, ...).
/// \throw as describe(report); if the second solve fails (NumericalError), the sampling uncertainty is NaN (unknown).
ShapeDescriptor describeWithSampling(const ModuleReport& report, const TriangleMesh& mesh, const SurfaceMesh& conn);

/// Descriptor of a circle-domain computation (computeCircleDomain) directly; `topology` supplies the loop count.
/// For two loops it is an annulus descriptor with uncertainty from roundness and no rigorous bracket.
ShapeDescriptor describe(const CircleDomainResult& result, const TopologyInfo& topology);

/// Throws InvalidRequestError unless the descriptor is internally consistent (sizes, finite positive radii,
/// non-negative uncertainties, bracket containing the module). Used when reading descriptors back.
void validateDescriptor(const ShapeDescriptor& d);

/// Labelling (loops, corners) as a compact JSON object, and back (used by the index and the CLI).
std::string labellingToJson(const ShapeDescriptor& d);
/// Fills d.loops and d.corners. \throw InvalidInputError on malformed text.
void labellingFromJson(const std::string& json, ShapeDescriptor& d);

/// ModuleKind from "quadrilateral" / "annulus" / "circle_domain" / "torus" / "period_matrix".
/// \throw InvalidInputError otherwise.
ModuleKind moduleKindFromString(const std::string& name);

}  // namespace conformod
