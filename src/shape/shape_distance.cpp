#include "conformod/shape/shape_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "conformod/errors.h"
#include "conformod/invariants/torus.h"

namespace conformod {
namespace {


std::string describeClass(const ShapeDescriptor& d) {
  const std::string loops = std::to_string(d.loopCount) + (d.loopCount == 1 ? " loop" : " loops");
  switch (d.kind) {
    case ModuleKind::Quadrilateral: return "a quadrilateral (" + loops + ")";
    case ModuleKind::Annulus: return "an annulus (" + loops + ")";
    case ModuleKind::CircleDomain: return "a circle domain (" + loops + ")";
    case ModuleKind::Torus: return "a torus (closed, genus 1)";
    case ModuleKind::PeriodMatrix: return "a surface with a period matrix";
  }
  return "an unknown shape";
}

/// Coordinate in which entry i is compared: log for radii/modules under the Log metric (and for verdicts).
double coordinate(const ShapeDescriptor& d, std::size_t i, double x, bool logScale) {
  if (!logScale || !d.isRadiusEntry(i)) return x;
  return x > 0 ? std::log(x) : -std::numeric_limits<double>::infinity();
}

/// Entry i as an interval in the comparison coordinate: the rigorous bracket, or x ± u (u the error estimate)
/// widened to the optional allowance (relative for radii, absolute for centres) when there is none.
Interval entryInterval(const ShapeDescriptor& d, std::size_t i, bool logScale, double allowance) {
  double lo, hi;
  const double x = d.invariants[i];
  if (i == 0 && d.bounds) {
    lo = d.bounds->lo;
    hi = d.bounds->hi;
  } else {
    lo = x - d.uncertainty[i];
    hi = x + d.uncertainty[i];
    if (!d.bounds && allowance > 0) {
      lo = std::min(lo, d.isRadiusEntry(i) ? x * std::exp(-allowance) : x - allowance);
      hi = std::max(hi, d.isRadiusEntry(i) ? x * std::exp(allowance) : x + allowance);
    }
  }
  return {coordinate(d, i, lo, logScale), coordinate(d, i, hi, logScale)};
}

std::complex<double> tauOf(const ShapeDescriptor& d) { return {d.invariants[0], d.invariants[1]}; }

/// Hyperbolic radius of a torus descriptor's box about its τ: the farthest corner (the distance from a point is
/// quasi-convex, so its maximum over a rectangle is at a corner). Infinite if the box leaves the half plane.
double torusBoxRadius(const ShapeDescriptor& d) {
  const double x = d.invariants[0], y = d.invariants[1], ux = d.uncertainty[0], uy = d.uncertainty[1];
  if (!(y - uy > 0) || !std::isfinite(ux) || !std::isfinite(uy)) return std::numeric_limits<double>::infinity();
  (void)x;
  double rho = 0;
  for (double cy : {y - uy, y + uy})  // corners (x ± ux, cy): the same distance for both signs
    rho = std::max(rho, std::acosh(1 + (ux * ux + (cy - y) * (cy - y)) / (2 * y * cy)));
  return rho;
}

/// The sorted hyperbolic lengths, or InvalidRequestError naming why there are none.
std::vector<std::pair<double, double>> hyperbolicLengthsOf(const ShapeDescriptor& d) {
  auto l = d.sortedHyperbolicLengths();
  if (l.empty())
    throw InvalidRequestError("--metric hyperbolic needs hyperbolic boundary lengths: circle domains with >= 3 loops "
                              "(index entries written before they existed have none; re-add them)");
  return l;
}

/// Verdict and distance range for DistanceMetric::Hyperbolic: entry i is the interval L_i ± u_i (sorted lengths),
/// widened to the relative discretization allowance; compared on the log scale like radii.
ShapeComparison compareHyperbolic(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  const auto la = hyperbolicLengthsOf(a), lb = hyperbolicLengthsOf(b);
  ShapeComparison c;
  c.distance = shapeDistanceUnchecked(a, b, DistanceMetric::Hyperbolic);
  auto interval = [&](const std::pair<double, double>& l) {
    return Interval{std::min(l.first - l.second, l.first * std::exp(-options.discretizationAllowance)),
                    std::max(l.first + l.second, l.first * std::exp(options.discretizationAllowance))};
  };
  double minSq = 0, maxSq = 0, widestHull = 0;
  std::ostringstream why;
  why.precision(4);
  for (std::size_t i = 0; i < la.size(); ++i) {
    const Interval ia = interval(la[i]), ib = interval(lb[i]);
    const double gap = std::max({0.0, ia.lo - ib.hi, ib.lo - ia.hi});
    const double spread = std::max(ia.hi - ib.lo, ib.hi - ia.lo);
    minSq += gap * gap;
    maxSq += spread * spread;
    if (gap > 0 && c.equivalent != Equivalence::No) {
      c.equivalent = Equivalence::No;
      why << "hyperbolic length " << i << " (sorted) differs by more than both uncertainty intervals (gap " << gap
          << "; Richardson estimate and discretization allowance, not rigorous)";
    }
    widestHull = std::max(widestHull, std::log(std::max(ia.hi, ib.hi) / std::max(1e-300, std::min(ia.lo, ib.lo))));
  }
  c.distanceBounds = {std::sqrt(minSq), std::sqrt(maxSq)};
  if (c.equivalent != Equivalence::No) {
    c.equivalent = widestHull <= options.tolerance ? Equivalence::Yes : Equivalence::Undecided;
    why << "the sorted hyperbolic lengths' uncertainty intervals overlap; widest hull " << widestHull
        << " (log scale, tolerance " << options.tolerance << ")";
  }
  c.reason = why.str();
  return c;
}

}  // namespace

std::string toString(DistanceMetric metric) {
  switch (metric) {
    case DistanceMetric::L2: return "l2";
    case DistanceMetric::Log: return "log";
    case DistanceMetric::Hyperbolic: return "hyperbolic";
  }
  return "unknown";
}

DistanceMetric distanceMetricFromString(const std::string& name) {
  if (name == "l2") return DistanceMetric::L2;
  if (name == "log") return DistanceMetric::Log;
  if (name == "hyperbolic") return DistanceMetric::Hyperbolic;
  throw UsageError("unknown distance metric '" + name + "' (expected 'log', 'l2' or 'hyperbolic')");
}

std::string toString(Equivalence e) {
  switch (e) {
    case Equivalence::Yes: return "yes";
    case Equivalence::No: return "no";
    case Equivalence::Undecided: return "undecided";
  }
  return "unknown";
}

void requireComparable(const ShapeDescriptor& a, const ShapeDescriptor& b) {
  if (a.kind != b.kind || a.loopCount != b.loopCount)
    throw InvalidRequestError("cannot compare " + describeClass(a) + " with " + describeClass(b) +
                              ": conformal modules are only comparable between surfaces of the same topology class "
                              "and number of boundary loops");
  if (a.invariants.size() != b.invariants.size())
    throw InvalidRequestError("cannot compare descriptors with " + std::to_string(a.invariants.size()) + " and " +
                              std::to_string(b.invariants.size()) + " invariants");
}

double shapeDistanceUnchecked(const ShapeDescriptor& a, const ShapeDescriptor& b, DistanceMetric metric) {
  if (metric == DistanceMetric::Hyperbolic) {
    const auto la = hyperbolicLengthsOf(a), lb = hyperbolicLengthsOf(b);
    double sum = 0;
    for (std::size_t i = 0; i < la.size() && i < lb.size(); ++i) sum += (la[i].first - lb[i].first) * (la[i].first - lb[i].first);
    return std::sqrt(sum);
  }
  if (a.kind == ModuleKind::Torus)
    return metric == DistanceMetric::Log ? moduliDistance(tauOf(a), tauOf(b)) : std::abs(tauOf(a) - tauOf(b));
  const bool logScale = metric == DistanceMetric::Log;
  double sum = 0;
  for (std::size_t i = 0; i < a.invariants.size(); ++i) {
    const double diff = coordinate(a, i, a.invariants[i], logScale) - coordinate(b, i, b.invariants[i], logScale);
    sum += diff * diff;
  }
  return std::sqrt(sum);
}

double shapeDistance(const ShapeDescriptor& a, const ShapeDescriptor& b, DistanceMetric metric) {
  requireComparable(a, b);
  return shapeDistanceUnchecked(a, b, metric);
}

ShapeComparison compareShapes(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  requireComparable(a, b);
  if (options.metric == DistanceMetric::Hyperbolic) return compareHyperbolic(a, b, options);
  ShapeComparison c;
  c.distance = shapeDistanceUnchecked(a, b, options.metric);
  c.rigorous = a.bounds.has_value() && b.bounds.has_value();
  if (a.kind == ModuleKind::Torus) {
    // Verdict in the hyperbolic metric whatever the reported metric (see the header).
    const double d = moduliDistance(tauOf(a), tauOf(b)), rho = torusBoxRadius(a) + torusBoxRadius(b);
    c.rigorous = true;
    if (options.metric == DistanceMetric::Log) {
      c.distanceBounds = {std::max(0.0, d - rho), d + rho};
    } else {  // Euclidean: the boxes' half-diagonals
      const double r = std::hypot(a.uncertainty[0], a.uncertainty[1]) + std::hypot(b.uncertainty[0], b.uncertainty[1]);
      c.distanceBounds = {std::max(0.0, c.distance - r), c.distance + r};
    }
    std::ostringstream why;
    why.precision(4);
    if (d > rho) {
      c.equivalent = Equivalence::No;
      why << "the enclosures of tau are disjoint in the moduli space (hyperbolic gap " << d - rho
          << "): the piecewise-linear surfaces are not conformally equivalent";
    } else if (d + rho <= options.tolerance) {
      c.equivalent = Equivalence::Yes;
      why << "the enclosures of tau overlap and lie within hyperbolic distance " << d + rho << " (tolerance "
          << options.tolerance << ")";
    } else {
      c.equivalent = Equivalence::Undecided;
      why << "the enclosures of tau overlap but only bound the hyperbolic distance by " << d + rho << " (tolerance "
          << options.tolerance << "); refine (--refine-to) or raise --tolerance";
    }
    c.reason = why.str();
    return c;
  }

  // Distance range over the product of the entry intervals: it separates per entry.
  const bool metricLog = options.metric == DistanceMetric::Log;
  double minSq = 0, maxSq = 0;
  for (std::size_t i = 0; i < a.invariants.size(); ++i) {
    const Interval ia = entryInterval(a, i, metricLog, options.discretizationAllowance),
                   ib = entryInterval(b, i, metricLog, options.discretizationAllowance);
    const double gap = std::max({0.0, ia.lo - ib.hi, ib.lo - ia.hi});
    const double spread = std::max(ia.hi - ib.lo, ib.hi - ia.lo);
    minSq += gap * gap;
    maxSq += spread * spread;
  }
  c.distanceBounds = {std::sqrt(minSq), std::sqrt(maxSq)};

  // Verdict on the log scale for radii whatever the metric, so "equivalent" does not depend on it.
  std::ostringstream why;
  why.precision(4);
  double widestHull = 0;
  std::size_t widestEntry = 0;
  for (std::size_t i = 0; i < a.invariants.size(); ++i) {
    const Interval ia = entryInterval(a, i, true, options.discretizationAllowance),
                   ib = entryInterval(b, i, true, options.discretizationAllowance);
    if (ia.hi < ib.lo || ib.hi < ia.lo) {
      c.equivalent = Equivalence::No;
      const double gap = std::max(ib.lo - ia.hi, ia.lo - ib.hi);
      if (c.rigorous)
        why << "the rigorous brackets are disjoint (log gap " << gap
            << "): the piecewise-linear surfaces are not conformally equivalent with these labellings";
      else
        why << "invariant " << i << " differs by more than both uncertainty intervals (gap " << gap
            << "; error estimates, not rigorous)";
      c.reason = why.str();
      return c;
    }
    const double hull = std::max(ia.hi, ib.hi) - std::min(ia.lo, ib.lo);
    if (!(hull <= widestHull)) {
      widestHull = hull;
      widestEntry = i;
    }
  }
  if (widestHull <= options.tolerance) {
    c.equivalent = Equivalence::Yes;
    why << "the " << (c.rigorous ? "rigorous brackets" : "uncertainty intervals") << " overlap and their hull is "
        << widestHull << " wide (tolerance " << options.tolerance << ")";
  } else {
    c.equivalent = Equivalence::Undecided;
    why << "the " << (c.rigorous ? "rigorous brackets" : "uncertainty intervals") << " overlap but invariant "
        << widestEntry << " is only known to a hull of width " << widestHull << " (tolerance " << options.tolerance
        << "); refine (--refine-to) or raise --tolerance";
  }
  c.reason = why.str();
  return c;
}

}  // namespace conformod
