#include "conformod/shape/spectrum_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "interval_scan.h"

namespace conformod {
namespace {

double logOrMinusInf(double x) { return x > 0 ? std::log(x) : -std::numeric_limits<double>::infinity(); }

/// Energy i's interval (invariantInterval: its bracket, widened by the sampling uncertainty if smooth), on the log
/// scale or not.
Interval energyInterval(const ShapeDescriptor& d, std::size_t i, bool logScale, bool smooth) {
  const Interval v = invariantInterval(d, i, 0, smooth);
  return logScale ? Interval{logOrMinusInf(v.lo), std::log(v.hi)} : v;
}

/// Every energy's interval (energyInterval).
std::vector<Interval> energyIntervals(const ShapeDescriptor& d, bool logScale, bool smooth) {
  std::vector<Interval> out;
  for (std::size_t i = 0; i < d.invariants.size(); ++i) out.push_back(energyInterval(d, i, logScale, smooth));
  return out;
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
  const bool metricLog = options.metric == DistanceMetric::Log;
  c.distanceBounds = separableDistanceRange(energyIntervals(a, metricLog, smooth), energyIntervals(b, metricLog, smooth));
  c.rigorous = !widened;
  const char* intervals = widened ? "brackets widened by the sampling uncertainty" : "rigorous brackets";
  std::ostringstream why;
  why.precision(4);
  const IntervalScan scan = scanIntervals(energyIntervals(a, true, smooth), energyIntervals(b, true, smooth));
  if (!scan.overlaps(a.invariants.size())) {
    const std::size_t i = scan.disjoint;
    c.equivalent = Equivalence::No;
    why << "energy " << i + 1 << " of the spectra (" << a.invariants[i] << " vs " << b.invariants[i] << "): the "
        << intervals << " are disjoint (log gap " << scan.gap << "): the "
        << (widened ? "sampled smooth surfaces are not conformally equivalent, nor mirror images (estimate, not rigorous)"
                   : "piecewise-linear surfaces are not conformally equivalent, nor mirror images");
    c.reason = why.str();
    return c;
  }
  const double widestHull = scan.widestHull;
  const std::size_t widest = scan.widest;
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
