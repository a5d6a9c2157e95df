// Distances and equivalence verdicts: metric properties, reciprocity, invariance of real computations, and the
// error for comparing different classes.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>

#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/refinement.h"
#include "conformod/shape/shape_distance.h"
#include "support/surfaces.h"
#include "support/test_support.h"

namespace conformod {
namespace {

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

ShapeDescriptor oneD(ModuleKind kind, double m, double lo, double hi) {
  ShapeDescriptor d;
  d.kind = kind;
  d.loopCount = kind == ModuleKind::Quadrilateral ? 1 : 2;
  d.invariants = {m};
  d.uncertainty = {std::max(hi - m, m - lo)};
  d.bounds = Interval{lo, hi};
  d.quality = (hi - lo) / m;
  return d;
}

ShapeDescriptor randomCircleDomain(std::mt19937& rng, int loops) {
  std::uniform_real_distribution<double> radius(0.02, 0.6), centre(-0.8, 0.8), unc(0, 1e-3);
  ShapeDescriptor d;
  d.kind = ModuleKind::CircleDomain;
  d.loopCount = loops;
  d.invariants.resize(ShapeDescriptor::expectedSize(d.kind, loops));
  for (std::size_t i = 0; i < d.invariants.size(); ++i) d.invariants[i] = d.isRadiusEntry(i) ? radius(rng) : centre(rng);
  d.uncertainty.assign(d.invariants.size(), unc(rng));
  return d;
}

TEST(ShapeDistance, MetricAxiomsOnRandomDescriptors) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> module(0.05, 20.0);
  for (DistanceMetric metric : {DistanceMetric::L2, DistanceMetric::Log}) {
    for (int trial = 0; trial < 300; ++trial) {
      std::vector<ShapeDescriptor> s;
      if (trial % 2 == 0) {
        for (int k = 0; k < 3; ++k) {
          const double m = module(rng);
          s.push_back(oneD(ModuleKind::Quadrilateral, m, m * 0.99, m * 1.01));
        }
      } else {
        for (int k = 0; k < 3; ++k) s.push_back(randomCircleDomain(rng, 5));
      }
      const double ab = shapeDistance(s[0], s[1], metric), ba = shapeDistance(s[1], s[0], metric);
      const double bc = shapeDistance(s[1], s[2], metric), ac = shapeDistance(s[0], s[2], metric);
      EXPECT_EQ(ab, ba);                                  // symmetry, exactly
      EXPECT_EQ(shapeDistance(s[0], s[0], metric), 0.0);  // zero on identical
      EXPECT_GT(ab, 0.0);                                 // positive on distinct
      EXPECT_LE(ac, ab + bc + 1e-12 * (ab + bc));         // triangle inequality (both are Euclidean norms)
    }
  }
}

TEST(ShapeDistance, LogDistanceIsTheLogModulusDistance) {
  const auto a = oneD(ModuleKind::Annulus, 0.2, 0.19, 0.21), b = oneD(ModuleKind::Annulus, 0.5, 0.49, 0.51);
  EXPECT_NEAR(shapeDistance(a, b, DistanceMetric::Log), std::log(0.5 / 0.2), 1e-15);
  EXPECT_NEAR(shapeDistance(a, b, DistanceMetric::L2), 0.3, 1e-15);
  // Scale-free: multiplying both modules by the same factor keeps the log distance.
  const auto a3 = oneD(ModuleKind::Quadrilateral, 3.0, 2.9, 3.1), b3 = oneD(ModuleKind::Quadrilateral, 7.5, 7.4, 7.6);
  const auto a1 = oneD(ModuleKind::Quadrilateral, 0.3, 0.29, 0.31), b1 = oneD(ModuleKind::Quadrilateral, 0.75, 0.74, 0.76);
  EXPECT_NEAR(shapeDistance(a3, b3), shapeDistance(a1, b1), 1e-14);
  EXPECT_NE(shapeDistance(a3, b3, DistanceMetric::L2), shapeDistance(a1, b1, DistanceMetric::L2));
}

/// Reciprocity on real computations: relabelling the corners by a quarter turn maps h to 1/h; the log distance
/// between two quadrilaterals is the same in both labellings, the paper's L2 distance is not.
TEST(ShapeDistance, LogDistanceIsSymmetricUnderReciprocity) {
  const double maxEdge = sanitized() ? 0.12 : 0.06;
  auto describeDisk = [&](const std::vector<double>& angles, int shift) {
    const auto g = diskMesh(angles, maxEdge);
    auto s = test::makeSurface(g);
    ModuleRequest req;
    std::array<long long, 4> c{};
    for (int k = 0; k < 4; ++k) c[k] = g.marked[(k + shift) % 4];
    req.corners = c;
    return describe(computeModule(s.mesh, *s.conn, req));
  };
  const std::vector<double> anglesA = {0, 1, 2.5, 4}, anglesB = {0, 1.2, 3.0, 4.4};
  const auto a0 = describeDisk(anglesA, 0), a1 = describeDisk(anglesA, 1);
  const auto b0 = describeDisk(anglesB, 0), b1 = describeDisk(anglesB, 1);
  EXPECT_NEAR(shapeDistance(a0, b0), shapeDistance(a1, b1), 1e-9);
  EXPECT_GT(std::abs(shapeDistance(a0, b0, DistanceMetric::L2) - shapeDistance(a1, b1, DistanceMetric::L2)), 1e-3);
  // The same disk, corners relabelled, is a different quadrilateral: the corner choice matters.
  EXPECT_EQ(compareShapes(a0, a1).equivalent, Equivalence::No);
}

TEST(ShapeDistance, DifferentClassesAreAnErrorThatSaysWhy) {
  const auto q = oneD(ModuleKind::Quadrilateral, 1.0, 0.99, 1.01), a = oneD(ModuleKind::Annulus, 0.5, 0.49, 0.51);
  try {
    shapeDistance(q, a);
    FAIL() << "no error";
  } catch (const InvalidRequestError& e) {
    EXPECT_EQ(e.kind(), ErrorKind::InvalidRequest);  // CLI exit 4
    const std::string m = e.what();
    EXPECT_NE(m.find("quadrilateral (1 loop)"), std::string::npos) << m;
    EXPECT_NE(m.find("annulus (2 loops)"), std::string::npos) << m;
  }
  std::mt19937 rng(1);
  EXPECT_THROW(compareShapes(randomCircleDomain(rng, 4), randomCircleDomain(rng, 5)), InvalidRequestError);
}

TEST(ShapeComparison, VerdictFollowsTheBrackets) {
  // Disjoint brackets: rigorously different.
  auto c = compareShapes(oneD(ModuleKind::Quadrilateral, 1.0, 0.995, 1.005), oneD(ModuleKind::Quadrilateral, 1.02, 1.01, 1.03));
  EXPECT_EQ(c.equivalent, Equivalence::No);
  EXPECT_TRUE(c.rigorous);
  EXPECT_NEAR(c.distanceBounds.lo, std::log(1.01 / 1.005), 1e-15);
  EXPECT_NEAR(c.distanceBounds.hi, std::log(1.03 / 0.995), 1e-15);
  EXPECT_LE(c.distanceBounds.lo, c.distance);
  EXPECT_GE(c.distanceBounds.hi, c.distance);
  // Overlapping narrow brackets: equivalent within tolerance.
  c = compareShapes(oneD(ModuleKind::Annulus, 0.5, 0.499, 0.501), oneD(ModuleKind::Annulus, 0.5005, 0.4995, 0.5015));
  EXPECT_EQ(c.equivalent, Equivalence::Yes);
  EXPECT_EQ(c.distanceBounds.lo, 0.0);
  // Overlapping but wide: undecided; a looser tolerance decides.
  const auto wideA = oneD(ModuleKind::Annulus, 0.5, 0.45, 0.55), wideB = oneD(ModuleKind::Annulus, 0.52, 0.47, 0.57);
  EXPECT_EQ(compareShapes(wideA, wideB).equivalent, Equivalence::Undecided);
  ComparisonOptions loose;
  loose.tolerance = 0.5;
  EXPECT_EQ(compareShapes(wideA, wideB, loose).equivalent, Equivalence::Yes);
  // Unknown precision (infinite uncertainty) can never be "yes".
  std::mt19937 rng(7);
  auto x = randomCircleDomain(rng, 3);
  x.uncertainty.assign(x.uncertainty.size(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(compareShapes(x, x).equivalent, Equivalence::Undecided);
  auto y = randomCircleDomain(rng, 3);
  EXPECT_FALSE(compareShapes(y, y).rigorous);
}

TEST(ShapeComparison, CircleDomainVerdictsUseTheErrorEstimate) {
  // The labelled verdict, entry by entry (random vectors need not be valid circle domains, which the matched
  // metric's renormalisations need; test_circle_domain_matching.cpp tests that one).
  ComparisonOptions labelled;
  labelled.metric = DistanceMetric::Log;
  std::mt19937 rng(11);
  auto a = randomCircleDomain(rng, 4);
  a.uncertainty.assign(a.uncertainty.size(), 2e-4);  // an error estimate (circle_domain_estimate.h)
  auto near = a, far = a;
  for (std::size_t i = 0; i < a.invariants.size(); ++i) {
    near.invariants[i] += a.isRadiusEntry(i) ? 1e-4 * a.invariants[i] : 1e-4;  // within both estimates
    far.invariants[i] += a.isRadiusEntry(i) ? 1e-3 * a.invariants[i] : 1e-3;   // 0.1 %: beyond them
  }
  for (std::size_t i = 0; i < a.invariants.size(); ++i)
    if (a.isRadiusEntry(i)) a.uncertainty[i] = near.uncertainty[i] = far.uncertainty[i] = 2e-4 * a.invariants[i];
  auto c = compareShapes(a, near, labelled);
  EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
  EXPECT_FALSE(c.rigorous);
  // No fixed allowance any more: a 0.1 % change that the 1 % allowance used to call "yes" is now "no".
  c = compareShapes(a, far, labelled);
  EXPECT_EQ(c.equivalent, Equivalence::No) << c.reason;
  EXPECT_NE(c.reason.find("not rigorous"), std::string::npos);
  // The optional allowance still widens the intervals when asked.
  ComparisonOptions widened = labelled;
  widened.discretizationAllowance = 0.01;
  EXPECT_EQ(compareShapes(a, far, widened).equivalent, Equivalence::Yes);
  // Without an estimate (+inf) nothing can be decided.
  auto unknown = far;
  unknown.uncertainty.assign(unknown.uncertainty.size(), std::numeric_limits<double>::infinity());
  EXPECT_EQ(compareShapes(a, unknown, labelled).equivalent, Equivalence::Undecided);
  // Rigorous kinds ignore the allowance.
  const auto q1 = oneD(ModuleKind::Quadrilateral, 1.0, 0.9999, 1.0001), q2 = oneD(ModuleKind::Quadrilateral, 1.001, 1.0009, 1.0011);
  EXPECT_EQ(compareShapes(q1, q2, widened).equivalent, Equivalence::No);
}

/// The paper's experiment on generated surfaces: a rigid motion + scaling and a midpoint subdivision of the same
/// surface are the same conformal shape (brackets overlap); a different rectangle is not.
TEST(ShapeComparison, RigidMotionScalingAndSubdivisionAreEquivalent) {
  const auto g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, sanitized() ? 0.5 : 0.25);
  const std::array<long long, 4> corners{g.marked[0], g.marked[1], g.marked[2], g.marked[3]};
  auto describeMesh = [&](const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
    auto s = test::makeSurface(V, F);
    ModuleRequest req;
    req.corners = corners;
    return describe(computeModule(s.mesh, *s.conn, req));
  };
  const auto base = describeMesh(g.V, g.F);
  const auto moved = describeMesh(test::rigidMotion(g.V, 3.7), g.F);
  Eigen::MatrixX3d V = g.V;
  Eigen::MatrixX3i F = g.F;
  subdivideMidpoint(V, F);
  const auto fine = describeMesh(V, F);
  ComparisonOptions opt;
  opt.tolerance = 0.1;
  EXPECT_NEAR(shapeDistance(base, moved), 0.0, 1e-9);
  EXPECT_EQ(compareShapes(base, moved, opt).equivalent, Equivalence::Yes);
  const auto sub = compareShapes(base, fine, opt);
  EXPECT_NE(sub.equivalent, Equivalence::No) << sub.reason;  // same PL surface: brackets must overlap
  EXPECT_EQ(sub.distanceBounds.lo, 0.0);
  EXPECT_LT(shapeDistance(base, fine), base.quality);
  // Subdivision tightens the bracket around the same value.
  EXPECT_LT(fine.bounds->width(), base.bounds->width());
  // The exact module (Schwarz–Christoffel, docs/math.md "Quadrilateral") lies in both brackets.
  EXPECT_TRUE(base.bounds->contains(1.17336589158553));
  EXPECT_TRUE(fine.bounds->contains(1.17336589158553));
  // A different quadrilateral is told apart.
  const auto other = polygonQuadrilateralMesh({8, 3}, {-1, 1}, sanitized() ? 0.5 : 0.25);
  auto s = test::makeSurface(other);
  ModuleRequest req;
  req.corners = std::array<long long, 4>{other.marked[0], other.marked[1], other.marked[2], other.marked[3]};
  const auto otherD = describe(computeModule(s.mesh, *s.conn, req));
  EXPECT_EQ(compareShapes(base, otherD, opt).equivalent, Equivalence::No);
  // Measured error 4.7e-5 (7.1e-4 on the sanitizer build's coarser mesh).
  EXPECT_NEAR(shapeDistance(base, otherD), std::log(1.17336589158553 / 0.71853428024898), sanitized() ? 2e-3 : 1.5e-4);
}

}  // namespace
}  // namespace conformod
