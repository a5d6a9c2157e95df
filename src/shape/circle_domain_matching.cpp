#include "conformod/shape/circle_domain_matching.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <numeric>

#include "conformod/errors.h"
#include "conformod/invariants/mobius.h"

namespace conformod {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// The canonical circle of every loop position of an invariant vector (file comment of the header).
std::vector<Circle> canonicalCircles(const std::vector<double>& x, int n) {
  std::vector<Circle> c(n);
  c[0] = {0, 1};
  c[1] = {0, x[0]};
  c[2] = {Complex(0, x[1]), x[2]};
  for (int k = 3; k < n; ++k) c[k] = {Complex(x[3 * (k - 2)], x[3 * (k - 2) + 1]), x[3 * (k - 2) + 2]};
  return c;
}

/// The circles with position `outer` as the unit circle, as (inner circles, position of each inner entry).
std::pair<std::vector<Circle>, std::vector<int>> innerCirclesFor(const std::vector<Circle>& canonical, int outer) {
  const int n = static_cast<int>(canonical.size());
  std::vector<Circle> inner(canonical.begin() + 1, canonical.end());
  std::vector<int> positionOf(n - 1);
  std::iota(positionOf.begin(), positionOf.end(), 1);
  if (outer != 0) {
    inner = withInnerCircleAsOuter(inner, outer - 1);  // entry outer − 1 is now the old unit circle
    positionOf[outer - 1] = 0;
  }
  return {std::move(inner), std::move(positionOf)};
}

bool validDomain(const std::vector<double>& x) {
  for (double v : x)
    if (!std::isfinite(v)) return false;
  return x[0] > 0 && x[2] > 0;
}

/// Hungarian method (potentials, O(m³)) on a row-major m × m cost matrix, m <= kMaxMatchedLoops − 3; returns the
/// total cost (+inf if a cost is NaN) and the column of each row.
double assignment(const double* cost, int m, int* columnOfRow) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  constexpr int kMax = kMaxMatchedLoops - 2;
  double u[kMax] = {}, v[kMax] = {}, minv[kMax];
  int p[kMax] = {}, way[kMax] = {};
  bool used[kMax];
  for (int i = 1; i <= m; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv, minv + m + 1, kInf);
    std::fill(used, used + m + 1, false);
    do {
      used[j0] = true;
      const int i0 = p[j0];
      double delta = kInf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j)
        if (!used[j]) {
          const double cur = cost[(i0 - 1) * m + (j - 1)] - u[i0] - v[j];
          if (cur < minv[j]) {
            minv[j] = cur;
            way[j] = j0;
          }
          if (minv[j] < delta) {
            delta = minv[j];
            j1 = j;
          }
        }
      if (j1 == 0) return kInf;
      for (int j = 0; j <= m; ++j)
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  double total = 0;
  for (int j = 1; j <= m; ++j) {
    total += cost[(p[j] - 1) * m + (j - 1)];
    columnOfRow[p[j] - 1] = j - 1;
  }
  return total;
}

/// Squared distances of A's free circles to B's (or B's mirror image), m × m row-major into `cost`; returns the sum
/// of the row minima (a lower bound of the assignment).
double freeCost(const double* fa, const double* fb, int m, bool mirrored, double* cost) {
  const double sign = mirrored ? -1 : 1;
  double bound = 0;
  for (int i = 0; i < m; ++i) {
    double rowMin = std::numeric_limits<double>::infinity();
    for (int j = 0; j < m; ++j) {
      const double dx = fa[3 * i] - sign * fb[3 * j], dy = fa[3 * i + 1] - fb[3 * j + 1], dl = fa[3 * i + 2] - fb[3 * j + 2];
      cost[i * m + j] = dx * dx + dy * dy + dl * dl;
      rowMin = std::min(rowMin, cost[i * m + j]);
    }
    bound += rowMin;
  }
  return bound;
}

/// Visits every role-triple pair of A and B whose (o, c) pairs pass `accept(oa, ca, ob, cb, d0)` (d0 the difference
/// of their log r1): visit(oA, cA, aA, frameA, oB, cB, aB, frameB, d0).
template <class Accept, class Visit>
void forEachTriplePair(const CircleDomainOrbit& a, const CircleDomainOrbit& b, Accept accept, Visit visit) {
  const int n = a.loops();
  for (int oa = 0; oa < n; ++oa)
    for (int ca = 0; ca < n; ++ca) {
      if (ca == oa) continue;
      for (int ob = 0; ob < n; ++ob)
        for (int cb = 0; cb < n; ++cb) {
          if (cb == ob) continue;
          const double d0 = a.logR1(oa, ca) - b.logR1(ob, cb);
          if (!accept(oa, ca, ob, cb, d0)) continue;
          const auto& fa = a.frame(oa, ca);
          const auto& fb = b.frame(ob, cb);
          for (int aa = 0; aa < n; ++aa) {
            if (aa == oa || aa == ca) continue;
            for (int ab = 0; ab < n; ++ab) {
              if (ab == ob || ab == cb) continue;
              visit(oa, ca, aa, fa, ob, cb, ab, fb, d0);
            }
          }
        }
    }
}

/// Kuhn's augmenting paths: whether the bipartite graph `adjacent` (m × m) has a perfect matching.
bool perfectMatching(const std::vector<char>& adjacent, int m, std::vector<int>& rowOfColumn) {
  rowOfColumn.assign(m, -1);
  std::vector<char> seen;
  std::function<bool(int)> augment = [&](int i) {
    for (int j = 0; j < m; ++j)
      if (adjacent[i * m + j] && !seen[j]) {
        seen[j] = 1;
        if (rowOfColumn[j] < 0 || augment(rowOfColumn[j])) {
          rowOfColumn[j] = i;
          return true;
        }
      }
    return false;
  };
  for (int i = 0; i < m; ++i) {
    seen.assign(m, 0);
    if (!augment(i)) return false;
  }
  return true;
}

MatchedRoles rolesOf(int o, int c, int a, const std::vector<int>& freePositions, bool mirrored) {
  MatchedRoles r;
  r.positions = {o, c, a};
  r.positions.insert(r.positions.end(), freePositions.begin(), freePositions.end());
  r.mirrored = mirrored;
  return r;
}

}  // namespace

int loopCountOfInvariants(std::size_t invariantCount) { return static_cast<int>(invariantCount + 6) / 3; }

std::vector<double> matchedCoordinates(const std::vector<double>& invariants, const MatchedRoles& roles) {
  const int n = loopCountOfInvariants(invariants.size());
  std::vector<double> out(3 * (n - 2), kNaN);
  if (!validDomain(invariants) || static_cast<int>(roles.positions.size()) != n) return out;
  const auto [inner, positionOf] = innerCirclesFor(canonicalCircles(invariants, n), roles.positions[0]);
  std::vector<int> order;  // the other roles as indices into `inner`
  for (int k = 1; k < n; ++k)
    order.push_back(static_cast<int>(std::find(positionOf.begin(), positionOf.end(), roles.positions[k]) - positionOf.begin()));
  const CircleDomainNormalization norm = normalizeCircleDomainInOrder(inner, order);
  out[0] = std::log(norm.invariants[0]);
  out[1] = norm.invariants[1];
  out[2] = std::log(norm.invariants[2]);
  for (int k = 3; k < n; ++k) {
    const std::size_t i = 3 * (k - 2);
    out[i] = roles.mirrored ? -norm.invariants[i] : norm.invariants[i];
    out[i + 1] = norm.invariants[i + 1];
    out[i + 2] = std::log(norm.invariants[i + 2]);
  }
  return out;
}

CircleDomainOrbit::CircleDomainOrbit(const std::vector<double>& invariants)
    : n_(loopCountOfInvariants(invariants.size())) {
  if (n_ < 3 || invariants.size() != static_cast<std::size_t>(3 * n_ - 6))
    throw InvalidRequestError("the matched distance needs a circle-domain invariant vector of 3n - 6 entries, n >= 3");
  if (n_ > kMaxMatchedLoops)
    throw InvalidRequestError({"metric", "matched"}, "the matched distance searches at most " +
                              std::to_string(kMaxMatchedLoops) + " loops; this domain has " + std::to_string(n_) +
                              " (log or hyperbolic have no such bound)");
  if (!validDomain(invariants)) throw InvalidRequestError("the matched distance needs finite positive radii");
  const std::vector<Circle> canonical = canonicalCircles(invariants, n_);
  for (const Circle& c : canonical) {
    circleCenter_.push_back(c.center);
    circleRadius_.push_back(c.radius);
  }
  logR1_.assign(static_cast<std::size_t>(n_) * n_, kNaN);
  sortedLogRadii_.assign(static_cast<std::size_t>(n_) * n_ * (n_ - 2), kNaN);
  for (int o = 0; o < n_; ++o) {
    const auto [inner, positionOf] = innerCirclesFor(canonical, o);
    for (std::size_t j = 0; j < inner.size(); ++j) {
      logR1_[o * n_ + positionOf[j]] = std::log(concentricRadius(inner[j]));
      // The other circles' radii after the concentric automorphism z ↦ (z − a)/(1 − āz) of circle j:
      // ρ(1 − |a|²) / ||1 − ā c|² − |a|² ρ²| (closed form; the frames' radii agree to rounding).
      const Complex alpha = concentricAutomorphism(inner[j]).a;
      double* out = &sortedLogRadii_[(static_cast<std::size_t>(o) * n_ + positionOf[j]) * (n_ - 2)];
      int k = 0;
      for (std::size_t i = 0; i < inner.size(); ++i) {
        if (i == j) continue;
        const double rho = inner[i].radius, q = std::norm(1.0 - std::conj(alpha) * inner[i].center);
        out[k++] = std::log(rho * (1 - std::norm(alpha)) / std::abs(q - std::norm(alpha) * rho * rho));
      }
      std::sort(out, out + k);
    }
  }
  frames_.resize(static_cast<std::size_t>(n_) * n_);
}

const CircleDomainOrbit::Frame& CircleDomainOrbit::frame(int o, int c) const {
  Frame& f = frames_[o * n_ + c];
  if (f.built) return f;
  std::vector<Circle> canonical(n_);
  for (int k = 0; k < n_; ++k) canonical[k] = {circleCenter_[k], circleRadius_[k]};
  const auto [inner, positionOf] = innerCirclesFor(canonical, o);
  std::vector<int> order(inner.size());
  std::iota(order.begin(), order.end(), 0);
  const int ci = static_cast<int>(std::find(positionOf.begin(), positionOf.end(), c) - positionOf.begin());
  std::swap(order[0], order[ci]);
  const CircleDomainNormalization norm = normalizeCircleDomainInOrder(inner, order);
  f.center.assign(n_, 0);
  f.logRadius.assign(n_, 0);
  for (std::size_t k = 0; k < order.size(); ++k) {
    const int p = positionOf[norm.order[k]];
    f.center[p] = norm.circles[k].center;
    f.logRadius[p] = std::log(norm.circles[k].radius);
  }
  const int m = n_ - 3;
  f.axisC2.assign(n_, 0);
  f.freeCoord.assign(static_cast<std::size_t>(n_) * 3 * m, 0);
  f.freePosition.assign(static_cast<std::size_t>(n_) * m, -1);
  for (int a = 0; a < n_; ++a) {
    if (a == o || a == c) continue;
    f.axisC2[a] = std::abs(f.center[a]);
    const Complex rotation = rotationOntoImaginaryAxis(f.center[a]);
    int i = 0;
    for (int k = 0; k < n_; ++k) {
      if (k == o || k == c || k == a) continue;
      const Complex z = rotation * f.center[k];
      double* x = &f.freeCoord[static_cast<std::size_t>(a) * 3 * m + 3 * i];
      x[0] = z.real();
      x[1] = z.imag();
      x[2] = f.logRadius[k];
      f.freePosition[static_cast<std::size_t>(a) * m + i++] = k;
    }
  }
  f.built = true;
  return f;
}

std::vector<int> minimumCostAssignment(const std::vector<double>& cost, int m) {
  if (m > kMaxMatchedLoops - 3) throw InvalidRequestError("assignment larger than the matched distance's bound");
  std::vector<int> col(m, -1);
  if (m > 0) assignment(cost.data(), m, col.data());
  return col;
}

CircleDomainMatch matchCircleDomains(const CircleDomainOrbit& a, const CircleDomainOrbit& b, double cutoff) {
  if (a.loops() != b.loops()) throw InvalidRequestError("the matched distance needs the same number of loops");
  const int n = a.loops(), m = n - 3;
  double best = cutoff * cutoff;
  CircleDomainMatch out;
  double cost[2][(kMaxMatchedLoops - 3) * (kMaxMatchedLoops - 3)];
  int column[kMaxMatchedLoops];
  // The stored labellings first: for equivalent domains they are often the best, and their distance prunes the rest.
  auto consider = [&](int oa, int ca, int aa, const CircleDomainOrbit::Frame& fa, int ob, int cb, int ab,
                      const CircleDomainOrbit::Frame& fb, double d0) {
    const double d1 = fa.axisC2[aa] - fb.axisC2[ab], d2 = fa.logRadius[aa] - fb.logRadius[ab];
    const double head = d0 * d0 + d1 * d1 + d2 * d2;
    if (!(head < best)) return;
    const double* freeA = fa.freeCoord.data() + static_cast<std::size_t>(aa) * 3 * m;
    const double* freeB = fb.freeCoord.data() + static_cast<std::size_t>(ab) * 3 * m;
    for (int mirrored = 0; mirrored < 2; ++mirrored) {
      double total = head;
      if (m > 0) {
        if (!(head + freeCost(freeA, freeB, m, mirrored, cost[mirrored]) < best)) continue;
        total += assignment(cost[mirrored], m, column);
      }
      if (!(total < best)) continue;
      best = total;
      const int* positionsA = fa.freePosition.data() + static_cast<std::size_t>(aa) * m;
      const int* positionsB = fb.freePosition.data() + static_cast<std::size_t>(ab) * m;
      std::vector<int> matchedB;
      for (int i = 0; i < m; ++i) matchedB.push_back(positionsB[column[i]]);
      out.a = rolesOf(oa, ca, aa, std::vector<int>(positionsA, positionsA + m), false);
      out.b = rolesOf(ob, cb, ab, matchedB, mirrored);
      out.distance = std::sqrt(total);
    }
  };
  consider(0, 1, 2, a.frame(0, 1), 0, 1, 2, b.frame(0, 1), a.logR1(0, 1) - b.logR1(0, 1));
  // (o, c) pairs whose r1 and sorted other radii (a lower bound of the radii's share, whatever the bijection)
  // cannot beat the best so far are skipped before their frames are built; the slack covers rounding.
  auto accept = [&](int oa, int ca, int ob, int cb, double d0) {
    if (!(d0 * d0 < best)) return false;
    const double* ra = a.sortedLogRadii(oa, ca);
    const double* rb = b.sortedLogRadii(ob, cb);
    double bound = d0 * d0;
    for (int k = 0; k < n - 2; ++k) bound += (ra[k] - rb[k]) * (ra[k] - rb[k]);
    return bound * (1 - 1e-9) < best;
  };
  forEachTriplePair(a, b, accept, consider);
  return out;
}

std::vector<std::vector<double>> orbitCoordinates(const CircleDomainOrbit& orbit) {
  const int n = orbit.loops();
  std::vector<std::vector<double>> out(static_cast<std::size_t>(n) * n * n);
  for (int o = 0; o < n; ++o)
    for (int c = 0; c < n; ++c) {
      if (c == o) continue;
      const auto& f = orbit.frame(o, c);
      for (int a = 0; a < n; ++a) {
        if (a == o || a == c) continue;
        std::vector<double>& x = out[tripleIndex(n, o, c, a)];
        x = {orbit.logR1(o, c), f.axisC2[a], f.logRadius[a]};
        const auto free = f.freeCoord.begin() + static_cast<std::ptrdiff_t>(a) * 3 * (n - 3);
        x.insert(x.end(), free, free + 3 * (n - 3));
      }
    }
  return out;
}

bool someCorrespondenceOverlaps(const CircleDomainOrbit& a, const CircleDomainOrbit& b,
                                const std::vector<std::vector<double>>& halfA, const std::vector<std::vector<double>>& halfB,
                                CircleDomainMatch& found) {
  const int n = a.loops(), m = n - 3;
  const auto coordA = orbitCoordinates(a), coordB = orbitCoordinates(b);
  // log r1 depends on (o, c) only, so does its half-width: read it from any axis of the pair.
  auto r1HalfWidth = [n](const std::vector<std::vector<double>>& half, int o, int c) {
    int axis = 0;
    while (axis == o || axis == c) ++axis;
    return half[tripleIndex(n, o, c, axis)][0];
  };
  bool done = false;
  std::vector<char> adjacent;
  std::vector<int> rowOfColumn;
  forEachTriplePair(
      a, b,
      [&](int oa, int ca, int ob, int cb, double d0) {
        return !done && std::abs(d0) <= r1HalfWidth(halfA, oa, ca) + r1HalfWidth(halfB, ob, cb);
      },
      [&](int oa, int ca, int aa, const CircleDomainOrbit::Frame&, int ob, int cb, int ab, const CircleDomainOrbit::Frame&,
          double) {
        if (done) return;
        const auto& xa = coordA[tripleIndex(n, oa, ca, aa)];
        const auto& xb = coordB[tripleIndex(n, ob, cb, ab)];
        const auto& ua = halfA[tripleIndex(n, oa, ca, aa)];
        const auto& ub = halfB[tripleIndex(n, ob, cb, ab)];
        for (int i = 0; i < 3; ++i)
          if (!(std::abs(xa[i] - xb[i]) <= ua[i] + ub[i])) return;
        for (bool mirrored : {false, true}) {
          const double sign = mirrored ? -1 : 1;
          adjacent.assign(static_cast<std::size_t>(m) * m, 0);
          for (int i = 0; i < m; ++i)
            for (int j = 0; j < m; ++j) {
              bool overlap = true;
              for (int q = 0; q < 3 && overlap; ++q) {
                const double va = xa[3 + 3 * i + q], vb = (q == 0 ? sign : 1) * xb[3 + 3 * j + q];
                overlap = std::abs(va - vb) <= ua[3 + 3 * i + q] + ub[3 + 3 * j + q];
              }
              adjacent[i * m + j] = overlap;
            }
          if (!perfectMatching(adjacent, m, rowOfColumn)) continue;
          std::vector<int> freeA, freeB;
          for (int k = 0; k < n; ++k)
            if (k != oa && k != ca && k != aa) freeA.push_back(k);
          std::vector<int> freeBAll;
          for (int k = 0; k < n; ++k)
            if (k != ob && k != cb && k != ab) freeBAll.push_back(k);
          freeB.assign(m, -1);
          for (int j = 0; j < m; ++j) freeB[rowOfColumn[j]] = freeBAll[j];
          found.a = rolesOf(oa, ca, aa, freeA, false);
          found.b = rolesOf(ob, cb, ab, freeB, mirrored);
          found.distance = kNaN;  // an overlapping correspondence, not necessarily the closest
          done = true;
          return;
        }
      });
  return done;
}

}  // namespace conformod
