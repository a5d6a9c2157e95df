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
#include "conformod/invariants/period_matrix.h"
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

// The torus box (genus 1 of periodMatrixEnclosure, torus.h): from a Gram matrix Q_h >= Q(τ) of the energies with
// periods (p, q), E = (q − Xp)²/Y + p²Y, the feasible set {τ : Q(τ) <= Q_h} is the disk on the diameter from
// X_p + iY_p to X_p + iY_d, Y_p = 1/Q_qq, X_p = −Q_qp/Q_qq, Y_d = Q_pp − Q_pq²/Q_qq. Recomputed in long double,
// the exact box must lie inside the reported one, and the reported one within its pad (1e-11 of the scale) of it.
// Without the pad, nearest rounding of Y_p or X_p puts an end inside the exact box about half the time.
TEST(BracketRounding, TorusDiskBoxContainsTheExactDisk) {
  std::mt19937_64 rng(33);
  std::uniform_real_distribution<double> re(-0.5, 0.5), unit(-1, 1);
  int wrongSideWithoutPad = 0;
  for (int i = 0; i < kSamples; ++i) {
    const double x = re(rng), y = std::sqrt(std::max(0.0, 1 - x * x)) + logUniform(rng, 1e-3, 10);
    Eigen::Matrix2d q;
    q << x * x / y + y, -x / y, -x / y, 1 / y;
    Eigen::Matrix2d w;
    w << unit(rng), unit(rng), unit(rng), unit(rng);
    const Eigen::Matrix2d upper = q + logUniform(rng, 1e-12, 1e-2) * q.norm() * (w * w.transpose());
    const auto [boxRe, boxIm] = periodMatrixEnclosure(upper);
    const long double a = upper(0, 0), b = upper(0, 1), c = upper(1, 1);
    const long double yp = 1 / c, xp = -b / c, yd = a - b * b / c, radius = std::max(0.0L, (yd - yp) / 2);
    const long double exact[4] = {xp - radius, xp + radius, yp, std::max(yp, yd)};
    const double got[4] = {boxRe.lo(0, 0), boxRe.hi(0, 0), boxIm.lo(0, 0), boxIm.hi(0, 0)};
    SCOPED_TRACE(testing::Message() << x << " " << y);
    EXPECT_LE(got[0], exact[0]);
    EXPECT_GE(got[1], exact[1]);
    EXPECT_LE(got[2], exact[2]);
    EXPECT_GE(got[3], exact[3]);
    const long double scale = 1 + std::max({std::abs(exact[0]), std::abs(exact[1]), exact[3]});
    for (int k = 0; k < 4; ++k) EXPECT_LE(std::abs(got[k] - exact[k]), 2e-11L * scale) << k;
    // The double arithmetic alone (no pad) lands on the wrong side of an exact end this often:
    const double ypDouble = 1 / upper(1, 1), xpDouble = -upper(0, 1) / upper(1, 1);
    wrongSideWithoutPad += (ypDouble > yp) + (xpDouble - radius > exact[0]);
  }
  // So a dropped pad fails the containment above with near certainty (measured: a large fraction of 2·kSamples).
  EXPECT_GT(wrongSideWithoutPad, kSamples / 4);
}

}  // namespace
}  // namespace conformod
