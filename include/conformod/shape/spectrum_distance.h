#pragma once
/// \file spectrum_distance.h
/// Verdicts between period-matrix descriptors (closed genus >= 2, bordered genus >= 1: classes "genus<g>/<loops>")
/// by their energy spectra (docs/period-matrices.md "In the shape layer"; docs/math.md "Period matrices").
///
/// The spectrum E_1 <= ... <= E_8 (the smallest energies of harmonic forms with integer periods) does not depend on
/// the homology basis, the vertex numbering, scale or orientation (a mirror image has the same spectrum), so two
/// spectra are compared entry by entry with no reduction or matching:
///  - distance (Log, the default): sqrt(Σ_k log²(E_k(A) / E_k(B))), scale-free; L2: the Euclidean norm of the
///    differences (shape_distance.h computes both, as for the other classes);
///  - intervals: the rigorous bracket of each energy (the same order statistic of the dual and primal Gram matrices),
///    with `--of smooth` widened by the sampling uncertainty on both sides; a sampling uncertainty of 0 (a cone metric
///    given exactly, --lengths-from uv) leaves the verdict rigorous;
///  - "no" when some entry's two intervals are disjoint: the true spectra differ, so the surfaces are neither
///    conformally nor anti-conformally equivalent (rigorous for the piecewise-linear surfaces with --of mesh);
///  - "yes" when every entry's intervals overlap and their hull is at most `tolerance` wide on the log scale:
///    equivalent within the uncertainty (8 energies are not a complete invariant: a "yes" is not a proof);
///  - "undecided" otherwise (finer meshes narrow the brackets).
///
/// Bordered surfaces (Schottky doubles) also carry the reflection spectrum (shape_descriptor.h): its energies are
/// appended to the 8 entries (distance, intervals and scan alike) when both descriptors have it (with `--of smooth`:
/// with its sampling uncertainty), so surfaces whose doubles are isomorphic but which are not (annuli of moduli L and
/// π²/L) get a "no". Without it on either side the verdict is the energy spectrum's and the reason says so.

#include "conformod/shape/shape_distance.h"

namespace conformod {

/// The distance above (Log or L2 in `metric`), over the energies and, when both have it, the reflection spectrum.
double spectrumDistance(const ShapeDescriptor& a, const ShapeDescriptor& b, DistanceMetric metric);

/// The verdict above. \pre a and b are period-matrix descriptors of one class (requireComparable); with
/// options.of == Smooth both have a sampling uncertainty. options.metric is Log or L2 (resolvedMetric).
ShapeComparison compareSpectra(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options);

}  // namespace conformod
