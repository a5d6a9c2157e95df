#include "conformod/shape/shape_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <sstream>

#include "conformod/errors.h"
#include "conformod/shape/circle_domain_matching.h"
#include "conformod/shape/spectrum_distance.h"
#include "conformod/invariants/torus.h"
#include "interval_scan.h"

namespace conformod {
namespace {


std::string describeClass(const ShapeDescriptor& d) {
  const std::string loops = std::to_string(d.loopCount) + (d.loopCount == 1 ? " loop" : " loops");
  switch (d.kind) {
    case ModuleKind::Quadrilateral: return "a quadrilateral (" + loops + ")";
    case ModuleKind::Annulus: return "an annulus (" + loops + ")";
    case ModuleKind::CircleDomain: return "a circle domain (" + loops + ")";
    case ModuleKind::Torus: return "a torus (closed, genus 1)";
    case ModuleKind::PeriodMatrix: return "a surface of class " + d.classKey() + " (genus/loops)";
  }
  return "an unknown shape";
}

/// Coordinate in which entry i is compared: log for radii/modules under the Log metric (and for verdicts).
double coordinate(const ShapeDescriptor& d, std::size_t i, double x, bool logScale) {
  if (!logScale || !d.isRadiusEntry(i)) return x;
  return x > 0 ? std::log(x) : -std::numeric_limits<double>::infinity();
}

/// Entry i as an interval in the comparison coordinate (invariantInterval, log scale for radii if `logScale`).
Interval entryInterval(const ShapeDescriptor& d, std::size_t i, bool logScale, double allowance, bool smooth) {
  const Interval v = invariantInterval(d, i, allowance, smooth);
  return {coordinate(d, i, v.lo, logScale), coordinate(d, i, v.hi, logScale)};
}

/// x ± u with u at least kRoundingFloorUlps ulps of `scale`.
Interval flooredInterval(double x, double u, double scale) {
  const double h = std::max(u, kRoundingFloorUlps * std::numeric_limits<double>::epsilon() * scale);
  return {x - h, x + h};
}

std::complex<double> tauOf(const ShapeDescriptor& d) { return {d.invariants[0], d.invariants[1]}; }

/// Hyperbolic radius of a torus descriptor's box about its τ: the farthest corner (the distance from a point is
/// quasi-convex, so its maximum over a rectangle is at a corner). Infinite if the box leaves the half plane.
/// With `smooth`, the box is widened by the sampling uncertainty.
double torusBoxRadius(const ShapeDescriptor& d, bool smooth) {
  const double x = d.invariants[0], y = d.invariants[1];
  const double ux = d.uncertainty[0] + (smooth ? d.samplingUncertainty[0] : 0);
  const double uy = d.uncertainty[1] + (smooth ? d.samplingUncertainty[1] : 0);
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
    throw InvalidRequestError({"metric", "hyperbolic"},
                              "needs hyperbolic boundary lengths: circle domains with >= 3 loops (index entries "
                              "written before they existed have none; re-add them)");
  return l;
}

/// Verdict and distance range for DistanceMetric::Hyperbolic: entry i is the interval L_i ± u_i (sorted lengths),
/// widened to the relative discretization allowance; compared on the log scale like radii.
ShapeComparison compareHyperbolic(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  const auto la = hyperbolicLengthsOf(a), lb = hyperbolicLengthsOf(b);
  ShapeComparison c;
  c.distance = shapeDistanceUnchecked(a, b, DistanceMetric::Hyperbolic);
  auto interval = [&](const std::pair<double, double>& l) {
    const Interval e = flooredInterval(l.first, l.second, l.first);
    return Interval{std::min(e.lo, l.first * std::exp(-options.discretizationAllowance)),
                    std::max(e.hi, l.first * std::exp(options.discretizationAllowance))};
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

/// The smooth verdict when a descriptor has no sampling uncertainty: undecided, saying why.
ShapeComparison unknownSampling(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  ShapeComparison c;
  c.of = VerdictOf::Smooth;
  c.metric = resolvedMetric(options.metric, a);
  c.distance = shapeDistanceUnchecked(a, b, options.metric);
  c.distanceBounds = {0, std::numeric_limits<double>::infinity()};
  c.reason = std::string("the sampling uncertainty of ") +
             (a.hasSamplingUncertainty() ? "B" : b.hasSamplingUncertainty() ? "A" : "A and B") +
             " is unknown (not computed, or an index entry stored before it: re-add it), so nothing is known about "
             "the smooth surfaces";
  c.hint = {"{} gives the verdict about the meshes", {{"of", "mesh"}}};
  return c;
}


/// What a user can do about an undecided verdict of these descriptors: only options the tool accepts for the class.
FieldText undecidedHint(const ShapeDescriptor& a, const ShapeDescriptor& b) {
  if (a.kind != ModuleKind::CircleDomain) return {"refine ({}) or raise {}", {{"refine_to", ""}, {"tolerance", ""}}};
  for (const ShapeDescriptor* d : {&a, &b})
    for (double u : d->uncertainty)
      if (!std::isfinite(u)) return {"compute the error estimate ({})", {{"error_estimate", "true"}}};
  return {"mesh the surfaces finer or raise {}", {{"tolerance", ""}}};
}

/// Intervals of the matched coordinates (circle_domain_matching.h) of every role triple, or of one triple,
/// propagated from the invariants' intervals: for each invariant j, the changes of the coordinates when x_j moves to
/// either end of its interval (secants, so the curvature over the interval counts; downwards and upwards apart where
/// the two ends move a coordinate in opposite directions, so a one-sided entry interval stays one-sided), summed over
/// j (first order: the worst case of independent entries), times kPropagationMargin for the
/// neglected cross terms where two or more entries move the coordinate (one entry alone: the secants are exact, the
/// coordinate being a monotone function of it, as in a side's own stored normalisation), plus a rounding floor of
/// the coordinate itself. +inf where an end is infinite or leaves the valid domains.
constexpr double kPropagationMargin = 1.25;
/// A change below this fraction of a coordinate's largest one is rounding of the renormalisation, not a dependence.
constexpr double kDependenceFraction = 1e-6;

/// A coordinate vector's propagated intervals about its value: [x_i − below_i, x_i + above_i]; `half` the
/// symmetric half-widths (per entry the larger of its two changes, summed), for the distance bounds and the search
/// for any overlapping correspondence.
struct Spread {
  std::vector<double> below, above, half;
  explicit Spread(std::size_t n = 0) : below(n, 0.0), above(n, 0.0), half(n, 0.0) {}
};

/// Per coordinate, how far x_j's interval moves it down and up: the secants to both ends, signed where the ends move
/// it in opposite directions (monotone), the larger change on both sides otherwise; +inf where an end is infinite
/// or leaves the valid domains.
template <class Coordinates>
std::pair<std::vector<std::vector<double>>, std::vector<std::vector<double>>> entryChanges(
    const ShapeDescriptor& d, std::size_t j, const Interval& iv, const std::vector<std::vector<double>>& base,
    Coordinates& coordinates) {
  std::vector<std::vector<double>> down(base.size()), up(base.size());
  for (std::size_t t = 0; t < base.size(); ++t) down[t].assign(base[t].size(), 0.0), up[t].assign(base[t].size(), 0.0);
  std::vector<std::vector<int>> sides(base.size());
  for (std::size_t t = 0; t < base.size(); ++t) sides[t].assign(base[t].size(), 0);
  for (double end : {iv.lo, iv.hi}) {
    if (end == d.invariants[j]) continue;
    std::vector<double> x = d.invariants;
    x[j] = end;
    std::vector<std::vector<double>> moved;
    if (std::isfinite(end) && !(d.isRadiusEntry(j) && end <= 0)) {
      try {
        moved = coordinates(x);
      } catch (const InvalidRequestError&) {  // not a circle domain any more
      }
    }
    for (std::size_t t = 0; t < base.size(); ++t)
      for (std::size_t i = 0; i < base[t].size(); ++i) {
        const double m = moved.empty() || moved[t].empty() ? NAN : moved[t][i] - base[t][i];
        if (std::isnan(m)) {
          down[t][i] = up[t][i] = std::numeric_limits<double>::infinity();
          continue;
        }
        (m < 0 ? down : up)[t][i] = std::max((m < 0 ? down : up)[t][i], std::abs(m));
        sides[t][i] |= m < 0 ? 1 : m > 0 ? 2 : 0;
      }
  }
  for (std::size_t t = 0; t < base.size(); ++t)
    for (std::size_t i = 0; i < base[t].size(); ++i)
      if (sides[t][i] != 3) down[t][i] = up[t][i] = std::max(down[t][i], up[t][i]);  // not seen monotone
  return {down, up};
}

template <class Coordinates>
std::vector<Spread> propagatedSpreads(const ShapeDescriptor& d, double allowance, bool smooth, Coordinates coordinates) {
  const std::vector<std::vector<double>> base = coordinates(d.invariants);
  std::vector<Spread> spread;
  std::vector<std::vector<double>> largest(base.size()), second(base.size());
  for (std::size_t t = 0; t < base.size(); ++t) {
    spread.emplace_back(base[t].size());
    largest[t].assign(base[t].size(), 0.0);
    second[t].assign(base[t].size(), 0.0);
  }
  for (std::size_t j = 0; j < d.invariants.size(); ++j) {
    const auto [down, up] = entryChanges(d, j, invariantInterval(d, j, allowance, smooth), base, coordinates);
    for (std::size_t t = 0; t < base.size(); ++t)
      for (std::size_t i = 0; i < base[t].size(); ++i) {
        const double c = std::max(down[t][i], up[t][i]);
        spread[t].below[i] += down[t][i];
        spread[t].above[i] += up[t][i];
        spread[t].half[i] += c;
        second[t][i] = std::max(second[t][i], std::min(c, largest[t][i]));
        largest[t][i] = std::max(largest[t][i], c);
      }
  }
  for (std::size_t t = 0; t < base.size(); ++t)
    for (std::size_t i = 0; i < base[t].size(); ++i) {
      const bool severalEntries = !(second[t][i] <= kDependenceFraction * largest[t][i]);
      const double margin = severalEntries ? kPropagationMargin : 1.0;
      const double floor = kRoundingFloorUlps * std::numeric_limits<double>::epsilon() * (1 + std::abs(base[t][i]));
      for (std::vector<double>* w : {&spread[t].below, &spread[t].above, &spread[t].half})
        (*w)[i] = margin * (*w)[i] + floor;
    }
  return spread;
}

Spread tripleSpread(const ShapeDescriptor& d, double allowance, const MatchedRoles& roles, bool smooth) {
  return propagatedSpreads(d, allowance, smooth, [&](const std::vector<double>& x) {
    return std::vector<std::vector<double>>{matchedCoordinates(x, roles)};
  }).front();
}

std::vector<std::vector<double>> orbitHalfWidths(const ShapeDescriptor& d, double allowance, bool smooth) {
  std::vector<std::vector<double>> half;
  for (Spread& s : propagatedSpreads(d, allowance, smooth, [](const std::vector<double>& x) {
         return orbitCoordinates(CircleDomainOrbit(x));
       }))
    half.push_back(std::move(s.half));
  return half;
}

std::vector<ShapeComparison::LoopPair> correspondenceOf(const ShapeDescriptor& a, const ShapeDescriptor& b,
                                                        const CircleDomainMatch& m) {
  std::vector<ShapeComparison::LoopPair> out;
  auto name = [](const ShapeDescriptor& d, int position) {
    return position < static_cast<int>(d.loops.size()) ? d.loops[position].minVertex : -1;
  };
  for (std::size_t k = 0; k < m.a.positions.size(); ++k)
    out.push_back({name(a, m.a.positions[k]), name(b, m.b.positions[k]),
                   k == 0 ? "outer" : k == 1 ? "concentric" : k == 2 ? "axis" : "free"});
  return out;
}

/// Largest Euclidean norm of a triple's half-widths (the farthest any value inside the boxes can be from it).
double largestNorm(const std::vector<std::vector<double>>& half) {
  double r = 0;
  for (const auto& h : half) r = std::max(r, std::sqrt(std::inner_product(h.begin(), h.end(), h.begin(), 0.0)));
  return r;
}

/// One fixed loop correspondence seen in one normalisation: both sides' coordinates, their propagated half-widths,
/// the first coordinate whose intervals are disjoint (size() if none) and the widest hull.
struct CorrespondenceView {
  CircleDomainMatch roles;
  std::vector<double> xa, xb;
  Spread ua, ub;
  std::size_t disjoint = 0, widest = 0;
  double gap = 0, widestHull = 0;
  bool overlaps() const { return disjoint == xa.size(); }
};

CorrespondenceView viewOf(const ShapeDescriptor& a, const ShapeDescriptor& b, const CircleDomainMatch& roles,
                          double allowance, bool smooth) {
  CorrespondenceView v;
  v.roles = roles;
  v.xa = matchedCoordinates(a.invariants, roles.a);
  v.xb = matchedCoordinates(b.invariants, roles.b);
  v.ua = tripleSpread(a, allowance, roles.a, smooth);
  v.ub = tripleSpread(b, allowance, roles.b, smooth);
  v.disjoint = v.xa.size();
  for (std::size_t i = 0; i < v.xa.size(); ++i) {
    const double loA = v.xa[i] - v.ua.below[i], hiA = v.xa[i] + v.ua.above[i];
    const double loB = v.xb[i] - v.ub.below[i], hiB = v.xb[i] + v.ub.above[i];
    const double g = std::max(loB - hiA, loA - hiB);
    if (!(g <= 0) && v.disjoint == v.xa.size()) {
      v.disjoint = i;
      v.gap = g;
    }
    const double hull = std::max(hiA, hiB) - std::min(loA, loB);
    if (!(hull <= v.widestHull)) {
      v.widestHull = hull;
      v.widest = i;
    }
  }
  return v;
}

/// The closest correspondence in the normalisations worth trying: its own (the distance's minimiser), A's stored
/// roles (outer, concentric, axis of A's labelling: the best-conditioned loops of A, the longest in the hyperbolic
/// metric) and B's stored roles pulled back to A. The first overlapping one with the narrowest widest hull decides;
/// if none overlaps, the minimiser's own view `own` is returned (it names the closest disjoint coordinate).
CorrespondenceView bestConditionedView(const ShapeDescriptor& a, const ShapeDescriptor& b, const CorrespondenceView& own,
                                       double allowance, bool smooth) {
  const CircleDomainMatch& best = own.roles;
  const std::array<int, 3> fromB = preimagesOfStoredRoles(best);
  CorrespondenceView chosen = own;
  for (const CircleDomainMatch& roles : {inRolesOfA(best, 0, 1, 2), inRolesOfA(best, fromB[0], fromB[1], fromB[2])}) {
    CorrespondenceView v = viewOf(a, b, roles, allowance, smooth);
    if (v.overlaps() && (!chosen.overlaps() || v.widestHull < chosen.widestHull)) chosen = std::move(v);
  }
  return chosen;
}

/// "outer loop A:<min vertex> -> B:<min vertex>" of a view's normalisation.
std::string normalisationName(const ShapeDescriptor& a, const ShapeDescriptor& b, const CircleDomainMatch& roles) {
  const auto pairs = correspondenceOf(a, b, roles);
  return "outer loop " + std::to_string(pairs.front().a) + " -> " + std::to_string(pairs.front().b);
}

/// Verdict and distance range for DistanceMetric::Matched (circle_domain_matching.h, docs/verdicts.md).
ShapeComparison compareMatched(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  const CircleDomainOrbit oa(a.invariants), ob(b.invariants);
  const CircleDomainMatch best = matchCircleDomains(oa, ob);
  const bool smooth = options.of == VerdictOf::Smooth;
  ShapeComparison c;
  c.metric = DistanceMetric::Matched;
  c.distance = best.distance;
  c.correspondence = correspondenceOf(a, b, best);
  c.mirrored = best.b.mirrored;
  const double allowance = options.discretizationAllowance;
  const CorrespondenceView own = viewOf(a, b, best, allowance, smooth);
  const CorrespondenceView v = bestConditionedView(a, b, own, allowance, smooth);
  auto norm = [](const std::vector<double>& u) { return std::sqrt(std::inner_product(u.begin(), u.end(), u.begin(), 0.0)); };
  c.distanceBounds = {0, c.distance + norm(own.ua.half) + norm(own.ub.half)};
  std::ostringstream why;
  why.precision(4);
  if (v.overlaps()) {
    c.equivalent = v.widestHull <= options.tolerance ? Equivalence::Yes : Equivalence::Undecided;
    why << "with the best loop correspondence (compared with " << normalisationName(a, b, v.roles)
        << ") the propagated uncertainty intervals overlap";
    if (c.equivalent == Equivalence::Yes)
      why << " and their hull is " << v.widestHull << " wide (tolerance " << options.tolerance << ")";
    else {
      why << " but coordinate " << v.widest << " is only known to a hull of width " << v.widestHull << " (tolerance "
          << options.tolerance << ")";
      c.hint = undecidedHint(a, b);
    }
    c.reason = why.str();
    return c;
  }
  // Not equivalent only if no correspondence at all lets the intervals overlap.
  const auto halfA = orbitHalfWidths(a, allowance, smooth), halfB = orbitHalfWidths(b, allowance, smooth);
  CircleDomainMatch overlapping;
  if (someCorrespondenceOverlaps(oa, ob, halfA, halfB, overlapping)) {
    c.equivalent = Equivalence::Undecided;
    why << "the closest loop correspondence's intervals are disjoint but those of another overlap";
    c.hint = undecidedHint(a, b);
  } else {
    c.equivalent = Equivalence::No;
    c.distanceBounds.lo = std::max(0.0, c.distance - largestNorm(halfA) - largestNorm(halfB));
    why << "no correspondence of the loops (mirror images included) makes the propagated uncertainty intervals "
           "overlap; closest: coordinate "
        << v.disjoint << " differs by " << v.gap << " more than both (error estimates"
        << (smooth ? " and sampling uncertainties" : "") << ", not rigorous)";
  }
  c.reason = why.str();
  return c;
}
}  // namespace

std::string explanation(const ShapeComparison& c, FieldNamer name) {
  return c.hint.empty() ? c.reason : c.reason + "; " + c.hint.render(name);
}

std::string toString(VerdictOf of) { return of == VerdictOf::Smooth ? "smooth" : "mesh"; }

VerdictOf verdictOfFromString(const std::string& name) {
  if (name == "smooth") return VerdictOf::Smooth;
  if (name == "mesh") return VerdictOf::Mesh;
  throw invalidValue({"of", name}, "unknown verdict subject (expected 'smooth' or 'mesh')");
}

std::string toString(DistanceMetric metric) {
  switch (metric) {
    case DistanceMetric::L2: return "l2";
    case DistanceMetric::Log: return "log";
    case DistanceMetric::Hyperbolic: return "hyperbolic";
    case DistanceMetric::Matched: return "matched";
    case DistanceMetric::Auto: return "auto";
  }
  return "unknown";
}

DistanceMetric distanceMetricFromString(const std::string& name) {
  if (name == "l2") return DistanceMetric::L2;
  if (name == "log") return DistanceMetric::Log;
  if (name == "hyperbolic") return DistanceMetric::Hyperbolic;
  if (name == "matched") return DistanceMetric::Matched;
  if (name == "auto") return DistanceMetric::Auto;
  throw invalidValue({"metric", name}, "unknown distance metric (expected 'auto', 'matched', 'log', 'l2' or 'hyperbolic')");
}

DistanceMetric resolvedMetric(DistanceMetric metric, const ShapeDescriptor& d) {
  const bool matchable = d.kind == ModuleKind::CircleDomain && d.loopCount >= 3;
  if (metric == DistanceMetric::Auto)
    return matchable && d.loopCount <= kMaxMatchedLoops ? DistanceMetric::Matched : DistanceMetric::Log;
  if (metric == DistanceMetric::Matched && !matchable) return DistanceMetric::Log;
  return metric;
}

Interval invariantInterval(const ShapeDescriptor& d, std::size_t i, double allowance, bool smooth) {
  const double x = d.invariants[i];
  Interval v;
  if (!d.invariantBounds.empty()) {  // period matrices: a bracket per energy
    v = d.invariantBounds[i];
  } else if (i == 0 && d.bounds) {
    v = *d.bounds;
  } else {
    const double scale = d.isRadiusEntry(i) ? std::abs(x) : std::max(1.0, std::abs(x));
    v = flooredInterval(x, d.uncertainty[i], scale);
    if (allowance > 0) {
      v.lo = std::min(v.lo, d.isRadiusEntry(i) ? x * std::exp(-allowance) : x - allowance);
      v.hi = std::max(v.hi, d.isRadiusEntry(i) ? x * std::exp(allowance) : x + allowance);
    }
  }
  if (smooth) {
    // mutant sampling-side-ignored [^SamplingUncertainty\.]: "d.samplingSide.empty() ? 0" -> "true ? 0"
    const int side = d.samplingSide.empty() ? 0 : d.samplingSide[i];
    if (side <= 0) v.lo -= d.samplingUncertainty[i];
    if (side >= 0) v.hi += d.samplingUncertainty[i];
  }
  return v;
}

struct MatchedDistance::Impl {
  CircleDomainOrbit query;
};

MatchedDistance::MatchedDistance(const ShapeDescriptor& query)
    : impl_(std::make_unique<Impl>(Impl{CircleDomainOrbit(query.invariants)})) {}
MatchedDistance::~MatchedDistance() = default;

double MatchedDistance::operator()(const ShapeDescriptor& other, double cutoff) const {
  return matchCircleDomains(impl_->query, CircleDomainOrbit(other.invariants), cutoff).distance;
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
  if (a.kind != b.kind || a.loopCount != b.loopCount || a.genus != b.genus)
    throw InvalidRequestError("cannot compare " + describeClass(a) + " with " + describeClass(b) +
                              ": conformal modules are only comparable between surfaces of the same topology class "
                              "and number of boundary loops");
  if (a.invariants.size() != b.invariants.size())
    throw InvalidRequestError("cannot compare descriptors with " + std::to_string(a.invariants.size()) + " and " +
                              std::to_string(b.invariants.size()) + " invariants");
}

double shapeDistanceUnchecked(const ShapeDescriptor& a, const ShapeDescriptor& b, DistanceMetric metric) {
  metric = resolvedMetric(metric, a);
  if (metric == DistanceMetric::Matched) return MatchedDistance(a)(b);
  if (metric == DistanceMetric::Hyperbolic) {
    const auto la = hyperbolicLengthsOf(a), lb = hyperbolicLengthsOf(b);
    double sum = 0;
    for (std::size_t i = 0; i < la.size() && i < lb.size(); ++i) sum += (la[i].first - lb[i].first) * (la[i].first - lb[i].first);
    return std::sqrt(sum);
  }
  if (a.kind == ModuleKind::Torus)
    return metric == DistanceMetric::Log ? moduliDistance(tauOf(a), tauOf(b)) : std::abs(tauOf(a) - tauOf(b));
  if (a.kind == ModuleKind::PeriodMatrix) return spectrumDistance(a, b, metric);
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

namespace {
ShapeComparison compareLabelled(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options);
}  // namespace

ShapeComparison compareShapes(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  requireComparable(a, b);
  const bool smooth = options.of == VerdictOf::Smooth;
  if (smooth && (!a.hasSamplingUncertainty() || !b.hasSamplingUncertainty())) return unknownSampling(a, b, options);
  ComparisonOptions resolved = options;
  resolved.metric = resolvedMetric(options.metric, a);
  ShapeComparison c;
  if (resolved.metric == DistanceMetric::Matched) {
    c = compareMatched(a, b, resolved);
  } else if (resolved.metric == DistanceMetric::Hyperbolic) {
    c = compareHyperbolic(a, b, resolved);
    c.metric = DistanceMetric::Hyperbolic;
  } else if (a.kind == ModuleKind::PeriodMatrix) {
    c = compareSpectra(a, b, resolved);
  } else {
    c = compareLabelled(a, b, resolved);
    if (options.metric == DistanceMetric::Auto && a.kind == ModuleKind::CircleDomain && a.loopCount > kMaxMatchedLoops)
      c.reason += "; labelled log metric: the labelling-free search is bounded at " + std::to_string(kMaxMatchedLoops) +
                  " loops";
  }
  c.of = options.of;
  return c;
}

namespace {
/// Verdict of the labelled metrics (L2, Log; tori in the moduli space): entry by entry in the stored labellings.
ShapeComparison compareLabelled(const ShapeDescriptor& a, const ShapeDescriptor& b, const ComparisonOptions& options) {
  const bool smooth = options.of == VerdictOf::Smooth;
  ShapeComparison c;
  c.metric = options.metric;
  c.distance = shapeDistanceUnchecked(a, b, options.metric);
  c.rigorous = a.bounds.has_value() && b.bounds.has_value() && !smooth;
  if (a.kind == ModuleKind::Torus) {
    // Verdict in the hyperbolic metric whatever the reported metric (see the header).
    const double d = moduliDistance(tauOf(a), tauOf(b)), rho = torusBoxRadius(a, smooth) + torusBoxRadius(b, smooth);
    c.rigorous = !smooth;
    if (options.metric == DistanceMetric::Log) {
      c.distanceBounds = {std::max(0.0, d - rho), d + rho};
    } else {  // Euclidean: the boxes' half-diagonals
      auto halfDiagonal = [smooth](const ShapeDescriptor& t) {
        return std::hypot(t.uncertainty[0] + (smooth ? t.samplingUncertainty[0] : 0),
                          t.uncertainty[1] + (smooth ? t.samplingUncertainty[1] : 0));
      };
      const double r = halfDiagonal(a) + halfDiagonal(b);
      c.distanceBounds = {std::max(0.0, c.distance - r), c.distance + r};
    }
    std::ostringstream why;
    why.precision(4);
    if (d > rho) {
      c.equivalent = Equivalence::No;
      why << "the enclosures of tau" << (smooth ? " widened by the sampling uncertainty" : "")
          << " are disjoint in the moduli space (hyperbolic gap " << d - rho
          << (smooth ? "): the sampled smooth tori are not conformally equivalent (estimate, not rigorous)"
                     : "): the piecewise-linear surfaces are not conformally equivalent");
    } else if (d + rho <= options.tolerance) {
      c.equivalent = Equivalence::Yes;
      why << "the enclosures of tau overlap and lie within hyperbolic distance " << d + rho << " (tolerance "
          << options.tolerance << ")";
    } else {
      c.equivalent = Equivalence::Undecided;
      why << "the enclosures of tau overlap but only bound the hyperbolic distance by " << d + rho << " (tolerance "
          << options.tolerance << ")";
      c.hint = undecidedHint(a, b);
    }
    c.reason = why.str();
    return c;
  }

  const bool metricLog = options.metric == DistanceMetric::Log;
  auto intervalsOf = [&](const ShapeDescriptor& d, bool logScale) {
    std::vector<Interval> out;
    for (std::size_t i = 0; i < d.invariants.size(); ++i)
      out.push_back(entryInterval(d, i, logScale, options.discretizationAllowance, smooth));
    return out;
  };
  c.distanceBounds = separableDistanceRange(intervalsOf(a, metricLog), intervalsOf(b, metricLog));

  // Verdict on the log scale for radii whatever the metric, so "equivalent" does not depend on it.
  std::ostringstream why;
  why.precision(4);
  const IntervalScan scan = scanIntervals(intervalsOf(a, true), intervalsOf(b, true));
  if (!scan.overlaps(a.invariants.size())) {
    c.equivalent = Equivalence::No;
    const double gap = scan.gap;
    if (c.rigorous)
      why << "the rigorous brackets are disjoint (log gap " << gap
          << "): the piecewise-linear surfaces are not conformally equivalent with these labellings";
    else if (smooth && a.bounds && b.bounds)
      why << "the brackets widened by the sampling uncertainty are disjoint (log gap " << gap
          << "): the sampled smooth surfaces are not conformally equivalent with these labellings (estimate, not "
             "rigorous)";
    else
      why << "invariant " << scan.disjoint << " differs by more than both uncertainty intervals (gap " << gap
          << "; error estimates, not rigorous)";
    c.reason = why.str();
    return c;
  }
  const double widestHull = scan.widestHull;
  const std::size_t widestEntry = scan.widest;
  const bool widened = smooth && a.bounds && b.bounds;  // circle domains: their estimates, smooth already
  const char* intervals =
      c.rigorous ? "rigorous brackets" : widened ? "brackets widened by the sampling uncertainty" : "uncertainty intervals";
  if (widestHull <= options.tolerance) {
    c.equivalent = Equivalence::Yes;
    why << "the " << intervals << " overlap and their hull is " << widestHull << " wide (tolerance "
        << options.tolerance << ")";
  } else {
    c.equivalent = Equivalence::Undecided;
    why << "the " << intervals << " overlap but invariant " << widestEntry << " is only known to a hull of width "
        << widestHull << " (tolerance " << options.tolerance << ")";
    c.hint = widened ? FieldText{"finer meshes of the surfaces shrink the sampling uncertainty, or raise {}",
                                 {{"tolerance", ""}}}
                     : undecidedHint(a, b);
  }
  c.reason = why.str();
  return c;
}

}  // namespace

}  // namespace conformod
