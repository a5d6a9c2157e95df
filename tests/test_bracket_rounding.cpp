// Outward rounding of the module brackets, checked at the last digit: each bound is recomputed from the same
// inputs in long double (64-bit significand: 11 bits beyond double, so its own error, ~2⁻⁶⁴ relative, is far
// below the half ulp of double that a rounding direction is about) and must lie on the outer side of it.
//
// Power against a dropped rounding: a correctly rounded double result lies above the exact value or below it
// about equally often over random inputs, so without its outward step a bound is on the wrong side of the exact
// value in about half of the samples in which that step's ulp exceeds the other steps' widening. Each test below
// draws kSamples = 4000 inputs; with a fraction s of sensitive samples a dropped step survives with probability
// (1 − s/2)^4000: at s = 1 (the single-step functions, the quadrilateral's lower end) that is 2⁻⁴⁰⁰⁰; the least
// sensitive step, the annulus's exp, is on the wrong side in 54 of the 4000 samples (see there): e⁻⁵⁴.

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <vector>
#include <limits>
#include <numbers>
#include <random>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/quadrilateral.h"
#include "conformod/invariants/torus.h"
#include "conformod/solve/outward_rounding.h"

namespace conformod {
namespace {

static_assert(std::numeric_limits<long double>::digits >= 64, "the exact values need an extended long double");

constexpr int kSamples = 4000;
constexpr long double kTwoPiL = 2 * std::numbers::pi_v<long double>;

/// Log-uniform over [lo, hi]: every binade, hence every position of the rounding error, is sampled.
double logUniform(std::mt19937_64& rng, double lo, double hi) {
  return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
}

/// An energy enclosure [lo, hi] with a random relative width (its upper end is what the brackets use).
Interval energyEnclosure(std::mt19937_64& rng, double lo, double hi) {
  const double e = logUniform(rng, lo, hi);
  return {e * (1 - logUniform(rng, 1e-16, 1e-3)), e};
}

TEST(BracketRounding, RoundedDownAndUpReachTheNeighbours) {
  std::mt19937_64 rng(27);
  for (int i = 0; i < kSamples; ++i) {
    // Normal, tiny, subnormal and zero results of either sign.
    const double magnitude = i % 8 == 0 ? 0.0 : i % 8 == 1 ? logUniform(rng, 1e-320, 1e-300) : logUniform(rng, 1e-300, 1e300);
    const double r = i % 2 ? magnitude : -magnitude;
    const double below = std::nextafter(r, -INFINITY), above = std::nextafter(r, INFINITY);
    SCOPED_TRACE(r);
    EXPECT_LE(roundedDown(r), below);
    EXPECT_GE(roundedUp(r), above);
    // Outward, not loose: within two ulps (three in the lowest binades, where the 2⁻¹⁰⁷⁴ term is an ulp itself).
    const int ulps = std::abs(r) < 0x1p-1016 ? 3 : 2;
    double twoBelow = below, twoAbove = above;
    for (int k = 1; k < ulps; ++k) twoBelow = std::nextafter(twoBelow, -INFINITY), twoAbove = std::nextafter(twoAbove, INFINITY);
    EXPECT_GE(roundedDown(r), twoBelow);
    EXPECT_LE(roundedUp(r), twoAbove);
  }
}

// The exact result of a correctly rounded +, −, ×, ÷, √ lies in [roundedDown(r), roundedUp(r)].
TEST(BracketRounding, RoundedDownAndUpEncloseEveryOperation) {
  std::mt19937_64 rng(28);
  std::uniform_int_distribution<int> op(0, 4);
  for (int i = 0; i < kSamples; ++i) {
    const double a = logUniform(rng, 1e-8, 1e8) * (i % 3 ? 1 : -1), b = logUniform(rng, 1e-8, 1e8);
    const long double A = a, B = b;
    double r = 0;
    long double exact = 0;
    switch (op(rng)) {
      case 0: r = a + b, exact = A + B; break;
      case 1: r = a - b, exact = A - B; break;
      case 2: r = a * b, exact = A * B; break;
      case 3: r = a / b, exact = A / B; break;
      default: r = std::sqrt(b), exact = std::sqrt(B); break;
    }
    if (static_cast<long double>(r) == exact) continue;  // exact operation: nothing to round
    SCOPED_TRACE(testing::Message() << a << " " << b << " -> " << r);
    EXPECT_LE(static_cast<long double>(roundedDown(r)), exact);
    EXPECT_GE(static_cast<long double>(roundedUp(r)), exact);
  }
}

TEST(BracketRounding, ExpDownAndUpEncloseTheExponential) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> argument(-700, 700);
  for (int i = 0; i < kSamples; ++i) {
    const double x = i % 2 ? argument(rng) : argument(rng) * 1e-3;
    const long double exact = std::exp(static_cast<long double>(x));
    SCOPED_TRACE(x);
    EXPECT_LE(static_cast<long double>(expDown(x)), exact);
    EXPECT_GE(static_cast<long double>(expUp(x)), exact);
    EXPECT_LT(expDown(x), expUp(x));
  }
  const Interval twoPi = twoPiEnclosure();
  EXPECT_LT(static_cast<long double>(twoPi.lo), kTwoPiL);
  EXPECT_GT(static_cast<long double>(twoPi.hi), kTwoPiL);
}

// [1/E1, E2]: E2 is an input, so the upper end is exact; 1/E1 is one division.
TEST(BracketRounding, QuadrilateralBracketIsOutwardAtTheUlp) {
  std::mt19937_64 rng(30);
  for (int i = 0; i < kSamples; ++i) {
    const Interval e1 = energyEnclosure(rng, 1e-3, 1e3), e2 = energyEnclosure(rng, 1e-3, 1e3);
    const Interval b = quadrilateralModuleBounds(e1, e2);
    const long double lower = 1 / static_cast<long double>(e1.hi);
    SCOPED_TRACE(testing::Message() << e1.hi << " " << e2.hi);
    EXPECT_LE(static_cast<long double>(b.lo), lower);
    EXPECT_GE(b.lo, std::nextafter(std::nextafter(std::nextafter(static_cast<double>(lower), 0.0), 0.0), 0.0));
    EXPECT_EQ(b.hi, e2.hi);
  }
}

// [exp(−2π E(g)), exp(−2π / E(f))]: a product or quotient with the enclosure of 2π, then exp, each rounded
// outward. E(g) log-uniform over [1e-2, 1e2] (the lower end stays a normal double), E(f) over [1e-2, 1e3]. A replica
// of the mutants over these samples puts the bound on the wrong side in 1386 (lower) and 265 (upper) of the 4000
// with fl(2π) for its enclosure and no argument rounding, and in 54 and 290 with exp unwidened (only small
// arguments: elsewhere the argument's widening covers exp's half ulp): survival below (1 − 54/4000)^4000 ≈ e⁻⁵⁴.
// (Dropping only the argument's outward rounding is never caught, nor wrong: the enclosure of 2π is already wider
// than the half ulp of one product or quotient.)
TEST(BracketRounding, AnnulusBracketIsOutwardAtTheUlp) {
  std::mt19937_64 rng(31);
  for (int i = 0; i < kSamples; ++i) {
    const Interval ef = energyEnclosure(rng, 1e-2, 1e3), eg = energyEnclosure(rng, 1e-2, 1e2);
    const Interval b = annulusModuleBounds(ef, eg);
    const long double lower = std::exp(-kTwoPiL * eg.hi), upper = std::exp(-kTwoPiL / ef.hi);
    SCOPED_TRACE(testing::Message() << ef.hi << " " << eg.hi);
    EXPECT_LE(static_cast<long double>(b.lo), lower);
    EXPECT_GE(static_cast<long double>(b.hi), upper);
    // Outward by a few ulps of the argument and of the result, no more.
    EXPECT_GE(static_cast<long double>(b.lo), lower * (1 - 1.6e-15L * (1 + kTwoPiL * eg.hi)));
    EXPECT_LE(static_cast<long double>(b.hi), upper * (1 + 1.6e-15L * (1 + kTwoPiL / ef.hi)));
  }
}

using Constraints = std::array<std::array<double, 3>, 4>;
using ComplexL = std::complex<long double>;

/// The exact box of {τ : |pτ − q|² <= E·Im τ} in long double: its sides touch the region at an extreme of a
/// boundary circle, where a circle meets the line Im τ = max q²/E (the p = 0 constraints), or where two circles
/// meet; those points, computed in long double, kept when feasible to a rounding slack of long double's.
struct BoxL {
  long double reLo, reHi, imLo, imHi;
};
BoxL exactBox(const Constraints& constraints, ComplexL inside) {
  struct Circle { long double cx, cy, r; };
  std::vector<Circle> circles;
  long double line = 0;
  for (const auto& [p, q, E] : constraints) {
    const long double P = p, Q = q, En = E;
    if (p == 0) line = std::max(line, Q * Q / En);
    else circles.push_back({Q / P, En / (2 * P * P), En / (2 * P * P)});
  }
  std::vector<ComplexL> points{inside};
  for (const Circle& c : circles) {
    points.insert(points.end(), {{c.cx - c.r, c.cy}, {c.cx + c.r, c.cy}, {c.cx, c.cy + c.r}, {c.cx, c.cy - c.r}});
    const long double dy = line - c.cy;
    if (std::abs(dy) <= c.r) {
      const long double dx = std::sqrt(c.r * c.r - dy * dy);
      points.insert(points.end(), {{c.cx - dx, line}, {c.cx + dx, line}});
    }
  }
  for (std::size_t i = 0; i < circles.size(); ++i)
    for (std::size_t j = i + 1; j < circles.size(); ++j) {
      const ComplexL c0(circles[i].cx, circles[i].cy), c1(circles[j].cx, circles[j].cy);
      const long double r0 = circles[i].r, r1 = circles[j].r, d = std::abs(c1 - c0);
      if (d == 0 || d > r0 + r1 || d < std::abs(r0 - r1)) continue;
      const long double a = (r0 * r0 - r1 * r1 + d * d) / (2 * d), h = std::sqrt(std::max(0.0L, r0 * r0 - a * a));
      const ComplexL u = (c1 - c0) / d, m = c0 + a * u;
      points.insert(points.end(), {m + ComplexL(0, h) * u, m - ComplexL(0, h) * u});
    }
  BoxL b{inside.real(), inside.real(), inside.imag(), inside.imag()};
  for (const ComplexL& z : points) {
    bool feasible = z.imag() > 0;
    for (const auto& [p, q, E] : constraints)
      feasible = feasible && std::norm(ComplexL(p * z.real() - q, p * z.imag())) <= E * z.imag() * (1 + 1e-16L);
    if (!feasible) continue;
    b = {std::min(b.reLo, z.real()), std::max(b.reHi, z.real()), std::min(b.imLo, z.imag()), std::max(b.imHi, z.imag())};
  }
  return b;
}

// The torus box from the energies E(p, q) of (p, q) = (0, 1), (1, 0), (1, 1), (1, −1): the energies of a flat torus
// τ in the fundamental domain, each widened by a random relative 1e-12 .. 1e-2 (so that τ is inside). The box's
// sides are rounded candidate points: without the pad about half of them fall inside the exact box.
TEST(BracketRounding, TorusBoxContainsTheExactRegionsBox) {
  std::mt19937_64 rng(32);
  std::uniform_real_distribution<double> re(-0.5, 0.5);
  for (int i = 0; i < kSamples; ++i) {
    const double x = re(rng), y = std::sqrt(std::max(0.0, 1 - x * x)) + logUniform(rng, 1e-3, 10);
    const std::complex<double> tau(x, y);
    Constraints c{{{0, 1, 0}, {1, 0, 0}, {1, 1, 0}, {1, -1, 0}}};
    for (auto& [p, q, E] : c) E = std::norm(p * tau - q) / y * (1 + logUniform(rng, 1e-12, 1e-2));
    const TauBox b = torusEnclosureBox(c, tau);
    const BoxL e = exactBox(c, {x, y});
    SCOPED_TRACE(testing::Message() << x << " " << y);
    EXPECT_LE(static_cast<long double>(b.re.lo), e.reLo);
    EXPECT_GE(static_cast<long double>(b.re.hi), e.reHi);
    EXPECT_LE(static_cast<long double>(b.im.lo), e.imLo);
    EXPECT_GE(static_cast<long double>(b.im.hi), e.imHi);
    // No wider than the pad (1e-12 · (1 + |τ|)) around the exact box of the energies widened by the feasibility
    // test's slack (1e-9 relative: candidates that far outside another disk are kept).
    Constraints widened = c;
    for (auto& [p, q, E] : widened) E *= 1 + 2e-9;
    const BoxL w = exactBox(widened, {x, y});
    const long double pad = 2e-12L * (1 + std::abs(tau));
    EXPECT_GE(static_cast<long double>(b.re.lo), w.reLo - pad);
    EXPECT_LE(static_cast<long double>(b.re.hi), w.reHi + pad);
    EXPECT_GE(static_cast<long double>(b.im.lo), w.imLo - pad);
    EXPECT_LE(static_cast<long double>(b.im.hi), w.imHi + pad);
  }
}

}  // namespace
}  // namespace conformod
