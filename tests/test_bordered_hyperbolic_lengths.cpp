// Hyperbolic boundary lengths of bordered surfaces of genus >= 1 in `module` (ModuleRequest::hyperbolicLengths,
// invariants/bordered_hyperbolic_lengths.h) against exact answers: cyclic covers of planar domains, meshed
// independently on every sheet, whose boundary geodesics are d times their base loop's (d the covering degree); the
// base lengths are the smooth domain's (support/coarse_loop_domains.h: half the spacing on the exact curves, two
// interpolatory subdivisions, extrapolated). Also: genus-0 domains give the circle-domain path's numbers, and the
// lengths do not move under an inversion of space or a renumbering of the vertices.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <random>
#include <vector>

#include <nlohmann/json.hpp>

#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "conformod/mesh/polygon_soup.h"
#include "support/planar_covers.h"
#include "support/test_support.h"

using namespace conformod;
using namespace conformod::test;

namespace {

StarCurve circle(double x, double y, double r, int samples) {
  StarCurve c;
  c.shape = "circle", c.center = {x, y}, c.scale = r, c.samples = samples;
  return c;
}

/// The unit disk minus three round holes, 4 loops.
Domain fourLoopDomain() {
  Domain d;
  d.outer.shape = "circle";
  d.holes = {circle(-0.45, 0.05, 0.17, 48), circle(0.35, 0.3, 0.2, 56), circle(0.2, -0.45, 0.15, 44)};
  d.edge = 0.085;
  return d;
}

/// The unit disk minus two round holes, 3 loops.
Domain threeLoopDomain() {
  Domain d;
  d.outer.shape = "circle";
  d.holes = {circle(-0.35, 0.1, 0.2, 48), circle(0.35, -0.05, 0.17, 44)};
  d.edge = 0.1;
  return d;
}

struct Computed {
  TriangleMesh mesh;
  std::unique_ptr<SurfaceMesh> conn;
  ModuleReport report;
};

Computed moduleOf(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, ModuleRequest request) {
  Computed c{triangleMeshFromArrays(V, F), nullptr, {}};
  c.conn = std::make_unique<SurfaceMesh>(c.mesh.F, static_cast<int>(c.mesh.V.rows()), &c.mesh.inputVertex);
  c.report = computeModule(c.mesh, *c.conn, request);
  return c;
}

ModuleRequest lengthsRequest() {
  ModuleRequest r;
  r.hyperbolicLengths = true;
  return r;
}

const std::vector<BorderedHyperbolicLength>& lengthsOf(const ModuleReport& r) {
  const PeriodMatrixModule* p = r.periodMatrix();
  if (!p || !p->hyperbolicLengths) throw NumericalError("no hyperbolic lengths in the report");
  return p->hyperbolicLengths->loops;
}

}  // namespace

// The double cover of a 4-loop domain with monodromy 1 around every loop is a genus-1 surface with 4 loops, each
// covering its base loop twice: the reported uncertainty covers |L − 2 L_base| for every loop and overstates it less
// than 10× (measured: ratios printed). Removing the estimate (a NaN) or halving it fails here (measured 1.1–1.3×).
TEST(BorderedHyperbolicLengths, DoubleCoverOfAFourLoopDomainHasTwiceTheSmoothLengthsWithinTheUncertainty) {
  const Domain d = fourLoopDomain();
  const Reference ref = referenceLengths(d);
  const DomainMesh m = meshDomain(d, 1.0);
  const CoverMesh cover = planarCover(m, d, {1, 1, 1}, 2, 0.15, 7);
  const Computed c = moduleOf(cover.V, cover.F, lengthsRequest());
  ASSERT_EQ(c.report.topology.genus, 1);
  ASSERT_EQ(c.report.topology.loops.size(), 4u);
  const SurfaceMesh base(m.s.F, static_cast<int>(m.s.V.rows()));
  const std::vector<int> degree = coveringDegrees(*c.conn, cover, base);
  const auto& lengths = lengthsOf(c.report);
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    const int li = c.conn->boundaryLoopOf(c.report.topology.loops[k].vertices.front());
    const int curve = cover.curveOf[c.conn->boundaryLoops()[li].front()] + 1;
    const double exact = degree[li] * ref.value[curve], refError = degree[li] * ref.uncertainty[curve];
    const double error = std::fabs(lengths[k].length - exact);
    std::printf("loop %zu degree %d length %.9f exact %.9f error %.3g uncertainty %.3g ratio %.2f (ref error %.2g)\n",
                k, degree[li], lengths[k].length, exact, error, lengths[k].uncertainty,
                lengths[k].uncertainty / error, refError);
    EXPECT_EQ(degree[li], 2);
    EXPECT_LT(refError, 0.1 * error) << "the reference is not accurate enough to judge loop " << k;
    EXPECT_LE(error, lengths[k].uncertainty + refError) << "loop " << k;
    EXPECT_LE(lengths[k].uncertainty, 10 * error) << "loop " << k;
  }
}

// A genus-0 domain through the double (`--method double --hyperbolic-lengths`) reports the circle-domain path's
// hyperbolic lengths and uncertainties: the same solves on the same meshes (measured: bit for bit).
TEST(BorderedHyperbolicLengths, GenusZeroDomainGivesTheCircleDomainsNumbersThroughTheDouble) {
  const DomainMesh m = meshDomain(fourLoopDomain(), 1.0);
  ModuleRequest viaDouble = lengthsRequest();
  viaDouble.method = ModuleMethod::Double;
  const Computed a = moduleOf(m.s.V, m.s.F, {}), b = moduleOf(m.s.V, m.s.F, viaDouble);
  const CircleDomainResult* circles = a.report.circleDomain();
  ASSERT_NE(circles, nullptr);
  const auto& lengths = lengthsOf(b.report);
  ASSERT_EQ(lengths.size(), circles->circles.size());
  for (const CircleDomainCircle& circle : circles->circles) {
    const auto it = std::find_if(lengths.begin(), lengths.end(),
                                 [&](const BorderedHyperbolicLength& l) { return l.minVertex == circle.minVertex; });
    ASSERT_NE(it, lengths.end());
    std::printf("loop %d: length %.3g, uncertainty %.3g relative\n", circle.minVertex,
                std::fabs(it->length / circle.hyperbolicLength - 1),
                std::fabs(it->uncertainty / circle.hyperbolicLengthUncertainty - 1));
    EXPECT_NEAR(it->length, circle.hyperbolicLength, 1e-14 * circle.hyperbolicLength);
    EXPECT_NEAR(it->uncertainty, circle.hyperbolicLengthUncertainty, 1e-12 * circle.hyperbolicLengthUncertainty);
    EXPECT_EQ(it->belowValidatedSize, circle.hyperbolicLengthBelowValidatedSize);
  }
}

// Conformal invariance on a genus-1 triple cover of a 3-loop domain (monodromy 1, 1, 1): an inversion of space in a
// sphere centred off the plane is a vertex scaling of the discrete metric, so the lengths agree to rounding; a
// random renumbering of vertices and faces likewise (loops matched through the permutation). The uncertainties of
// the inversion come from another fine mesh (the subdivision of a sphere patch): they agree within 2 %.
TEST(BorderedHyperbolicLengths, InversionAndRenumberingKeepTheLengths) {
  const Domain d = threeLoopDomain();
  const DomainMesh m = meshDomain(d, 1.0);
  const CoverMesh cover = planarCover(m, d, {1, 1}, 3, 0.15, 3);  // genus 1, three loops covering 3:1
  const Computed plain = moduleOf(cover.V, cover.F, lengthsRequest());
  ASSERT_EQ(plain.report.topology.genus, 1);
  const auto& L = lengthsOf(plain.report);

  const Computed inv = moduleOf(invert(cover.V, Eigen::RowVector3d(0.3, -0.2, 0.7), 0.9), cover.F, lengthsRequest());
  const auto& Li = lengthsOf(inv.report);
  for (const BorderedHyperbolicLength& l : L) {
    const auto it = std::find_if(Li.begin(), Li.end(), [&](const auto& x) { return x.minVertex == l.minVertex; });
    ASSERT_NE(it, Li.end());
    std::printf("inverted: length %.3g relative, uncertainty ratio %.3f\n", std::fabs(it->length / l.length - 1),
                it->uncertainty / l.uncertainty);
    EXPECT_NEAR(it->length, l.length, 5e-11 * l.length);            // measured 4e-12–5e-12
    EXPECT_NEAR(it->uncertainty, l.uncertainty, 0.02 * l.uncertainty);  // measured 0.0–0.4 %
  }

  const int nV = static_cast<int>(cover.V.rows());
  std::vector<int> perm(nV);
  std::iota(perm.begin(), perm.end(), 0);
  std::mt19937 rng(5);
  std::shuffle(perm.begin(), perm.end(), rng);
  Eigen::MatrixX3d V2(nV, 3);
  for (int v = 0; v < nV; ++v) V2.row(perm[v]) = cover.V.row(v);
  std::vector<int> faceOrder(cover.F.rows());
  std::iota(faceOrder.begin(), faceOrder.end(), 0);
  std::shuffle(faceOrder.begin(), faceOrder.end(), rng);
  Eigen::MatrixX3i F2(cover.F.rows(), 3);
  for (int f = 0; f < cover.F.rows(); ++f)
    for (int i = 0; i < 3; ++i) F2(faceOrder[f], i) = perm[cover.F(f, (i + f) % 3)];
  const Computed renumbered = moduleOf(V2, F2, lengthsRequest());
  const auto& Lr = lengthsOf(renumbered.report);
  for (const BoundaryLoop& loop : plain.report.topology.loops) {
    int minVertex = nV;
    for (int v : loop.vertices) minVertex = std::min(minVertex, perm[plain.mesh.inputVertex[v]]);
    const auto& l = *std::find_if(L.begin(), L.end(), [&](const auto& x) { return x.minVertex == loop.minVertex; });
    const auto it = std::find_if(Lr.begin(), Lr.end(), [&](const auto& x) { return x.minVertex == minVertex; });
    ASSERT_NE(it, Lr.end());
    std::printf("renumbered: length %.3g, uncertainty %.3g relative\n", std::fabs(it->length / l.length - 1),
                std::fabs(it->uncertainty / l.uncertainty - 1));
    EXPECT_NEAR(it->length, l.length, 2e-14 * l.length);             // measured 4e-16–2e-15
    EXPECT_NEAR(it->uncertainty, l.uncertainty, 1e-11 * l.uncertainty);  // measured 7e-13–2e-12
  }
}

// Where there is no geodesic-boundary metric, or no embedding for the estimate, the request is refused.
TEST(BorderedHyperbolicLengths, RefusedWhereTheyDoNotApply) {
  const DomainMesh m = meshDomain(fourLoopDomain(), 1.0);
  EXPECT_THROW(moduleOf(m.s.V, m.s.F, lengthsRequest()), InvalidRequestError);  // a circle domain: circles have them
  const GeneratedSurface annulus = circleDomainMesh({{0.1, 0.0}}, {0.3}, 0.15);
  ModuleRequest viaDouble = lengthsRequest();
  viaDouble.method = ModuleMethod::Double;
  EXPECT_THROW(moduleOf(annulus.V, annulus.F, viaDouble), InvalidRequestError);  // χ = 0
}

// The CLI: `module --hyperbolic-lengths --json` writes the library's lengths per loop in the order of `loops`, with
// the estimate's description; without the flag both fields are null; where it does not apply, exit 4 naming it.
TEST(BorderedHyperbolicLengths, ModuleJsonReportsThemAndRefusesThemWithTheFlagsName) {
  const Domain d = threeLoopDomain();
  const DomainMesh m = meshDomain(d, 1.0);
  const CoverMesh cover = planarCover(m, d, {1, 1}, 3, 0.15, 3);  // genus 1, three loops covering 3:1
  const std::string dir = test::scratchDir("bordered_hyperbolic_lengths"), path = dir + "/cover.obj";
  writeObj(path, cover.V, cover.F);
  const test::CliResult r = test::runCli({"module", path, "--hyperbolic-lengths", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  const Computed c = moduleOf(cover.V, cover.F, lengthsRequest());
  const auto& L = lengthsOf(c.report);
  ASSERT_EQ(j["hyperbolic_lengths"].size(), L.size());
  for (std::size_t k = 0; k < L.size(); ++k) {
    const nlohmann::json& l = j["hyperbolic_lengths"][k];
    EXPECT_EQ(l["loop"], k);
    EXPECT_EQ(l["min_vertex"], j["loops"][k]["min_vertex"]);
    EXPECT_EQ(l["min_vertex"], L[k].minVertex);
    EXPECT_NEAR(l["length"].get<double>(), L[k].length, 1e-9 * L[k].length);
    EXPECT_NEAR(l["uncertainty"].get<double>(), L[k].uncertainty, 1e-6 * L[k].uncertainty);
  }
  EXPECT_EQ(j["hyperbolic_lengths_estimate"]["method"], "richardson_interpolatory_subdivision");
  EXPECT_NEAR(j["hyperbolic_lengths_estimate"]["area"].get<double>(), 6 * M_PI, 1e-8);  // −2πχ, χ = −3

  const nlohmann::json without = nlohmann::json::parse(test::runCli({"module", path, "--json"}).out);
  EXPECT_TRUE(without["hyperbolic_lengths"].is_null());
  const std::string domain = dir + "/domain.obj";
  writeObj(domain, m.s.V, m.s.F);
  const test::CliResult refused = test::runCli({"module", domain, "--hyperbolic-lengths"});
  EXPECT_EQ(refused.exitCode, 4);
  EXPECT_NE(refused.err.find("--hyperbolic-lengths"), std::string::npos) << refused.err;
}
