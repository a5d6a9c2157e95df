#include "conformod/shape/spectrum_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "interval_scan.h"

namespace conformod {
namespace {

double logOrMinusInf(double x) { return x > 0 ? std::log(x) : -std::numeric_limits<double>::infinity(); }

/// Whether d's reflection spectrum can be used (with `smooth`: its sampling uncertainty is known).
bool reflectionKnown(const ShapeDescriptor& d, bool smooth) {
  if (d.reflectionSpectrum.empty()) return false;
  if (!smooth) return true;
  const std::vector<double>& s = d.reflectionSamplingUncertainty;
  return s.size() == d.reflectionSpectrum.size() && std::none_of(s.begin(), s.end(), [](double u) { return std::isnan(u); });
}

/// The entries compared: the 8 energies, then the reflection energies when both descriptors have them.
struct Entries {
  std::vector<double> values;
  std::vector<Interval> intervals;   ///< the brackets, widened by the sampling uncertainty if smooth
  std::vector<double> sampling;      ///< the sampling uncertainty of each entry (0 unless smooth)
};

Entries entries(const ShapeDescriptor& d, bool smooth, bool reflection) {
  Entries e;
  for (std::size_t i = 0; i < d.invariants.size(); ++i) {
    e.values.push_back(d.invariants[i]);
    e.intervals.push_back(invariantInterval(d, i, 0, smooth));
    e.sampling.push_back(smooth ? d.samplingUncertainty[i] : 0);
  }
  for (std::size_t i = 0; reflection && i < d.reflectionSpectrum.size(); ++i) {
    const double s = smooth ? d.reflectionSamplingUncertainty[i] : 0;
    e.values.push_back(d.reflectionSpectrum[i]);
    e.intervals.push_back({d.reflectionSpectrumBounds[i].lo - s, d.reflectionSpectrumBounds[i].hi + s});
    e.sampling.push_back(s);
  }
  return e;
}

std::vector<Interval> onScale(std::vector<Interval> v, bool logScale) {
  if (logScale)
    for (Interval& i : v) i = {logOrMinusInf(i.lo), std::log(i.hi)};
  return v;
}

bool useReflection(const ShapeDescriptor& a, const ShapeDescriptor& b, bool smooth) {
  return reflectionKnown(a, smooth) && reflectionKnown(b, smooth) &&
         a.reflectionSpectrum.size() == b.reflectionSpectrum.size();
}

/// "energy 3 of the spectra" or "energy 2 of the reflection spectra" for entry i of `entries`.
std::string entryName(std::size_t i, std::size_t energies) {
  return i < energies ? "energy " + std::to_string(i + 1) + " of the spectra"
                      : "energy " + std::to_string(i - energies + 1) + " of the reflection spectra";
}

}  // namespace

double spectrumDistance(const ShapeDescriptor& a, const ShapeDescriptor& b, DistanceMetric metric) {
  const bool reflection = useReflection(a, b, false), logScale = metric == DistanceMetric::Log;
  double sum = 0;
  auto add = [&](const std::vector<double>& x, const std::vector<double>& y) {
    for (std::size_t i = 0; i < x.size() && i < y.size(); ++i) {
      const double diff = logScale ? logOrMinusInf(x[i]) - logOrMinusInf(y[i]) : x[i] - y[i];
      sum += diff * diff;
    }
  };
  add(a.invariants, b.invariants);
  if (reflection) add(a.reflectionSpectrum, b.reflectionSpectrum);
  return std::sqrt(sum);
}

ShapeComparison compareSpectra(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  const bool smooth = options.of == VerdictOf::Smooth;
  const bool reflection = useReflection(a, b, smooth);
  const Entries ea = entries(a, smooth, reflection), eb = entries(b, smooth, reflection);
  const bool widened = std::any_of(ea.sampling.begin(), ea.sampling.end(), [](double s) { return s > 0; }) ||
                       std::any_of(eb.sampling.begin(), eb.sampling.end(), [](double s) { return s > 0; });
  ShapeComparison c;
  c.metric = options.metric;
  c.distance = spectrumDistance(a, b, options.metric);
  const bool metricLog = options.metric == DistanceMetric::Log;
  c.distanceBounds = separableDistanceRange(onScale(ea.intervals, metricLog), onScale(eb.intervals, metricLog));
  c.rigorous = !widened;
  const char* intervals = widened ? "brackets widened by the sampling uncertainty" : "rigorous brackets";
  const std::string spectra = reflection ? "energy and reflection spectra" : "energy spectra";
  std::ostringstream why;
  why.precision(4);
  const IntervalScan scan = scanIntervals(onScale(ea.intervals, true), onScale(eb.intervals, true));
  const std::size_t energies = a.invariants.size();
  if (!scan.overlaps(ea.values.size())) {
    const std::size_t i = scan.disjoint;
    c.equivalent = Equivalence::No;
    why << entryName(i, energies) << " (" << ea.values[i] << " vs " << eb.values[i] << "): the " << intervals
        << " are disjoint (log gap " << scan.gap << "): the "
        << (widened ? "sampled smooth surfaces are not conformally equivalent, nor mirror images (estimate, not rigorous)"
                   : "piecewise-linear surfaces are not conformally equivalent, nor mirror images");
    c.reason = why.str();
    return c;
  }
  if (scan.widestHull <= options.tolerance) {
    c.equivalent = Equivalence::Yes;
    why << "the " << spectra << "' " << intervals << " overlap and their hull is " << scan.widestHull
        << " wide on the log scale (tolerance " << options.tolerance << "): equivalent within the uncertainty ("
        << ea.values.size() << " energies, not a proof of equivalence)";
  } else {
    c.equivalent = Equivalence::Undecided;
    why << "the " << spectra << "' " << intervals << " overlap but " << entryName(scan.widest, energies)
        << " is only known to a hull of width " << scan.widestHull << " on the log scale (tolerance "
        << options.tolerance << "); finer meshes narrow the brackets";
    c.hint = {"refine ({}) or raise {}", {{"refine_to", ""}, {"tolerance", ""}}};
  }
  if (a.loopCount > 0 && !reflection)
    why << "; the reflection spectrum of " << (reflectionKnown(a, smooth) ? "the second" : "the first")
        << " surface is unknown, so surfaces with isomorphic doubles are not told apart";
  c.reason = why.str();
  return c;
}

}  // namespace conformod
