// The labelling-free (matched) circle-domain distance and its verdict: exact relabellings, inversions and mirror
// images of exact circle domains at distance 0, symmetry, continuity across a tie of the labelling rule, the
// propagated intervals covering perturbations inside the invariants' uncertainties, and real meshes moved by exact
// Möbius maps, renumbered, mirrored and lifted to the sphere (never "not equivalent").

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <random>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/mobius.h"
#include "conformod/mesh/topology.h"
#include "conformod/shape/circle_domain_matching.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_distance.h"
#include "support/exact_circle_domains.h"
#include "support/surfaces.h"
#include "support/test_support.h"

namespace conformod {
namespace {

/// The holes of the unit disk; loop name 0 is the unit circle, name k the hole k − 1.
using Holes = std::vector<Circle>;

/// The descriptor of the exact domain normalised with loop `outerName` outer and `orderNames` (concentric, axis,
/// free), each loop's min_vertex = 100 · its name; optionally of the mirror image. Uncertainty u on every entry.
ShapeDescriptor exactDescriptor(Holes holes, int outerName, const std::vector<int>& orderNames, double u,
                                bool mirrored = false) {
  if (mirrored)
    for (Circle& c : holes) c.center = std::conj(c.center);
  std::vector<int> nameOfEntry(holes.size());
  std::iota(nameOfEntry.begin(), nameOfEntry.end(), 1);
  if (outerName != 0) {
    holes = withInnerCircleAsOuter(holes, outerName - 1);
    nameOfEntry[outerName - 1] = 0;
  }
  std::vector<int> order;
  for (int name : orderNames)
    order.push_back(static_cast<int>(std::find(nameOfEntry.begin(), nameOfEntry.end(), name) - nameOfEntry.begin()));
  ShapeDescriptor d;
  d.kind = ModuleKind::CircleDomain;
  d.loopCount = static_cast<int>(holes.size()) + 1;
  d.invariants = normalizeCircleDomainInOrder(holes, order).invariants;
  d.uncertainty.assign(d.invariants.size(), u);
  d.uncertaintySource = "richardson";
  for (int name : std::vector<int>{outerName}) d.loops.push_back({100 * name, 10, 1, "outer"});
  for (int name : orderNames) d.loops.push_back({100 * name, 10, 1, "free"});
  return d;
}

/// A face: mouth on the imaginary axis, two eyes mirror images of each other (tied under every labelling rule).
const Holes kFace = {{Complex(-0.35, 0.3), 0.15}, {Complex(0.35, 0.3), 0.15}, {Complex(0, -0.4), 0.2}};
/// Five holes without symmetry.
const Holes kFive = {{Complex(-0.4, 0.35), 0.12}, {Complex(0.3, 0.4), 0.18}, {Complex(0.05, -0.45), 0.22},
                     {Complex(0.5, -0.2), 0.08}, {Complex(-0.45, -0.25), 0.1}};

ComparisonOptions matched() {
  ComparisonOptions o;
  o.metric = DistanceMetric::Matched;
  return o;
}

TEST(CircleDomainMatching, AssignmentIsOptimalAgainstEveryPermutation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> cost(0, 1);
  for (int m = 1; m <= 6; ++m)
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> c(m * m);
      for (double& x : c) x = cost(rng);
      const std::vector<int> col = minimumCostAssignment(c, m);
      double got = 0;
      for (int i = 0; i < m; ++i) got += c[i * m + col[i]];
      std::vector<int> p(m);
      std::iota(p.begin(), p.end(), 0);
      double best = INFINITY;
      do {
        double s = 0;
        for (int i = 0; i < m; ++i) s += c[i * m + p[i]];
        best = std::min(best, s);
      } while (std::next_permutation(p.begin(), p.end()));
      EXPECT_NEAR(got, best, 1e-14) << "m = " << m;
    }
}

TEST(CircleDomainMatching, TiedEyesSwappedAreTheSameDomain) {
  // The two labellings a tie allows: either eye as the axis circle. Labelled vectors differ (c3 changes sign).
  const ShapeDescriptor a = exactDescriptor(kFace, 0, {3, 1, 2}, 1e-6), b = exactDescriptor(kFace, 0, {3, 2, 1}, 1e-6);
  ComparisonOptions labelled;
  labelled.metric = DistanceMetric::Log;
  EXPECT_GT(shapeDistance(a, b, DistanceMetric::Log), 0.5);
  EXPECT_EQ(compareShapes(a, b, labelled).equivalent, Equivalence::No);
  EXPECT_LT(shapeDistance(a, b, DistanceMetric::Matched), 1e-9);
  const ShapeComparison c = compareShapes(a, b);  // the default metric of circle domains
  EXPECT_EQ(c.metric, DistanceMetric::Matched);
  EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
  EXPECT_LT(c.distance, 1e-9);
  ASSERT_EQ(c.correspondence.size(), 4u);
}

TEST(CircleDomainMatching, RelabellingsInversionsAndMirrorImagesAreAtDistanceZero) {
  const ShapeDescriptor a = exactDescriptor(kFive, 0, {1, 2, 3, 4, 5}, 1e-6);
  struct Variant {
    int outer;
    std::vector<int> order;
    bool mirrored;
  };
  const std::vector<Variant> variants = {{0, {5, 4, 3, 2, 1}, false}, {3, {0, 1, 2, 4, 5}, false},
                                         {4, {2, 0, 5, 1, 3}, false}, {0, {1, 2, 3, 4, 5}, true},
                                         {2, {5, 3, 0, 1, 4}, true}};
  for (const Variant& v : variants) {
    const ShapeDescriptor b = exactDescriptor(kFive, v.outer, v.order, 1e-6, v.mirrored);
    const ShapeComparison c = compareShapes(a, b, matched());
    EXPECT_LT(c.distance, 1e-9) << "outer " << v.outer;
    EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
    EXPECT_EQ(c.mirrored, v.mirrored);
    // The correspondence names each loop's own image (no symmetry: it is unique).
    for (const auto& pair : c.correspondence) EXPECT_EQ(pair.a, pair.b) << pair.role;
  }
}

TEST(CircleDomainMatching, SymmetricAndZeroOnlyForEquivalentDomains) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> unit(0, 1);
  auto randomHoles = [&](int count) {
    Holes h;
    while (static_cast<int>(h.size()) < count) {
      const Complex z = std::polar(0.8 * std::sqrt(unit(rng)), 2 * M_PI * unit(rng));
      const double r = 0.03 + 0.12 * unit(rng);
      bool ok = std::abs(z) + r < 0.97;
      for (const Circle& c : h) ok = ok && std::abs(z - c.center) > r + c.radius + 0.02;
      if (ok) h.push_back({z, r});
    }
    return h;
  };
  int refused = 0, pairs = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int holes = 2 + trial % 4;
    std::vector<int> order(holes);
    std::iota(order.begin(), order.end(), 1);
    const ShapeDescriptor a = exactDescriptor(randomHoles(holes), 0, order, 1e-4);
    const ShapeDescriptor b = exactDescriptor(randomHoles(holes), 0, order, 1e-4);
    const double ab = shapeDistance(a, b, DistanceMetric::Matched), ba = shapeDistance(b, a, DistanceMetric::Matched);
    EXPECT_NEAR(ab, ba, 1e-12);
    // Never more than the labelled distance (the stored labellings are one correspondence).
    EXPECT_LE(ab, shapeDistance(a, b, DistanceMetric::Log) + 1e-12);
    ++pairs;
    refused += compareShapes(a, b, matched()).equivalent == Equivalence::No;
  }
  EXPECT_GE(refused, pairs * 9 / 10) << "random different domains must (almost always) be refused";
}

TEST(CircleDomainMatching, ContinuousAcrossATieOfTheLabellingRule) {
  // The eyes' radii cross at t = 0: a rule labelling by size swaps them there, the labelled vector jumps, the
  // matched distance between neighbours of the family goes to 0 with the step.
  auto face = [](double t) {
    Holes h = kFace;
    h[0].radius += t;
    h[1].radius -= t;
    return h;
  };
  auto ruleLabelled = [&](double t) {
    return exactDescriptor(face(t), 0, t >= 0 ? std::vector<int>{3, 1, 2} : std::vector<int>{3, 2, 1}, 1e-6);
  };
  for (double step : {1e-3, 1e-5, 1e-7}) {
    const ShapeDescriptor before = ruleLabelled(-step / 2), after = ruleLabelled(step / 2);
    EXPECT_GT(shapeDistance(before, after, DistanceMetric::Log), 0.5);
    EXPECT_LT(shapeDistance(before, after, DistanceMetric::Matched), 20 * step) << "step " << step;
  }
}

TEST(CircleDomainMatching, PerturbationsInsideTheUncertaintiesAreNeverRefused) {
  // B: A inverted in a hole (another outer loop) and relabelled; then each entry of B's stored vector moved to a
  // corner of its uncertainty box. The truth is A, so the verdict must never be "no".
  const ShapeDescriptor a = exactDescriptor(kFive, 0, {1, 2, 3, 4, 5}, 2e-5);
  const ShapeDescriptor exactB = exactDescriptor(kFive, 4, {2, 0, 5, 1, 3}, 2e-5);
  std::mt19937 rng(99);
  std::bernoulli_distribution sign(0.5);
  int yes = 0;
  for (int trial = 0; trial < 100; ++trial) {
    ShapeDescriptor b = exactB;
    for (std::size_t i = 0; i < b.invariants.size(); ++i) b.invariants[i] += (sign(rng) ? 1 : -1) * b.uncertainty[i];
    const ShapeComparison c = compareShapes(a, b, matched());
    EXPECT_NE(c.equivalent, Equivalence::No) << c.reason;
    EXPECT_GE(c.distanceBounds.hi, c.distance);
    yes += c.equivalent == Equivalence::Yes;
  }
  EXPECT_EQ(yes, 100);  // the widest hull (a small circle's log radius) stays below the 0.05 tolerance
  // Twice the uncertainty out along one entry: the intervals of every correspondence are disjoint.
  ShapeDescriptor far = exactB;
  far.invariants[0] *= 1.05;
  EXPECT_EQ(compareShapes(a, far, matched()).equivalent, Equivalence::No);
}

TEST(CircleDomainMatching, VerdictIsTakenInTheBestConditionedNormalisation) {
  // A domain with a tiny hole, 1 % relative uncertainties, and B its own vector moved to corners of that box: the
  // closest correspondence is the identity, but its minimising role triple may make the tiny hole the outer circle,
  // where the propagated intervals are ~10x wider than the tolerance. Equivalence under a fixed correspondence does
  // not depend on the normalisation, so the verdict is taken in the stored roles too: always "yes" (the hull there
  // is at most 4 % of a radius). Judged only in the minimiser's triple, 66 of these 240 comparisons are not "yes".
  const std::vector<Holes> domains = {{{Complex(0.3, 0.1), 0.25}, {Complex(-0.5, -0.3), 0.04}},
                                      {{Complex(0.1, -0.4), 0.3}, {Complex(0.55, 0.4), 0.03}}};
  std::mt19937 rng(5);
  std::bernoulli_distribution sign(0.5);
  for (const Holes& holes : domains)
    for (const std::vector<int>& order : {std::vector<int>{1, 2}, std::vector<int>{2, 1}}) {
      ShapeDescriptor a = exactDescriptor(holes, 0, order, 0);
      for (std::size_t i = 0; i < a.invariants.size(); ++i) a.uncertainty[i] = 0.01 * a.invariants[i];
      for (int trial = 0; trial < 30; ++trial) {
        ShapeDescriptor b = a;
        for (std::size_t i = 0; i < b.invariants.size(); ++i) b.invariants[i] += (sign(rng) ? 1 : -1) * a.uncertainty[i];
        const ShapeComparison c = compareShapes(a, b, matched());
        EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
        EXPECT_EQ(compareShapes(b, a, matched()).equivalent, Equivalence::Yes);
      }
    }
}

TEST(CircleDomainMatching, RoundingNeverDecides) {
  // Equal domains whose vectors differ by rounding only, with (claimed) uncertainties below it: not "no".
  ShapeDescriptor a = exactDescriptor(kFive, 0, {1, 2, 3, 4, 5}, 0), b = a;
  for (std::size_t i = 0; i < b.invariants.size(); ++i) b.invariants[i] = std::nextafter(b.invariants[i], 2.0);
  for (DistanceMetric m : {DistanceMetric::Log, DistanceMetric::Matched}) {
    ComparisonOptions o;
    o.metric = m;
    EXPECT_EQ(compareShapes(a, b, o).equivalent, Equivalence::Yes) << toString(m);
  }
}

TEST(CircleDomainMatching, UndecidedHintsNameOnlyWhatCircleDomainsAccept) {
  // --refine-to is refused for circle domains: an undecided verdict must not suggest it.
  const ShapeDescriptor wide = exactDescriptor(kFive, 0, {1, 2, 3, 4, 5}, 0.05);
  ShapeDescriptor unknown = wide;
  unknown.uncertainty.assign(unknown.uncertainty.size(), INFINITY);
  for (DistanceMetric m : {DistanceMetric::Matched, DistanceMetric::Log}) {
    ComparisonOptions o;
    o.metric = m;
    const ShapeComparison c = compareShapes(wide, wide, o), u = compareShapes(wide, unknown, o);
    EXPECT_EQ(c.equivalent, Equivalence::Undecided) << c.reason;
    EXPECT_EQ(u.equivalent, Equivalence::Undecided) << u.reason;
    const auto names = [](const FieldText& hint) {
      std::string out;
      for (const RequestField& f : hint.fields) out += f.name + "=" + f.value + ";";
      return out;
    };
    EXPECT_EQ(names(c.hint), "tolerance=;") << explanation(c);  // never refine_to: refused for circle domains
    EXPECT_NE(c.hint.text.find("mesh the surfaces finer"), std::string::npos) << explanation(c);
    EXPECT_EQ(names(u.hint), "error_estimate=true;") << explanation(u);
  }
}

TEST(CircleDomainMatching, SearchBoundIsStatedNotTruncated) {
  ShapeDescriptor d;
  d.kind = ModuleKind::CircleDomain;
  d.loopCount = kMaxMatchedLoops + 1;
  Holes many;
  for (int k = 0; k < kMaxMatchedLoops; ++k) many.push_back({std::polar(0.6, 2 * M_PI * k / kMaxMatchedLoops), 0.05});
  std::vector<int> order(many.size());
  std::iota(order.begin(), order.end(), 1);
  d = exactDescriptor(many, 0, order, 1e-6);
  EXPECT_EQ(resolvedMetric(DistanceMetric::Auto, d), DistanceMetric::Log);
  const ShapeComparison c = compareShapes(d, d);
  EXPECT_EQ(c.metric, DistanceMetric::Log);
  EXPECT_NE(c.reason.find("bounded at 16 loops"), std::string::npos) << c.reason;
  EXPECT_THROW(shapeDistance(d, d, DistanceMetric::Matched), InvalidRequestError);
}

// ---- real meshes --------------------------------------------------------------------------------------------------

struct Computed {
  ShapeDescriptor descriptor;
  CircleDomainResult result;
};

Computed computed(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, bool errorEstimate = true) {
  const test::Surface s = test::makeSurface(V, F);
  const TopologyInfo topology = analyzeTopology(s.mesh, *s.conn);
  CircleDomainOptions options;
  options.errorEstimate = errorEstimate;
  Computed c{{}, computeCircleDomain(s.mesh, *s.conn, topology, options)};
  c.descriptor = describe(c.result, topology);
  return c;
}

std::vector<Eigen::Vector2d> centersOf(const Holes& h) {
  std::vector<Eigen::Vector2d> c;
  for (const Circle& x : h) c.emplace_back(x.center.real(), x.center.imag());
  return c;
}
std::vector<double> radiiOf(const Holes& h) {
  std::vector<double> r;
  for (const Circle& x : h) r.push_back(x.radius);
  return r;
}

TEST(CircleDomainMatching, MeshesMovedByExactMobiusMapsRenumberedMirroredAndLifted) {
  const GeneratedSurface face = circleDomainMesh(centersOf(kFace), radiiOf(kFace), 0.08);
  const Computed a = computed(face.V, face.F);
  const Complex p(0.3, 0.2), eye = kFace[0].center;
  const Eigen::MatrixX3d automorphism =
      test::planarImage(face.V, [&](Complex z) { return (z - p) / (1.0 - std::conj(p) * z); });
  const Eigen::MatrixX3d inversion = test::planarImage(face.V, [&](Complex z) { return kFace[0].radius / (z - eye); });
  Eigen::MatrixX3i reversed = face.F;
  reversed.col(1).swap(reversed.col(2));
  const Eigen::MatrixX3d mirror = test::planarImage(face.V, [](Complex z) { return std::conj(z); });
  const test::Reindexed renumbered = test::reindex(face.V, face.F);
  struct Case {
    const char* name;
    Eigen::MatrixX3d V;
    Eigen::MatrixX3i F;
    bool exactMobius;  // the same discrete conformal class: "yes" required
  };
  const std::vector<Case> cases = {{"disk automorphism", automorphism, face.F, true},
                                   {"inversion in an eye (the eye becomes outer)", inversion, face.F, true},
                                   {"mirror image, faces reversed", mirror, reversed, true},
                                   {"faces reversed only", face.V, reversed, true},
                                   {"renumbered", renumbered.V, renumbered.F, true},
                                   {"stereographic lift", test::liftToSphere(face.V, 0.8), face.F, false}};
  for (const Case& k : cases) {
    const Computed b = computed(k.V, k.F);
    const ShapeComparison c = compareShapes(a.descriptor, b.descriptor);
    EXPECT_NE(c.equivalent, Equivalence::No) << k.name << ": " << c.reason;
    if (k.exactMobius) EXPECT_EQ(c.equivalent, Equivalence::Yes) << k.name << ": " << c.reason;
    EXPECT_LE(c.distance, c.distanceBounds.hi) << k.name;
    EXPECT_NEAR(c.distance, compareShapes(b.descriptor, a.descriptor).distance, 1e-12) << k.name;
  }
}

TEST(CircleDomainMatching, CorrespondenceOfARenumberedMeshNamesTheImageLoops) {
  const GeneratedSurface five = circleDomainMesh(centersOf(kFive), radiiOf(kFive), 0.08);
  const test::Reindexed r = test::reindex(five.V, five.F);
  const Computed a = computed(five.V, five.F), b = computed(r.V, r.F);
  const ShapeComparison c = compareShapes(a.descriptor, b.descriptor);
  ASSERT_EQ(c.correspondence.size(), 6u);
  const test::Surface s = test::makeSurface(five.V, five.F);
  const TopologyInfo topology = analyzeTopology(s.mesh, *s.conn);
  for (const auto& pair : c.correspondence) {
    // B's name of A's loop: the smallest new id over the loop's vertices.
    int expected = -1;
    for (const BoundaryLoop& loop : topology.loops)
      if (loop.minVertex == pair.a) {
        expected = INT32_MAX;
        for (int v : loop.vertices) expected = std::min(expected, r.newId[s.mesh.inputVertex[v]]);
      }
    EXPECT_EQ(pair.b, expected) << pair.role;
  }
}

TEST(CircleDomainMatching, LabellingDoesNotDependOnTheErrorEstimate) {
  const GeneratedSurface face = circleDomainMesh(centersOf(kFace), radiiOf(kFace), 0.06);
  const test::Reindexed renumbered = test::reindex(face.V, face.F);
  for (const auto& [V, F] : {std::pair{face.V, face.F}, std::pair{renumbered.V, renumbered.F}}) {
    const Computed with = computed(V, F, true), without = computed(V, F, false);
    ASSERT_EQ(with.result.circles.size(), without.result.circles.size());
    for (std::size_t k = 0; k < with.result.circles.size(); ++k)
      EXPECT_EQ(with.result.circles[k].minVertex, without.result.circles[k].minVertex) << "position " << k;
    EXPECT_EQ(with.result.invariants, without.result.invariants);
    // Floors: no uncertainty below the flow's own residual.
    for (double u : with.result.uncertainty) EXPECT_GE(u, with.result.flow.finalCurvatureError);
  }
}

}  // namespace
}  // namespace conformod
