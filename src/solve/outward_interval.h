#pragma once
// Interval arithmetic rounded outward without touching the rounding mode (round-to-nearest assumed): each
// correctly rounded result r is widened by |r|·2⁻⁵² + 2⁻¹⁰⁷⁴, which is at least one ulp of r (and covers
// underflow), so the exact result of the operation on the interval ends is enclosed. Sources including this
// are compiled with -ffp-contract=off so no multiply-add is fused behind the analysis' back.

#include <algorithm>
#include <cmath>

namespace conformod::outward {

// mutant rounding-widening-quarter-ulp [^BracketRounding\.]: "std::abs(r) * 0x1p-52" -> "std::abs(r) * 0x1p-54"
inline double down(double r) { return r - (std::abs(r) * 0x1p-52 + 0x1p-1074); }
inline double up(double r) { return r + (std::abs(r) * 0x1p-52 + 0x1p-1074); }

struct Iv {
  double lo, hi;
};

inline Iv point(double x) { return {x, x}; }
inline Iv operator+(Iv a, Iv b) { return {down(a.lo + b.lo), up(a.hi + b.hi)}; }
inline Iv operator-(Iv a, Iv b) { return {down(a.lo - b.hi), up(a.hi - b.lo)}; }
inline Iv operator*(Iv a, Iv b) {
  const double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  return {down(std::min({p[0], p[1], p[2], p[3]})), up(std::max({p[0], p[1], p[2], p[3]}))};
}
/// Multiplication by an exact double.
inline Iv operator*(double s, Iv a) { return s >= 0 ? Iv{down(s * a.lo), up(s * a.hi)} : Iv{down(s * a.hi), up(s * a.lo)}; }
inline Iv square(Iv a) {
  const double l = std::abs(a.lo), h = std::abs(a.hi);
  const double mx = std::max(l, h), mn = (a.lo <= 0 && a.hi >= 0) ? 0.0 : std::min(l, h);
  return {mn == 0 ? 0.0 : std::max(0.0, down(mn * mn)), up(mx * mx)};
}
/// \pre a.lo >= 0
inline Iv sqrt(Iv a) { return {std::max(0.0, down(std::sqrt(a.lo))), up(std::sqrt(a.hi))}; }
/// \pre b.lo > 0
inline Iv operator/(Iv a, Iv b) {
  const double p[4] = {a.lo / b.lo, a.lo / b.hi, a.hi / b.lo, a.hi / b.hi};
  return {down(std::min({p[0], p[1], p[2], p[3]})), up(std::max({p[0], p[1], p[2], p[3]}))};
}

}  // namespace conformod::outward
