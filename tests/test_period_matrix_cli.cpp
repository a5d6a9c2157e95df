// Period matrices through computeModule and the CLI: the annulus's Schottky double against the annulus module
// (two routes, the same P1 bracket), bordered genus 1 via the double, --lengths-from uv (flat tori exact, Silhol's
// surfaces exact), the JSON fields, and the one-line errors.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/invariants/module.h"
#include "conformod/invariants/siegel_reduction.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/shape/shape_descriptor.h"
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
    const auto s = test::makeSurface(circleDomainMesh({Eigen::Vector2d(0.2, 0.1)}, {radius}, 0.06));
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
  }
}

TEST(SchottkyDouble, BorderedTorusDoublesToGenusTwoAndDisksAreRefused) {
  GeneratedSurface t = torusOfRevolutionMesh(2, 1, 24, 12);
  // Cut a hole: drop the faces around vertex 0.
  std::vector<int> keep;
  for (Eigen::Index f = 0; f < t.F.rows(); ++f)
    if ((t.F.row(f).array() != 0).all()) keep.push_back(static_cast<int>(f));
  Eigen::MatrixX3i F(static_cast<Eigen::Index>(keep.size()), 3);
  for (std::size_t i = 0; i < keep.size(); ++i) F.row(static_cast<Eigen::Index>(i)) = t.F.row(keep[i]);
  Eigen::MatrixX3d V = t.V.bottomRows(t.V.rows() - 1);
  F.array() -= 1;
  const auto s = test::makeSurface(V, F);
  const ModuleReport r = computeModule(s.mesh, *s.conn);
  ASSERT_EQ(r.kind(), ModuleKind::PeriodMatrix);
  EXPECT_EQ(r.periodMatrix()->genus, 2);
  EXPECT_EQ(r.periodMatrix()->classKey, "genus1/1");
  for (const SpectrumValue& v : r.periodMatrix()->spectrum) EXPECT_TRUE(v.bounds.contains(v.energy));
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
