#include "conformod/invariants/mobius.h"

#include <algorithm>
#include <cmath>
#include <numeric>

#include "conformod/errors.h"

namespace conformod {

Circle imageOfCircle(const DiskAutomorphism& phi, const Circle& c) {
  if (std::abs(phi.a) < 1e-300) return {phi.rotation * c.center, c.radius};
  // The image centre is the image of the reflection, in the circle, of the point mapped to ∞ (the pole):
  // Möbius maps preserve symmetry with respect to circles.
  // mutant mobius-pole-unconjugated [^Mobius\.]: "1.0 / std::conj(phi.a)" -> "1.0 / phi.a"
  const Complex pole = 1.0 / std::conj(phi.a);
  const Complex reflected = c.center + c.radius * c.radius / std::conj(pole - c.center);
  const Complex center = phi(reflected);
  double radius = 0;
  for (int k = 0; k < 4; ++k) radius += std::abs(phi(c.center + c.radius * std::polar(1.0, k * M_PI / 2)) - center);
  return {center, radius / 4};
}

double concentricRadius(const Circle& c) {
  const double d = std::abs(c.center), rho = c.radius;
  const double b = 1 - d * d + rho * rho;
  const double disc = std::max(0.0, b * b - 4 * rho * rho);
  return 2 * rho / (b + std::sqrt(disc));
}

DiskAutomorphism concentricAutomorphism(const Circle& c) {
  const double d = std::abs(c.center), rho = c.radius;
  DiskAutomorphism phi;
  if (d == 0) return phi;
  const double B = 1 + d * d - rho * rho;
  const double t = 2 * d / (B + std::sqrt(std::max(0.0, B * B - 4 * d * d)));  // smaller root, no cancellation
  phi.a = t * c.center / d;
  return phi;
}

CircleDomainNormalization normalizeCircleDomain(const std::vector<Circle>& inner, int concentric, int axis,
                                                const std::vector<int>& tieBreak) {
  const int n = static_cast<int>(inner.size());
  if (n == 0) throw InvalidRequestError("circle-domain normalization needs at least one inner circle");
  if (concentric >= n || axis >= n) throw InvalidRequestError("circle-domain normalization: circle index out of range");
  if (concentric >= 0 && concentric == axis)
    throw InvalidRequestError("the concentric and the axis circle must be different boundary loops");
  if (n == 1 && axis >= 0) throw InvalidRequestError("an axis circle needs at least two inner boundary loops");
  std::vector<double> r(n);
  for (int i = 0; i < n; ++i) r[i] = concentricRadius(inner[i]);
  std::vector<int> rank(n);
  std::iota(rank.begin(), rank.end(), 0);
  std::stable_sort(rank.begin(), rank.end(), [&](int i, int j) {
    if (r[i] != r[j]) return r[i] > r[j];
    if (!tieBreak.empty()) return tieBreak[i] < tieBreak[j];
    return i < j;
  });
  CircleDomainNormalization out;
  if (concentric >= 0) out.order.push_back(concentric);
  if (axis >= 0 && concentric < 0) {
    // Concentric by the rule, but never the requested axis circle.
    for (int i : rank)
      if (i != axis) { out.order.push_back(i); break; }
  }
  if (out.order.empty()) out.order.push_back(rank[0]);
  if (axis >= 0) out.order.push_back(axis);
  for (int i : rank)
    if (std::find(out.order.begin(), out.order.end(), i) == out.order.end()) out.order.push_back(i);

  return normalizeCircleDomainInOrder(inner, out.order);
}

CircleDomainNormalization normalizeCircleDomainInOrder(const std::vector<Circle>& inner, const std::vector<int>& order) {
  const int n = static_cast<int>(inner.size());
  std::vector<int> sorted = order;
  std::sort(sorted.begin(), sorted.end());
  for (int k = 0; k < static_cast<int>(sorted.size()); ++k)
    if (static_cast<int>(sorted.size()) != n || sorted[k] != k)
      throw InvalidRequestError("circle-domain normalization: the order must be a permutation of the inner circles");
  CircleDomainNormalization out;
  out.order = order;
  DiskAutomorphism phi = concentricAutomorphism(inner[out.order[0]]);
  if (n >= 2) {
    phi.rotation = rotationOntoImaginaryAxis(imageOfCircle(phi, inner[out.order[1]]).center);
  }
  out.map = phi;
  for (int i : out.order) {
    out.circles.push_back(imageOfCircle(phi, inner[i]));
    out.concentricRadii.push_back(concentricRadius(inner[i]));
  }
  out.circles[0].center = 0;  // exact by construction
  out.invariants.push_back(out.circles[0].radius);
  if (n >= 2) {
    out.circles[1].center = Complex(0, out.circles[1].center.imag());
    out.invariants.push_back(out.circles[1].center.imag());
    out.invariants.push_back(out.circles[1].radius);
  }
  for (int k = 2; k < n; ++k) {
    out.invariants.push_back(out.circles[k].center.real());
    out.invariants.push_back(out.circles[k].center.imag());
    out.invariants.push_back(out.circles[k].radius);
  }
  return out;
}

std::vector<Circle> withInnerCircleAsOuter(const std::vector<Circle>& inner, int k) {
  if (k < 0 || k >= static_cast<int>(inner.size()))
    throw InvalidRequestError("circle-domain re-normalization: circle index out of range");
  const Complex ck = inner[k].center;
  const double rk = inner[k].radius;
  // ζ ↦ 1/ζ maps |ζ − d| = ρ to the circle of centre conj(d)/(|d|² − ρ²) and radius ρ/||d|² − ρ²|.
  auto image = [&](const Circle& c) {
    const Complex d = c.center - ck;
    const double q = std::norm(d) - c.radius * c.radius;
    return Circle{rk * std::conj(d) / q, rk * c.radius / std::abs(q)};
  };
  std::vector<Circle> out(inner.size());
  for (std::size_t j = 0; j < inner.size(); ++j)
    out[j] = static_cast<int>(j) == k ? image(Circle{0, 1}) : image(inner[j]);
  return out;
}

}  // namespace conformod
