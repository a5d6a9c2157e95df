// Möbius automorphisms of the disk and the canonical normalization of circle domains (docs/math.md "Circle domains").
#include <gtest/gtest.h>

#include <cmath>

#include "conformod/errors.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/invariants/mobius.h"

using namespace conformod;

namespace {

double maxRadialDeviation(const DiskAutomorphism& phi, const Circle& source, const Circle& image) {
  double dev = 0;
  for (int k = 0; k < 64; ++k) {
    const Complex z = source.center + source.radius * std::polar(1.0, 2 * M_PI * k / 64);
    dev = std::max(dev, std::abs(std::abs(phi(z) - image.center) - image.radius));
  }
  return dev;
}

const std::vector<Circle> kDomain = {{{0.3, 0.1}, 0.2}, {{-0.4, 0.2}, 0.15}, {{0.0, -0.5}, 0.25}, {{0.55, -0.45}, 0.1}};

}  // namespace

TEST(Mobius, AutomorphismPreservesUnitCircle) {
  const DiskAutomorphism phi{{0.3, -0.5}, std::polar(1.0, 0.7)};
  for (int k = 0; k < 16; ++k) EXPECT_NEAR(std::abs(phi(std::polar(1.0, 0.4 * k))), 1.0, 1e-14);
  EXPECT_LT(std::abs(phi(phi.a)), 1e-15);
}

TEST(Mobius, ImageOfCircleIsExact) {
  const DiskAutomorphism phi{{-0.6, 0.2}, std::polar(1.0, -1.1)};
  for (const Circle& c : kDomain) {
    const Circle img = imageOfCircle(phi, c);
    EXPECT_LT(maxRadialDeviation(phi, c, img), 1e-13);
  }
  // Identity.
  const Circle img = imageOfCircle(DiskAutomorphism{}, kDomain[0]);
  EXPECT_NEAR(std::abs(img.center - kDomain[0].center), 0, 1e-15);
  EXPECT_DOUBLE_EQ(img.radius, kDomain[0].radius);
}

TEST(Mobius, ConcentricAutomorphismAndRadiusFormula) {
  for (const Circle& c : kDomain) {
    const DiskAutomorphism phi = concentricAutomorphism(c);
    const Circle img = imageOfCircle(phi, c);
    EXPECT_LT(std::abs(img.center), 1e-13);
    EXPECT_NEAR(img.radius, concentricRadius(c), 1e-13);
    // The closed form of docs/math.md "Annulus", b = 1 − c² + ρ², r = [b − √(b² − 4ρ²)]/(2ρ).
    EXPECT_NEAR(concentricRadius(c), eccentricAnnulusModule(std::abs(c.center), c.radius), 1e-13);
  }
  EXPECT_DOUBLE_EQ(concentricRadius({{0, 0}, 0.37}), 0.37);
}

TEST(Mobius, ConcentricRadiusIsInvariant) {
  const DiskAutomorphism phi{{0.45, 0.35}, std::polar(1.0, 2.0)};
  for (const Circle& c : kDomain) EXPECT_NEAR(concentricRadius(imageOfCircle(phi, c)), concentricRadius(c), 1e-13);
}

TEST(Mobius, CanonicalDomainIsAFixedPoint) {
  // Already normalized: concentric circle of the largest concentric radius, axis circle on +i.
  const std::vector<Circle> canonical = {{{0, 0}, 0.3}, {{0, 0.6}, 0.12}, {{-0.5, -0.4}, 0.08}};
  const CircleDomainNormalization n = normalizeCircleDomain(canonical);
  ASSERT_EQ(n.order, (std::vector<int>{0, 1, 2}));
  const std::vector<double> expected = {0.3, 0.6, 0.12, -0.5, -0.4, 0.08};
  ASSERT_EQ(n.invariants.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) EXPECT_NEAR(n.invariants[k], expected[k], 1e-14);
}

TEST(Mobius, NormalizationIsInvariantUnderDiskAutomorphisms) {
  const CircleDomainNormalization ref = normalizeCircleDomain(kDomain);
  ASSERT_EQ(ref.invariants.size(), 1u + 2u + 3u * (kDomain.size() - 2));
  for (const DiskAutomorphism& phi : {DiskAutomorphism{{0.5, 0.1}, std::polar(1.0, 0.3)},
                                      DiskAutomorphism{{-0.2, -0.7}, std::polar(1.0, -2.5)},
                                      DiskAutomorphism{{0, 0}, std::polar(1.0, 1.0)}}) {
    std::vector<Circle> moved;
    for (const Circle& c : kDomain) moved.push_back(imageOfCircle(phi, c));
    const CircleDomainNormalization n = normalizeCircleDomain(moved);
    EXPECT_EQ(n.order, ref.order);
    for (std::size_t k = 0; k < ref.invariants.size(); ++k) EXPECT_NEAR(n.invariants[k], ref.invariants[k], 1e-12);
  }
  // Relabelling the input does not change the result either (the rule is by concentric radius).
  std::vector<Circle> reversed(kDomain.rbegin(), kDomain.rend());
  const CircleDomainNormalization n = normalizeCircleDomain(reversed);
  for (std::size_t k = 0; k < ref.invariants.size(); ++k) EXPECT_NEAR(n.invariants[k], ref.invariants[k], 1e-14);
}

TEST(Mobius, NormalizedDomainHasTheDocumentedShape) {
  const CircleDomainNormalization n = normalizeCircleDomain(kDomain);
  EXPECT_LT(std::abs(n.circles[0].center), 1e-15);
  EXPECT_EQ(n.circles[1].center.real(), 0.0);
  EXPECT_GT(n.circles[1].center.imag(), 0.0);
  for (std::size_t k = 1; k < n.concentricRadii.size(); ++k) EXPECT_GE(n.concentricRadii[k - 1], n.concentricRadii[k]);
  for (std::size_t k = 0; k < n.circles.size(); ++k) {
    EXPECT_LT(maxRadialDeviation(n.map, kDomain[n.order[k]], n.circles[k]), 1e-12);
    EXPECT_LT(std::abs(n.circles[k].center) + n.circles[k].radius, 1.0);  // still inside the disk
  }
}

TEST(Mobius, OverridesAndErrors) {
  const CircleDomainNormalization n = normalizeCircleDomain(kDomain, 3, 0);
  EXPECT_EQ(n.order[0], 3);
  EXPECT_EQ(n.order[1], 0);
  EXPECT_NEAR(n.invariants[0], concentricRadius(kDomain[3]), 1e-13);
  const CircleDomainNormalization onlyAxis = normalizeCircleDomain(kDomain, -1, n.order[0] == 0 ? 1 : 0);
  EXPECT_NE(onlyAxis.order[0], onlyAxis.order[1]);
  EXPECT_THROW(normalizeCircleDomain({}), InvalidRequestError);
  EXPECT_THROW(normalizeCircleDomain(kDomain, 1, 1), InvalidRequestError);
  EXPECT_THROW(normalizeCircleDomain(kDomain, 7), InvalidRequestError);
  // One inner circle: the annulus, invariants = {r}.
  const CircleDomainNormalization annulus = normalizeCircleDomain({kDomain[0]});
  ASSERT_EQ(annulus.invariants.size(), 1u);
  EXPECT_NEAR(annulus.invariants[0], concentricRadius(kDomain[0]), 1e-14);
}

TEST(Mobius, TieBreakKeyOrdersSymmetricCircles) {
  // Two congruent circles symmetric about the origin have equal concentric radii: the key decides.
  const std::vector<Circle> sym = {{{0.5, 0}, 0.1}, {{-0.5, 0}, 0.1}};
  EXPECT_EQ(normalizeCircleDomain(sym, -1, -1, {7, 3}).order[0], 1);
  EXPECT_EQ(normalizeCircleDomain(sym, -1, -1, {3, 7}).order[0], 0);
}
