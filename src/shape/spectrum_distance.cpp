#include "conformod/shape/spectrum_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace conformod {
namespace {

double logOrMinusInf(double x) { return x > 0 ? std::log(x) : -std::numeric_limits<double>::infinity(); }

/// Energy i's interval (invariantInterval: its bracket, widened by the sampling uncertainty if smooth), on the log
/// scale or not.
Interval energyInterval(const ShapeDescriptor& d, std::size_t i, bool logScale, bool smooth) {
  const Interval v = invariantInterval(d, i, 0, smooth);
  return logScale ? Interval{logOrMinusInf(v.lo), std::log(v.hi)} : v;
}

/// The range of the distance over all spectra inside both descriptors' intervals (it separates per entry).
Interval distanceRange(const ShapeDescriptor& a, const ShapeDescriptor& b, bool logScale, bool smooth) {
  double minSq = 0, maxSq = 0;
  for (std::size_t i = 0; i < a.invariants.size(); ++i) {
    const Interval ia = energyInterval(a, i, logScale, smooth), ib = energyInterval(b, i, logScale, smooth);
    const double gap = std::max({0.0, ia.lo - ib.hi, ib.lo - ia.hi});
    const double spread = std::max(ia.hi - ib.lo, ib.hi - ia.lo);
    minSq += gap * gap;
    maxSq += spread * spread;
  }
  return {std::sqrt(minSq), std::sqrt(maxSq)};
}

/// Whether some energy's sampling uncertainty is positive (a given cone metric has none: nothing is sampled).
bool sampled(const ShapeDescriptor& d) {
  return std::any_of(d.samplingUncertainty.begin(), d.samplingUncertainty.end(), [](double s) { return s > 0; });
}

}  // namespace

ShapeComparison compareSpectra(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  const bool smooth = options.of == VerdictOf::Smooth;
  const bool widened = smooth && (sampled(a) || sampled(b));  // else the smooth verdict is the mesh's
  ShapeComparison c;
  c.metric = options.metric;
  c.distance = shapeDistanceUnchecked(a, b, options.metric);
  c.distanceBounds = distanceRange(a, b, options.metric == DistanceMetric::Log, smooth);
  c.rigorous = !widened;
  const char* intervals = widened ? "brackets widened by the sampling uncertainty" : "rigorous brackets";
  std::ostringstream why;
  why.precision(4);
  double widestHull = 0;
  std::size_t widest = 0;
  for (std::size_t i = 0; i < a.invariants.size(); ++i) {
    const Interval ia = energyInterval(a, i, true, smooth), ib = energyInterval(b, i, true, smooth);
    const double gap = std::max(ib.lo - ia.hi, ia.lo - ib.hi);
    if (gap > 0) {
      c.equivalent = Equivalence::No;
      why << "energy " << i + 1 << " of the spectra (" << a.invariants[i] << " vs " << b.invariants[i] << "): the "
          << intervals << " are disjoint (log gap " << gap << "): the "
          << (widened ? "sampled smooth surfaces are not conformally equivalent, nor mirror images (estimate, not rigorous)"
                     : "piecewise-linear surfaces are not conformally equivalent, nor mirror images");
      c.reason = why.str();
      return c;
    }
    const double hull = std::max(ia.hi, ib.hi) - std::min(ia.lo, ib.lo);
    if (!(hull <= widestHull)) {
      widestHull = hull;
      widest = i;
    }
  }
  if (widestHull <= options.tolerance) {
    c.equivalent = Equivalence::Yes;
    why << "the energy spectra's " << intervals << " overlap and their hull is " << widestHull
        << " wide on the log scale (tolerance " << options.tolerance
        << "): equivalent within the uncertainty (8 energies, not a proof of equivalence)";
  } else {
    c.equivalent = Equivalence::Undecided;
    why << "the energy spectra's " << intervals << " overlap but energy " << widest + 1
        << " is only known to a hull of width " << widestHull << " on the log scale (tolerance " << options.tolerance
        << "); finer meshes narrow the brackets";
    c.hint = {"refine ({}) or raise {}", {{"refine_to", ""}, {"tolerance", ""}}};
  }
  c.reason = why.str();
  return c;
}

}  // namespace conformod
