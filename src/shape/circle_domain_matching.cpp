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

/// Hungarian method (potentials, O(m³)) on a row-major m × m cost matrix; returns the total cost.
double assignment(const double* cost, int m, std::vector<int>* columnOfRow) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<double> u(m + 1, 0), v(m + 1, 0), minv(m + 1);
  std::vector<int> p(m + 1, 0), way(m + 1, 0);
  std::vector<char> used(m + 1);
  for (int i = 1; i <= m; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), kInf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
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
  if (columnOfRow) columnOfRow->assign(m, -1);
  for (int j = 1; j <= m; ++j) {
    total += cost[(p[j] - 1) * m + (j - 1)];
    if (columnOfRow) (*columnOfRow)[p[j] - 1] = j - 1;
  }
  return total;
}

/// Free circles of a triple in increasing position order: (x, y, log r) per circle, and their positions.
struct FreeCircles {
  std::vector<double> coord;
  std::vector<int> position;
};
FreeCircles freeCircles(const CircleDomainOrbit::Frame& f, int n, int o, int c, int a) {
  const Complex rotation = rotationOntoImaginaryAxis(f.center[a]);
  FreeCircles out;
  for (int k = 0; k < n; ++k) {
    if (k == o || k == c || k == a) continue;
    const Complex z = rotation * f.center[k];
    out.coord.insert(out.coord.end(), {z.real(), z.imag(), f.logRadius[k]});
    out.position.push_back(k);
  }
  return out;
}

std::array<double, 3> headOf(const CircleDomainOrbit& orbit, const CircleDomainOrbit::Frame& f, int o, int c, int a) {
  return {orbit.logR1(o, c), std::abs(f.center[a]), f.logRadius[a]};
}

/// Squared distances of the free circles of A to those of B (or B's mirror image), m × m row-major.
void freeCost(const FreeCircles& fa, const FreeCircles& fb, bool mirrored, std::vector<double>& cost) {
  const int m = static_cast<int>(fa.position.size());
  cost.resize(static_cast<std::size_t>(m) * m);
  const double sign = mirrored ? -1 : 1;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const double dx = fa.coord[3 * i] - sign * fb.coord[3 * j], dy = fa.coord[3 * i + 1] - fb.coord[3 * j + 1],
                   dl = fa.coord[3 * i + 2] - fb.coord[3 * j + 2];
      cost[i * m + j] = dx * dx + dy * dy + dl * dl;
    }
}

/// Visits every role-triple pair whose lower bound beats `bound()` (re-read as it shrinks): visit(oA, cA, aA, frameA,
/// oB, cB, aB, frameB, headSquared).
template <class Bound, class Visit>
void forEachTriplePair(const CircleDomainOrbit& a, const CircleDomainOrbit& b, Bound bound, Visit visit) {
  const int n = a.loops();
  for (int oa = 0; oa < n; ++oa)
    for (int ca = 0; ca < n; ++ca) {
      if (ca == oa) continue;
      for (int ob = 0; ob < n; ++ob)
        for (int cb = 0; cb < n; ++cb) {
          if (cb == ob) continue;
          const double d0 = a.logR1(oa, ca) - b.logR1(ob, cb);
          if (!(d0 * d0 < bound(d0))) continue;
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
    throw InvalidRequestError("the matched distance searches at most " + std::to_string(kMaxMatchedLoops) +
                              " loops; this domain has " + std::to_string(n_) + " (use --metric log or hyperbolic)");
  if (!validDomain(invariants)) throw InvalidRequestError("the matched distance needs finite positive radii");
  const std::vector<Circle> canonical = canonicalCircles(invariants, n_);
  for (const Circle& c : canonical) {
    circleCenter_.push_back(c.center);
    circleRadius_.push_back(c.radius);
  }
  logR1_.assign(static_cast<std::size_t>(n_) * n_, kNaN);
  for (int o = 0; o < n_; ++o) {
    const auto [inner, positionOf] = innerCirclesFor(canonical, o);
    for (std::size_t j = 0; j < inner.size(); ++j) logR1_[o * n_ + positionOf[j]] = std::log(concentricRadius(inner[j]));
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
  f.built = true;
  return f;
}

std::vector<int> minimumCostAssignment(const std::vector<double>& cost, int m) {
  std::vector<int> col;
  if (m > 0) assignment(cost.data(), m, &col);
  return col;
}

CircleDomainMatch matchCircleDomains(const CircleDomainOrbit& a, const CircleDomainOrbit& b, double cutoff) {
  if (a.loops() != b.loops()) throw InvalidRequestError("the matched distance needs the same number of loops");
  const int n = a.loops(), m = n - 3;
  double best = cutoff * cutoff;
  CircleDomainMatch out;
  std::vector<double> cost;
  std::vector<int> column;
  // The stored labellings first: for equivalent domains they are often the best, and their distance prunes the rest.
  auto consider = [&](int oa, int ca, int aa, const CircleDomainOrbit::Frame& fa, int ob, int cb, int ab,
                      const CircleDomainOrbit::Frame& fb, double d0) {
    const auto ha = headOf(a, fa, oa, ca, aa), hb = headOf(b, fb, ob, cb, ab);
    const double d1 = ha[1] - hb[1], d2 = ha[2] - hb[2];
    const double head = d0 * d0 + d1 * d1 + d2 * d2;
    if (!(head < best)) return;
    const FreeCircles freeA = freeCircles(fa, n, oa, ca, aa), freeB = freeCircles(fb, n, ob, cb, ab);
    for (bool mirrored : {false, true}) {
      double total = head;
      if (m > 0) {
        freeCost(freeA, freeB, mirrored, cost);
        total += assignment(cost.data(), m, &column);
      }
      if (!(total < best)) continue;
      best = total;
      std::vector<int> matchedB;
      for (int i = 0; i < m; ++i) matchedB.push_back(freeB.position[column[i]]);
      out.a = rolesOf(oa, ca, aa, freeA.position, false);
      out.b = rolesOf(ob, cb, ab, matchedB, mirrored);
      out.distance = std::sqrt(total);
    }
  };
  consider(0, 1, 2, a.frame(0, 1), 0, 1, 2, b.frame(0, 1), a.logR1(0, 1) - b.logR1(0, 1));
  forEachTriplePair(a, b, [&](double) { return best; }, consider);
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
        const auto h = headOf(orbit, f, o, c, a);
        std::vector<double>& x = out[tripleIndex(n, o, c, a)];
        x.assign(h.begin(), h.end());
        const FreeCircles fr = freeCircles(f, n, o, c, a);
        x.insert(x.end(), fr.coord.begin(), fr.coord.end());
      }
    }
  return out;
}

bool someCorrespondenceOverlaps(const CircleDomainOrbit& a, const CircleDomainOrbit& b,
                                const std::vector<std::vector<double>>& halfA, const std::vector<std::vector<double>>& halfB,
                                CircleDomainMatch& found) {
  const int n = a.loops(), m = n - 3;
  const auto coordA = orbitCoordinates(a), coordB = orbitCoordinates(b);
  // Lower bound of the log r1 gap: the largest half-widths of log r1 over all triples.
  double widestR1 = 0;
  for (const auto* h : {&halfA, &halfB})
    for (const auto& t : *h)
      if (!t.empty()) widestR1 = std::max(widestR1, t[0]);
  bool done = false;
  std::vector<char> adjacent;
  std::vector<int> rowOfColumn;
  forEachTriplePair(
      a, b, [&](double) { return done ? -1.0 : 4 * widestR1 * widestR1 * (1 + 1e-12) + 1e-300; },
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
