// Period matrices through computeModule and the CLI: the annulus's Schottky double against the annulus module
// (two routes, the same P1 bracket), bordered genus 1 via the double, --lengths-from uv (flat tori exact, Silhol's
// surfaces exact), the JSON fields, and the one-line errors.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/invariants/module.h"
#include "conformod/invariants/siegel_reduction.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/solve/harmonic.h"
#include "support/surfaces.h"
#include "support/test_support.h"

using namespace conformod;
using nlohmann::json;

namespace {

TEST(SchottkyDouble, AnnulusDoubleIsTheTorusOfItsModuleWithTheSameP1Bracket) {
  // The annulus {r < |z| < 1} doubles to the torus with τ = i·max(π/L, L/π), L = ln(1/r). The discrete harmonic
  // forms of the double are reflection-symmetric, so they restrict to the annulus's P1 problems: the double's
  // Im τ bracket is the annulus's P1 bracket mapped by r ↦ π/ln(1/r), up to rounding.
  // Eccentric round holes (P1 brackets of relative width 3e-2 and 3e-3).
  for (const double radius : {0.07, 0.3}) {
    const auto s = test::makeSurface(circlePolygonDomainMesh({Eigen::Vector2d(0.2, 0.1)}, {radius}, 0.06));
    ModuleRequest annulusRequest;
    annulusRequest.order = 1;
    const ModuleReport annulus = computeModule(s.mesh, *s.conn, annulusRequest);
    ModuleRequest doubleRequest;
    doubleRequest.method = ModuleMethod::Double;
    const ModuleReport doubled = computeModule(s.mesh, *s.conn, doubleRequest);
    ASSERT_EQ(annulus.kind(), ModuleKind::Annulus);
    ASSERT_EQ(doubled.kind(), ModuleKind::PeriodMatrix);
    const PeriodMatrixModule& p = *doubled.periodMatrix();
    EXPECT_TRUE(p.schottkyDouble);
    ASSERT_EQ(p.genus, 1);
    EXPECT_EQ(p.classKey, "genus0/2");
    auto imTau = [](double r) {
      const double L = std::log(1 / r);
      return std::max(std::numbers::pi / L, L / std::numbers::pi);
    };
    const double a = imTau(annulus.bounds->lo), b = imTau(annulus.bounds->hi);
    const double lo = std::min(a, b), hi = std::max(a, b);
    EXPECT_EQ(p.splitEdges, 0);  // otherwise the double's P1 space is larger than the annulus's
    EXPECT_NEAR(p.reducedIm.lo(0, 0), lo, 3e-10 * hi) << radius;  // measured 1e-10 (the enclosures' padding)
    EXPECT_NEAR(p.reducedIm.hi(0, 0), hi, 3e-10 * hi) << radius;
    EXPECT_NEAR(p.reduced(0, 0).real(), 0.0, 1e-9);
    EXPECT_NEAR(p.reduced(0, 0).imag(), imTau(annulus.module), 0.5 * (hi - lo)) << radius;
    // The reflection-adapted basis: a = a boundary loop (fixed), b = a bridge (reversed), so τ = i·L/π, not the
    // reduced i·max(π/L, L/π) (here π/L): the adapted basis tells the annulus of modulus L from that of π²/L.
    ASSERT_TRUE(p.adapted);
    const ReflectionAdaptedPeriods& adapted = *p.adapted;
    EXPECT_EQ(adapted.basis.reflection, (Eigen::Matrix2i() << 1, 0, 0, -1).finished());
    EXPECT_EQ(adapted.basis.boundaryCycles, 1);
    auto adaptedIm = [](double r) { return std::log(1 / r) / std::numbers::pi; };
    const double aLo = adaptedIm(annulus.bounds->hi), aHi = adaptedIm(annulus.bounds->lo);
    EXPECT_GT(std::abs(adaptedIm(annulus.module) - imTau(annulus.module)), 0.1);
    EXPECT_NEAR(adapted.im.lo(0, 0), aLo, 3e-10 * aHi) << radius;
    EXPECT_NEAR(adapted.im.hi(0, 0), aHi, 3e-10 * aHi) << radius;
    EXPECT_NEAR(adapted.omega(0, 0).imag(), adaptedIm(annulus.module), 0.5 * (aHi - aLo)) << radius;
    EXPECT_LT(std::abs(adapted.omega(0, 0).real()), 1e-12);
    EXPECT_TRUE(adapted.re.contains(Eigen::Matrix<double, 1, 1>::Zero()));
  }
}

/// Riemann's period matrix of a planar domain: P_kl = ∫ ∇ω_k·∇ω_l for the P1 harmonic measures ω_k of the boundary
/// loops k = 0..n−2 in topology order (1 on loop k, 0 on the other loops).
Eigen::MatrixXd harmonicMeasureGram(const test::Surface& s) {
  const SurfaceMesh& conn = *s.conn;
  std::vector<std::vector<int>> loops;
  for (const BoundaryLoop& loop : analyzeTopology(s.mesh, conn).loops) loops.push_back(loop.vertices);
  const Eigen::Index n = static_cast<Eigen::Index>(loops.size()) - 1;
  const Eigen::SparseMatrix<double> L = cotanLaplacian(conn, edgeLengths(conn, s.mesh.V));
  HarmonicSolver solver(L);
  std::vector<char> fixed(conn.nVertices(), 0);
  Eigen::MatrixXd values = Eigen::MatrixXd::Zero(conn.nVertices(), n);
  for (std::size_t k = 0; k < loops.size(); ++k)
    for (int v : loops[k]) {
      fixed[v] = 1;
      if (static_cast<Eigen::Index>(k) < n) values(v, static_cast<Eigen::Index>(k)) = 1;
    }
  const Eigen::MatrixXd u = solver.solve(fixed, values, Eigen::MatrixXd());
  return u.transpose() * L * u;
}

PeriodMatrixModule doubleOf(const test::Surface& s) {
  ModuleRequest request;
  request.method = ModuleMethod::Double;
  const ModuleReport r = computeModule(s.mesh, *s.conn, request);
  EXPECT_EQ(r.kind(), ModuleKind::PeriodMatrix);
  return *r.periodMatrix();
}

TEST(SchottkyDouble, PlanarThreeLoopDomainIsPurelyImaginaryInTheAdaptedBasisAndMatchesItsHarmonicMeasures) {
  // The double of a planar domain with loops c_0..c_{n−1}: in the adapted basis a_k = c_k (k < n − 1) the
  // differentials are 2∂ω_k reflected (Schwarz), whose a-periods are i·P and b-periods 2δ, so Ω = 2i·P⁻¹, purely
  // imaginary (docs/period-matrices.md). With P1 on both routes the double's primal reading of its Gram matrix is
  // 2·P_h⁻¹ of the planar P1 Dirichlet problems, up to rounding: a check of every entry of the adapted basis.
  const auto s = test::makeSurface(
      circlePolygonDomainMesh({Eigen::Vector2d(-0.4, 0.1), Eigen::Vector2d(0.35, -0.2)}, {0.2, 0.25}, 0.07));
  const PeriodMatrixModule p = doubleOf(s);
  ASSERT_EQ(p.genus, 2);
  ASSERT_TRUE(p.adapted);
  const ReflectionAdaptedPeriods& a = *p.adapted;
  EXPECT_EQ(a.basis.realPart2, Eigen::Matrix2i::Zero());
  EXPECT_EQ(a.basis.boundaryCycles, 2);
  EXPECT_LT(a.omega.real().cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(a.re.contains(Eigen::Matrix2d::Zero()));
  EXPECT_TRUE(a.im.contains(a.omega.imag()));
  const Eigen::MatrixXd N = periodChange(a.transform).cast<double>();
  const Eigen::MatrixXd Yp = (N.transpose() * p.gram * N).bottomRightCorner(2, 2).inverse();
  const Eigen::MatrixXd expected = 2 * harmonicMeasureGram(s).inverse();
  EXPECT_LT((Yp - expected).cwiseAbs().maxCoeff(), 1e-9 * expected.norm()) << Yp << "\n" << expected;
  EXPECT_GT(expected(0, 1), 0.0);  // harmonic measures' fluxes into the other loop are negative: P⁻¹ > 0
  // The adapted Ω is the same on a renumbered mesh, up to GL(2, Z) congruence (the loops may come in another
  // order): the values of Im Ω on Z² agree.
  const test::Reindexed renumbered = test::reindex(s.mesh.V, s.mesh.F);
  // The mirror image (x ↦ −x, faces reversed to keep them consistent) has −conj(Ω): the same T.
  Eigen::MatrixX3d mirrored = s.mesh.V;
  mirrored.col(0) *= -1;
  Eigen::MatrixX3i reversed = s.mesh.F;
  reversed.col(1).swap(reversed.col(2));
  const auto va = smallestLatticeValues(a.omega.imag(), 6);
  for (const test::Surface& other : {test::makeSurface(renumbered.V, renumbered.F), test::makeSurface(mirrored, reversed)}) {
    const PeriodMatrixModule q = doubleOf(other);
    ASSERT_TRUE(q.adapted);
    EXPECT_LT(q.adapted->omega.real().cwiseAbs().maxCoeff(), 1e-12);
    const auto vb = smallestLatticeValues(q.adapted->omega.imag(), 6);
    for (std::size_t k = 0; k < va.size(); ++k) EXPECT_NEAR(va[k].value, vb[k].value, 1e-10 * va[k].value) << k;
  }
}

TEST(SchottkyDouble, TorusWithTwoHolesHasTheStandardReflectionWithItsFirstLoopAsACycle) {
  // Genus 1, 2 loops: the double has genus 3, a_1 = loop 1 (H = 0 on it: its dual is an anti-invariant bridge) and
  // one hyperbolic block of H on the handle cycles (rank 2g = 2 mod 2).
  const auto s = test::holedTorus({0, 150});
  const ModuleReport r = computeModule(s.mesh, *s.conn);
  ASSERT_EQ(r.kind(), ModuleKind::PeriodMatrix);
  EXPECT_EQ(r.periodMatrix()->classKey, "genus1/2");
  ASSERT_EQ(r.periodMatrix()->genus, 3);
  ASSERT_TRUE(r.periodMatrix()->adapted);
  const ReflectionAdaptedPeriods& a = *r.periodMatrix()->adapted;
  EXPECT_EQ(a.basis.boundaryCycles, 1);
  EXPECT_EQ(a.basis.realPart2, (Eigen::Matrix3i() << 0, 0, 0, 0, 0, 1, 0, 1, 0).finished());
  const Eigen::Matrix3d half = a.basis.realPart2.cast<double>() / 2;
  EXPECT_LT((a.omega.real() - half).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_TRUE(a.re.contains(half));
  EXPECT_TRUE(a.im.contains(a.omega.imag()));
}

TEST(SchottkyDouble, BorderedTorusDoublesToGenusTwoAndDisksAreRefused) {
  const auto s = test::holedTorus({0});
  const ModuleReport r = computeModule(s.mesh, *s.conn);
  ASSERT_EQ(r.kind(), ModuleKind::PeriodMatrix);
  EXPECT_EQ(r.periodMatrix()->genus, 2);
  EXPECT_EQ(r.periodMatrix()->classKey, "genus1/1");
  for (const SpectrumValue& v : r.periodMatrix()->spectrum) EXPECT_TRUE(v.bounds.contains(v.energy));
  // A dividing real curve with one real oval: in the adapted basis Re Ω = H/2 with H mod 2 alternating of rank 2g
  // (Vinnikov), here H = [[0, 1], [1, 0]]; the enclosure holds it.
  ASSERT_TRUE(r.periodMatrix()->adapted);
  const ReflectionAdaptedPeriods& a = *r.periodMatrix()->adapted;
  EXPECT_EQ(a.basis.boundaryCycles, 0);
  EXPECT_EQ(a.basis.realPart2, (Eigen::Matrix2i() << 0, 1, 1, 0).finished());
  const Eigen::Matrix2d half = a.basis.realPart2.cast<double>() / 2;
  EXPECT_LT((a.omega.real() - half).cwiseAbs().maxCoeff(), 1e-10);
  EXPECT_TRUE(a.re.contains(half));
  EXPECT_TRUE(a.im.contains(a.omega.imag()));
  EXPECT_GT(a.omega.imag().determinant(), 0.0);
  EXPECT_EQ(describe(r).classKey(), "genus1/1");  // by the energy spectrum: test_spectrum_distance.cpp
  const auto disk = test::makeSurface(rectangleMesh(1, 1, 6, 6));
  ModuleRequest request;
  request.method = ModuleMethod::Double;
  EXPECT_THROW(computeModule(disk.mesh, *disk.conn, request), TopologyError);
}

json moduleJson(const std::vector<std::string>& args) {
  const test::CliResult r = test::runCli(args);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return json::parse(r.out);
}

TEST(PeriodMatrixCli, LengthsFromUvGiveFlatToriAndSilholSurfacesExactly) {
  const std::string dir = test::scratchDir("period_matrix_cli");
  const std::string torus = dir + "/flat.obj", l3 = dir + "/s6.obj";
  ASSERT_EQ(test::runCli({"generate", "flat-torus", torus, "--tau", "-0.2,0.9", "-n", "9"}).exitCode, 0);
  const json t = moduleJson({"module", torus, "--lengths-from", "uv", "--json"});
  const std::complex<double> expected = reduceModulus({-0.2, 0.9}, true);
  EXPECT_EQ(t["method"], "torus");
  EXPECT_NEAR(t["tau"]["re"].get<double>(), expected.real(), 1e-12);
  EXPECT_NEAR(t["tau"]["im"].get<double>(), expected.imag(), 1e-12);
  // Without the uv metric the placeholder positions give some other torus.
  const json placeholder = moduleJson({"module", torus, "--json"});
  EXPECT_GT(std::abs(placeholder["tau"]["im"].get<double>() - expected.imag()), 1e-3);

  ASSERT_EQ(test::runCli({"generate", "square-tiled", l3, "--surface", "S6", "-n", "4"}).exitCode, 0);
  const json s = moduleJson({"module", l3, "--lengths-from", "uv", "--json"});
  EXPECT_EQ(s["method"], "period_matrix");
  EXPECT_EQ(s["class_key"], "genus2/0");
  EXPECT_TRUE(s["double"].is_null());
  EXPECT_TRUE(s["period_matrix"]["reflection_adapted"].is_null());  // a closed surface has no reflection given
  EXPECT_EQ(s["period_matrix"]["genus"], 2);
  const std::vector<LatticeValue> exact = smallestLatticeValues(energyForm(exactSilholPeriodMatrix("S6")), 8);
  ASSERT_EQ(s["energy_spectrum"].size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    const json& e = s["energy_spectrum"][k];
    EXPECT_NEAR(e["energy"].get<double>(), exact[k].value, 1e-12 * exact[k].value) << k;
    EXPECT_LE(e["bounds"][0].get<double>(), exact[k].value);
    EXPECT_GE(e["bounds"][1].get<double>(), exact[k].value);
    EXPECT_EQ(e["periods"].size(), 4u);
  }
  EXPECT_EQ(s["module"], s["energy_spectrum"][0]["energy"]);
  for (const char* part : {"re", "im"}) {
    EXPECT_EQ(s["period_matrix"][part].size(), 2u);
    EXPECT_EQ(s["period_matrix"]["reduced"][part].size(), 2u);
    EXPECT_EQ(s["period_matrix"]["box"][part]["lo"].size(), 2u);
  }
  EXPECT_EQ(s["period_matrix"]["transform"].size(), 4u);
  EXPECT_EQ(s["period_matrix"]["gram"]["upper"].size(), 4u);
  EXPECT_EQ(s["period_matrix"]["homology_basis"]["loops"].size(), 4u);
}

TEST(PeriodMatrixCli, AGivenUvMetricHasNoSamplingUncertaintyAndItsBracketsHoldTheExactSpectrum) {
  // --lengths-from uv: the cone metric is the surface, so the smooth interval is the PL bracket itself, and that
  // bracket must hold Silhol's exact spectrum (the subdivision pair would fail here: the uv lengths are per edge).
  const std::string dir = test::scratchDir("period_matrix_uv_sampling");
  const std::string s6 = dir + "/s6.obj";
  ASSERT_EQ(test::runCli({"generate", "square-tiled", s6, "--surface", "S6", "-n", "4"}).exitCode, 0);
  const json j = moduleJson({"module", s6, "--lengths-from", "uv", "--sampling-uncertainty", "--json"});
  ASSERT_TRUE(j["sampling_uncertainty"].is_object()) << j.dump();
  EXPECT_EQ(j["sampling_uncertainty"]["source"], "given_metric");
  const std::vector<LatticeValue> exact = smallestLatticeValues(energyForm(exactSilholPeriodMatrix("S6")), 8);
  ASSERT_EQ(j["sampling_uncertainty"]["per_invariant"].size(), 8u);
  for (std::size_t k = 0; k < 8; ++k) {
    EXPECT_EQ(j["sampling_uncertainty"]["per_invariant"][k].get<double>(), 0.0) << k;
    const json& e = j["energy_spectrum"][k];
    EXPECT_LE(e["bounds"][0].get<double>(), exact[k].value) << k;
    EXPECT_GE(e["bounds"][1].get<double>(), exact[k].value) << k;
  }
}

TEST(PeriodMatrixCli, RefineToBringsEveryEnergyBracketBelowTheToleranceAroundTheExactSpectrum) {
  // Silhol's S6 on a coarse grid: midpoint subdivision of the flat metric until every bracket of the spectrum has
  // relative width ≤ 0.02; the brackets hold the exact values at the end. P2 needs fewer rounds.
  const std::string dir = test::scratchDir("period_matrix_refine");
  const std::string s6 = dir + "/s6.obj";
  ASSERT_EQ(test::runCli({"generate", "square-tiled", s6, "--surface", "S6", "-n", "2"}).exitCode, 0);
  const std::vector<LatticeValue> exact = smallestLatticeValues(energyForm(exactSilholPeriodMatrix("S6")), 8);
  int p1Rounds = 0;
  for (const char* order : {"1", "2"}) {
    const json j = moduleJson({"module", s6, "--lengths-from", "uv", "--refine-to", "0.02", "--order", order, "--json"});
    EXPECT_EQ(j["period_matrix"]["order"], std::stoi(order));
    EXPECT_FALSE(j["period_matrix"]["refinement_limited"].get<bool>());
    const int rounds = j["period_matrix"]["refinement_rounds"].get<int>();
    EXPECT_GE(rounds, 1) << order;
    if (order[0] == '1') p1Rounds = rounds;
    else EXPECT_LT(rounds, p1Rounds);
    for (std::size_t k = 0; k < 8; ++k) {
      const json& e = j["energy_spectrum"][k];
      const double lo = e["bounds"][0].get<double>(), hi = e["bounds"][1].get<double>();
      EXPECT_LE(hi - lo, 0.02 * e["energy"].get<double>()) << order << " " << k;
      EXPECT_LE(lo, exact[k].value) << order << " " << k;
      EXPECT_GE(hi, exact[k].value) << order << " " << k;
    }
    EXPECT_TRUE(j["period_matrix"]["homology_basis"]["loops"].empty());  // the refined mesh's vertices
  }
  // A vertex limit stops it with a warning naming the width reached.
  const json limited = moduleJson({"module", s6, "--lengths-from", "uv", "--refine-to", "1e-6", "--max-vertices",
                                   "400", "--json"});
  EXPECT_TRUE(limited["period_matrix"]["refinement_limited"].get<bool>());
  bool warned = false;
  for (const auto& w : limited["warnings"]) warned = warned || w.get<std::string>().find("vertex limit") != std::string::npos;
  EXPECT_TRUE(warned) << limited["warnings"];
}

TEST(PeriodMatrixCli, DoubleReportsItsReflectionAdaptedPeriodMatrix) {
  const std::string dir = test::scratchDir("period_matrix_adapted");
  const std::string domain = dir + "/three_loops.obj";
  ASSERT_EQ(test::runCli({"generate", "circle-domain", domain, "--holes", "-0.4,0.1,0.2,0.35,-0.2,0.25", "--max-edge",
                          "0.1"}).exitCode, 0);
  const json j = moduleJson({"module", domain, "--method", "double", "--json"});
  const json& a = j["period_matrix"]["reflection_adapted"];
  ASSERT_TRUE(a.is_object()) << j["period_matrix"];
  EXPECT_EQ(a["boundary_cycles"], 2);
  EXPECT_EQ(a["twice_re"], json::parse("[[0, 0], [0, 0]]"));
  EXPECT_EQ(a["reflection"], json::parse("[[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, -1, 0], [0, 0, 0, -1]]"));
  for (int i = 0; i < 2; ++i)
    for (int k = 0; k < 2; ++k) {
      EXPECT_LT(std::abs(a["re"][i][k].get<double>()), 1e-12);
      EXPECT_LE(a["box"]["im"]["lo"][i][k].get<double>(), a["im"][i][k].get<double>());
      EXPECT_GE(a["box"]["im"]["hi"][i][k].get<double>(), a["im"][i][k].get<double>());
    }
  EXPECT_EQ(a["transform"].size(), 4u);
  EXPECT_EQ(j["period_matrix"]["order"], 1);
  EXPECT_EQ(j["period_matrix"]["refinement_rounds"], 0);
}

TEST(PeriodMatrixCli, PretzelJsonAndOneLineErrors) {
  const std::string dir = test::scratchDir("period_matrix_cli_errors");
  const std::string p3 = dir + "/p3.obj";
  ASSERT_EQ(test::runCli({"generate", "pretzel", p3, "--genus", "3", "--max-edge", "0.2"}).exitCode, 0);
  const json j = moduleJson({"module", p3, "--json"});
  EXPECT_EQ(j["class_key"], "genus3/0");
  EXPECT_EQ(j["period_matrix"]["reduced"]["im"].size(), 3u);
  auto expectError = [](const std::vector<std::string>& args, int code, const std::string& needle) {
    const test::CliResult r = test::runCli(args);
    EXPECT_EQ(r.exitCode, code) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_LE(r.err.size(), 200u + std::string("conformod: error: \n").size()) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  };
  expectError({"module", p3, "--method", "double"}, 4, "closed");
  expectError({"module", p3, "--png", dir + "/x.png"}, 4, "planar image");
  expectError({"module", p3, "--lengths-from", "uv"}, 3, "p3.obj");  // no texture coordinates
  // Texture coordinates that do not define a metric: one corner moved.
  const std::string bad = dir + "/bad.obj";
  ASSERT_EQ(test::runCli({"generate", "flat-torus", bad, "--tau", "0,1", "-n", "4"}).exitCode, 0);
  std::ifstream in(bad);
  std::stringstream text;
  text << in.rdbuf();
  std::string s = text.str();
  const std::size_t vt = s.find("\nvt ");
  s.replace(vt, s.find('\n', vt + 1) - vt, "\nvt 0.01 0");
  std::ofstream(bad) << s;
  expectError({"module", bad, "--lengths-from", "uv"}, 3, "on one side and");
  expectError({"module", bad, "--lengths-from", "dual"}, 2, "--lengths-from");
}

}  // namespace
