#pragma once
/// \file mobius.h
/// Möbius automorphisms of the unit disk and the canonical normalization of a circle domain
/// (docs/math.md "Circle domains"): the outer circle is the unit circle; inner circle 1 is made concentric,
/// the centre of inner circle 2 is rotated onto the positive imaginary axis.
///
/// Labelling rule (conformally invariant): every inner circle C has a *concentric radius* r(C), the radius
/// of the concentric image of C under a disk automorphism, i.e. the modulus of the ring between the unit circle
/// and C alone. It does not depend on how the domain sits in the disk. Circle 1 ("concentric") is the inner
/// circle with the largest r(C), circle 2 ("axis") the next largest, and the rest ("free") follow in
/// decreasing r(C). Exact ties (symmetric shapes) are broken by the caller's tie-break key (the loop's
/// smallest input vertex id), which is the only non-invariant part of the rule.
///
/// Invariant vector, in this order: r1, c2, r2, c3x, c3y, r3, c4x, c4y, r4, ... where r1 is the concentric
/// circle's radius, c2 = Im(centre) of the axis circle (its real part is 0) and r2 its radius, and the free
/// circles give centre x, centre y and radius. For a domain with one inner circle it is just r1 (the annulus
/// module).

#include <complex>
#include <vector>

namespace conformod {

using Complex = std::complex<double>;

/// The circle |z − center| = radius.
struct Circle {
  Complex center{0, 0};
  double radius = 0;
};

/// z ↦ rotation · (z − a) / (1 − ā z), with |a| < 1 and |rotation| = 1: an automorphism of the unit disk.
struct DiskAutomorphism {
  Complex a{0, 0};
  Complex rotation{1, 0};
  Complex operator()(Complex z) const { return rotation * (z - a) / (1.0 - std::conj(a) * z); }
};

/// Image of a circle that does not pass through the pole 1/ā (exact, via the reflection of the pole).
Circle imageOfCircle(const DiskAutomorphism& phi, const Circle& c);

/// Radius of the concentric image of an inner circle of the unit disk: r = [b − √(b² − 4ρ²)]/(2ρ),
/// b = 1 − |c|² + ρ² (evaluated in a cancellation-free form). \pre |c| + ρ < 1.
double concentricRadius(const Circle& c);

/// The automorphism φ(z) = (z − a)/(1 − āz) that makes the circle concentric: a = t c/|c|, t the root in
/// [0, 1) of |c|t² − (1 + |c|² − ρ²)t + |c| = 0.
DiskAutomorphism concentricAutomorphism(const Circle& c);

/// The rotation i·conj(w)/|w| that takes w to the positive imaginary axis (1 for w = 0).
inline Complex rotationOntoImaginaryAxis(Complex w) {
  const double r = std::abs(w);
  return r > 0 ? Complex(0, 1) * std::conj(w) / r : Complex(1, 0);
}

/// The canonical form of a circle domain (unit disk minus `inner` disks).
struct CircleDomainNormalization {
  DiskAutomorphism map;            ///< applied to the input domain gives the canonical form
  std::vector<int> order;          ///< indices into `inner`: concentric, axis, then free circles
  std::vector<Circle> circles;     ///< the normalized circles, in `order`
  std::vector<double> concentricRadii;  ///< r(C) of each circle in `order` (invariant labelling key)
  std::vector<double> invariants;  ///< r1, c2, r2, c3x, c3y, r3, ... (see file comment)
};

/// Normalizes a circle domain. `concentric` / `axis` (indices into `inner`, -1 = the default rule) override
/// the labelling; `tieBreak` (size #inner, optional) orders exact ties of the rule (smaller first).
/// \throw InvalidRequestError if inner is empty, an override is out of range, or concentric == axis.
CircleDomainNormalization normalizeCircleDomain(const std::vector<Circle>& inner, int concentric = -1,
                                                int axis = -1, const std::vector<int>& tieBreak = {});

/// The same normalization for a given full order (indices into `inner`: concentric, axis, then free circles).
/// \throw InvalidRequestError unless `order` is a permutation of 0..#inner−1.
CircleDomainNormalization normalizeCircleDomainInOrder(const std::vector<Circle>& inner, const std::vector<int>& order);

/// The circles of a circle domain re-normalized so that inner circle `k` becomes the outer unit circle, by the
/// Möbius map z ↦ ρ_k / (z − c_k) (holes stay holes: the old outer circle becomes an inner one).
/// Returns #inner circles: entry k is the image of the old unit circle, the others keep their index.
std::vector<Circle> withInnerCircleAsOuter(const std::vector<Circle>& inner, int k);

}  // namespace conformod
