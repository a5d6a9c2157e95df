// Torus modulus τ (torus.h): tori of revolution against the smooth value at the measured order, rigorous
// enclosures that nest under midpoint subdivision, conformal and combinatorial invariance, intrinsic flat tori
// (exact), the reduction to the fundamental domain, the moduli-space distance, routing and the CLI.

#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "conformod/errors.h"
#include "conformod/geometry/intrinsic_geometry.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/invariants/cut_forms.h"
#include "conformod/invariants/module.h"
#include "conformod/invariants/torus.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_distance.h"
#include "support/surfaces.h"
#include "support/test_support.h"

using namespace conformod;
using conformod::test::makeSurface;
using Complex = std::complex<double>;

namespace {

const bool kSanitized = std::getenv("CONFORMOD_SANITIZED") != nullptr;

TorusResult torusModule(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F, const TorusOptions& opt = {}) {
  const auto s = makeSurface(V, F);
  return computeTorusModule(s.mesh, *s.conn, opt);
}
TorusResult torusModule(const GeneratedSurface& g, const TorusOptions& opt = {}) { return torusModule(g.V, g.F, opt); }

TorusResult flatModule(Complex tau0, int n, int m, const TorusOptions& opt = {}) {
  const IntrinsicSurface t = flatTorusMesh(tau0, n, m);
  const SurfaceMesh conn(t.F, t.nVertices);
  return computeTorusModule(conn, t.lengths, opt);
}

/// Inversion in the sphere |x − c| = ρ: a conformal map of space (a torus of revolution becomes a Dupin cyclide).
Eigen::MatrixX3d invert(const Eigen::MatrixX3d& V, const Eigen::RowVector3d& c, double rho) {
  Eigen::MatrixX3d W(V.rows(), 3);
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::RowVector3d d = V.row(i) - c;
    W.row(i) = c + rho * rho * d / d.squaredNorm();
  }
  return W;
}

bool inBox(const TorusResult& t, Complex z) { return t.re.contains(z.real()) && t.im.contains(z.imag()); }

}  // namespace

TEST(TorusOfRevolution, ConvergesAtSecondOrderToTheSmoothModulus) {
  // Measured: errors 1.4e-2, 3.5e-3, 8.7e-4 at n = 16, 32, 64 (order 2.00); Richardson (4τ64 − τ32)/3 within 1e-6.
  struct Case {
    double R, r, exactIm;
  };
  for (const Case& c : {Case{2, 1, 1.7320508075688772}, Case{std::sqrt(2.0), 1, 1.0}, Case{3, 1, 2.8284271247461903}}) {
    EXPECT_NEAR(exactTorusOfRevolution(c.R, c.r).imag(), c.exactIm, 1e-15);
    double err[3];
    Complex tau[3];
    for (int k = 0; k < 3; ++k) {
      const int n = 16 << k;
      tau[k] = torusModule(torusOfRevolutionMesh(c.R, c.r, 2 * n, n)).tau;
      EXPECT_NEAR(tau[k].real(), 0.0, 1e-12);
      err[k] = std::abs(tau[k] - Complex(0, c.exactIm));
    }
    for (int k = 0; k < 2; ++k) {
      const double order = std::log2(err[k] / err[k + 1]);
      EXPECT_GT(order, 1.9) << "R=" << c.R << " level " << k;
      EXPECT_LT(order, 2.1) << "R=" << c.R << " level " << k;
    }
    EXPECT_LT(err[2], 1.2e-3);
    EXPECT_NEAR((4 * tau[2].imag() - tau[1].imag()) / 3, c.exactIm, 5e-6) << "R=" << c.R;
  }
}

TEST(TorusOfRevolution, EnclosureNestsUnderSubdivisionAndShrinksAtSecondOrder) {
  // Midpoint subdivision keeps the piecewise-linear surface, so each box must lie inside the previous one.
  // Measured width ratios 3.83, 3.88, 3.88 (order ~1.95).
  GeneratedSurface g = torusOfRevolutionMesh(2, 1, 24, 12);
  TorusResult prev = torusModule(g);
  const int levels = kSanitized ? 2 : 3;
  for (int k = 0; k < levels; ++k) {
    subdivideMidpoint(g.V, g.F);
    const TorusResult t = torusModule(g);
    EXPECT_TRUE(inBox(t, t.tau));
    EXPECT_GE(t.reOriented.lo, prev.reOriented.lo);
    EXPECT_LE(t.reOriented.hi, prev.reOriented.hi);
    EXPECT_GE(t.im.lo, prev.im.lo) << "level " << k;
    EXPECT_LE(t.im.hi, prev.im.hi) << "level " << k;
    const double ratio = prev.im.width() / t.im.width();
    EXPECT_GT(ratio, 3.6) << "level " << k;
    EXPECT_LT(ratio, 4.2) << "level " << k;
    prev = t;
  }
}

TEST(TorusOfRevolution, RefinementLoopMatchesExplicitSubdivision) {
  // --refine-to keeps the coarse homology basis; explicit subdivision finds a new one. The discrete problem is
  // the same (all closed cochains with the given periods), so τ agrees to rounding.
  GeneratedSurface g = torusOfRevolutionMesh(2, 1, 24, 12);
  TorusOptions opt;
  opt.refineTolerance = 2e-3;
  const TorusResult refined = torusModule(g, opt);
  EXPECT_EQ(refined.refinementRounds, 2);  // (3 with the box of four constraints, before the exact disk)
  EXPECT_LE(std::max(refined.re.width(), refined.im.width()) / refined.tau.imag(), 2e-3);
  for (int k = 0; k < 2; ++k) subdivideMidpoint(g.V, g.F);
  const TorusResult direct = torusModule(g);
  EXPECT_EQ(refined.vertices, g.V.rows());
  EXPECT_NEAR(std::abs(refined.tau - direct.tau), 0.0, 1e-10);

  opt.maxVertices = 3000;  // one round (1152 vertices) fits, the next (4608) does not
  const TorusResult limited = torusModule(torusOfRevolutionMesh(2, 1, 24, 12), opt);
  EXPECT_TRUE(limited.refinementLimited);
  EXPECT_EQ(limited.refinementRounds, 1);
}

TEST(TorusOfRevolution, InvariantUnderConformalMapsAndRemeshing) {
  const int n = 32;
  const GeneratedSurface g = torusOfRevolutionMesh(2, 1, 2 * n, n);
  const TorusResult base = torusModule(g);
  // Rigid motion + scale and renumbering: the same discrete problem up to rounding.
  const TorusResult moved = torusModule(test::rigidMotion(g.V, 1e3), g.F);
  EXPECT_NEAR(std::abs(moved.tau - base.tau), 0.0, 1e-9);
  const auto re = test::reindex(g.V, g.F);
  const TorusResult renumbered = torusModule(re.V, re.F);
  EXPECT_NEAR(std::abs(renumbered.tau - base.tau), 0.0, 1e-9);
  // Dupin cyclides (inversions in spheres missing the torus) and a twisted triangulation: other PL surfaces
  // of the same conformal class, so τ agrees at the discretisation accuracy and converges to the same value.
  // Measured at n = 32 (errors vs the smooth value): cyclides 3.5e-3, twisted 3.5e-3; at n = 64 0.87e-3.
  const Complex exact = exactTorusOfRevolution(2, 1);
  // Spheres missing the torus: centre above it (distance 2.32 from the surface, radius 2) and in the hole
  // (distance 1.01, radius 0.9).
  for (const auto& [centre, radius] : {std::pair{Eigen::RowVector3d(0.7, -0.4, 3.1), 2.0},
                                       std::pair{Eigen::RowVector3d(0, 0, 0.2), 0.9}}) {
    const TorusResult cyclide = torusModule(invert(g.V, centre, radius), g.F);
    EXPECT_NEAR(std::abs(cyclide.tau - exact), std::abs(base.tau - exact), 2e-4);
    EXPECT_LT(std::abs(cyclide.tau - exact), 4e-3);
  }
  const TorusResult twisted = torusModule(torusOfRevolutionMesh(2, 1, 2 * n, n, 5));
  EXPECT_LT(std::abs(twisted.tau - exact), 4e-3);
  EXPECT_GT(std::abs(twisted.tau.real()), 1e-6);  // the twist breaks the mirror symmetry of the mesh
  const TorusResult twistedFine = torusModule(torusOfRevolutionMesh(2, 1, 4 * n, 2 * n, 5));
  EXPECT_LT(std::abs(twistedFine.tau - exact), std::abs(twisted.tau - exact) / 3.5);
}

TEST(FlatTorus, IntrinsicParallelogramGivesTauExactlyAndItsEnclosureContainsIt) {
  // Exactly flat: the harmonic forms are the linear ones, so τ is exact on every mesh and the energies are the
  // smooth minima: the enclosure is the point τ₀ up to rounding.
  for (const Complex tau0 : {Complex(0.3, 1.2), std::polar(1.0, std::numbers::pi / 3), Complex(0.5, 0.9)}) {
    for (const auto [n, m] : {std::pair{7, 9}, std::pair{12, 5}}) {
      for (const double refine : {0.0, 1e-30}) {
        TorusOptions opt;
        opt.refineTolerance = refine;
        opt.maxVertices = 400;  // one round of refinement for the 1e-30 request (63 -> 252 vertices)
        const TorusResult t = flatModule(tau0, n, m, opt);
        EXPECT_NEAR(std::abs(t.tau - tau0), 0.0, 1e-10) << tau0 << " " << n << "x" << m;
        EXPECT_TRUE(inBox(t, tau0)) << tau0 << " " << n << "x" << m << " refined " << t.refinementRounds;
        EXPECT_LT(t.im.width(), 1e-8);
        EXPECT_EQ(t.refinementRounds, refine > 0 ? 1 : 0);
      }
    }
    // The same lattice in other bases: z ↦ z + 2 and z ↦ −1/z.
    for (const Complex other : {tau0 + 2.0, -1.0 / tau0}) {
      const TorusResult t = flatModule(other, 8, 8);
      EXPECT_NEAR(std::abs(t.tau - tau0), 0.0, 1e-10) << other;
    }
  }
}

TEST(FlatTorus, MapIsTheFlatMetricAndTilesTheLattice) {
  // For τ₀ already reduced, the flat coordinates are an isometry of the parallelogram: every edge of the cut-open
  // image has its intrinsic length; the image area is Im τ (a fundamental domain).
  const Complex tau0(0.3, 1.2);
  const IntrinsicSurface s = flatTorusMesh(tau0, 7, 9);
  const SurfaceMesh conn(s.F, s.nVertices);
  const TorusResult t = computeTorusModule(conn, s.lengths);
  EXPECT_GT(t.map.uv.rows(), s.nVertices);  // seam vertices duplicated
  double area = 0;
  for (int f = 0; f < conn.nFaces(); ++f) {
    for (int k = 0; k < 3; ++k) {
      const int h = 3 * f + k;
      const Eigen::Vector2d d = t.map.uv.row(t.map.F(f, (k + 1) % 3)) - t.map.uv.row(t.map.F(f, k));
      EXPECT_NEAR(d.norm(), s.lengths[conn.edge(h)], 1e-10);
    }
    const Eigen::Vector2d a = t.map.uv.row(t.map.F(f, 1)) - t.map.uv.row(t.map.F(f, 0)),
                          b = t.map.uv.row(t.map.F(f, 2)) - t.map.uv.row(t.map.F(f, 0));
    EXPECT_GT(a.x() * b.y() - a.y() * b.x(), 0);
    area += 0.5 * (a.x() * b.y() - a.y() * b.x());
  }
  EXPECT_NEAR(area, tau0.imag(), 1e-10);
}

TEST(TorusHomology, TreeCotreeLoopsAreABasis) {
  // The two loops are edge cycles of the input mesh that cross once (intersection number ±1): the period of
  // each one's jump form along the other.
  const GeneratedSurface g = torusOfRevolutionMesh(2, 1, 20, 10, 3);
  const auto s = makeSurface(g);
  const TorusResult t = computeTorusModule(s.mesh, *s.conn);
  auto period = [&](const std::vector<int>& cut, const std::vector<int>& along) {
    const Eigen::VectorXd eta = jumpForm(*s.conn, cutShifts(*s.conn, cut, true));
    double sum = 0;
    for (std::size_t i = 0; i < along.size(); ++i)
      sum += eta[halfedgeBetween(*s.conn, along[i], along[(i + 1) % along.size()])];
    return sum;
  };
  EXPECT_EQ(std::abs(period(t.loopA, t.loopB)), 1.0);
  EXPECT_EQ(std::abs(period(t.loopB, t.loopA)), 1.0);
  EXPECT_EQ(period(t.loopA, t.loopA), 0.0);
}

TEST(ModulusReduction, ImagesUnderSL2ZReduceToTheSameValue) {
  for (const Complex tau : {Complex(0.3, 1.2), Complex(-0.2, 0.7), Complex(0.05, 3.0), Complex(0.45, 0.95)}) {
    std::array<int, 4> m{};
    const Complex ref = reduceModulus(tau, false, &m);
    EXPECT_EQ(m[0] * m[3] - m[1] * m[2], 1);
    EXPECT_NEAR(std::abs((double(m[0]) * tau + double(m[1])) / (double(m[2]) * tau + double(m[3])) - ref), 0, 1e-12);
    EXPECT_GE(std::norm(ref), 1 - 1e-12);
    EXPECT_GE(ref.real(), -0.5);
    EXPECT_LT(ref.real(), 0.5);
    for (const Complex img : {tau + 1.0, tau - 3.0, -1.0 / tau, -1.0 / (tau + 1.0), (2.0 * tau + 1.0) / (tau + 1.0)})
      EXPECT_NEAR(std::abs(reduceModulus(img, false) - ref), 0, 1e-12) << tau << " " << img;
    // Mirror images are identified only with mirror = true.
    EXPECT_NEAR(std::abs(reduceModulus(-std::conj(tau), true) - reduceModulus(tau, true)), 0, 1e-12);
    EXPECT_GE(reduceModulus(tau, true).real(), 0);
  }
  // Boundary convention: Re τ = ½ maps to −½; on |τ| = 1 the point with Re τ ≤ 0 is kept.
  EXPECT_NEAR(reduceModulus(Complex(0.5, 1.1), false).real(), -0.5, 1e-15);
  EXPECT_LE(reduceModulus(std::polar(1.0, 1.2), false).real(), 0);
  EXPECT_THROW(reduceModulus(Complex(0.3, -1), false), InvalidRequestError);
}

TEST(ModulusReduction, HyperbolicDistanceOnTheModuliSpace) {
  // τ = iy: the distance is |log y1/y2|, like the log metric of the 1-D kinds.
  EXPECT_NEAR(moduliDistance(Complex(0, 1.5), Complex(0, 3)), std::log(2.0), 1e-12);
  EXPECT_NEAR(moduliDistance(Complex(0.3, 1.2), Complex(0.3, 1.2) + 1.0), 0, 1e-12);
  EXPECT_NEAR(moduliDistance(Complex(0.3, 1.2), -1.0 / Complex(0.3, 1.2)), 0, 1e-12);
  EXPECT_NEAR(moduliDistance(Complex(0.3, 1.2), Complex(-0.3, 1.2)), 0, 1e-12);
  EXPECT_GT(moduliDistance(Complex(0.3, 1.2), Complex(-0.3, 1.2), false), 0.2);
  // Across the side Re τ = ±½ of the domain the nearest image is a translate: 0.48 + 2i and −0.48 + 2i are
  // 0.04 apart horizontally.
  const double across = moduliDistance(Complex(0.48, 2), Complex(-0.48, 2), false);
  EXPECT_NEAR(across, std::acosh(1 + 0.04 * 0.04 / (2 * 4.0)), 1e-12);
}

TEST(TorusModule, RoutingDescriptorsAndComparison) {
  const GeneratedSurface g = torusOfRevolutionMesh(2, 1, 48, 24);
  const auto s = makeSurface(g);
  const ModuleReport report = computeModule(s.mesh, *s.conn);
  EXPECT_EQ(report.kind(), ModuleKind::Torus);
  EXPECT_EQ(toString(report.kind()), "torus");
  ASSERT_TRUE(report.torus());
  EXPECT_EQ(report.invariants.size(), 2u);
  EXPECT_EQ(report.module, report.torus()->tau.imag());
  const ShapeDescriptor d = describe(report);
  EXPECT_EQ(d.classKey(), "torus/0");
  EXPECT_EQ(moduleKindFromString("torus"), ModuleKind::Torus);

  // Same surface, moved: equivalent; another torus: rigorously not; a torus and an annulus: not comparable.
  const auto moved = makeSurface(test::rigidMotion(g.V, 0.01), g.F);
  const ShapeDescriptor dm = describe(computeModule(moved.mesh, *moved.conn));
  const ShapeComparison same = compareShapes(d, dm);
  EXPECT_EQ(same.equivalent, Equivalence::Yes) << same.reason;
  EXPECT_TRUE(same.rigorous);
  EXPECT_NEAR(same.distance, 0, 1e-9);
  const GeneratedSurface g3 = torusOfRevolutionMesh(3, 1, 48, 24);
  const auto s3 = makeSurface(g3);
  const ShapeDescriptor d3 = describe(computeModule(s3.mesh, *s3.conn));
  const ShapeComparison other = compareShapes(d, d3);
  EXPECT_EQ(other.equivalent, Equivalence::No) << other.reason;
  EXPECT_NEAR(other.distance, std::log(d3.invariants[1] / d.invariants[1]), 1e-12);
  EXPECT_LE(other.distanceBounds.lo, other.distance);
  EXPECT_GE(other.distanceBounds.hi, other.distance);
  const auto ring = makeSurface(cylinderMesh(1, 1, 24));
  EXPECT_THROW(compareShapes(d, describe(computeModule(ring.mesh, *ring.conn))), InvalidRequestError);
}

TEST(TorusModule, SpheresAreRefusedAndOtherGeneraGetAPeriodMatrix) {
  auto message = [](const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
    const auto s = makeSurface(V, F);
    try {
      computeModule(s.mesh, *s.conn);
    } catch (const TopologyError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  Eigen::MatrixX3d tetV(4, 3);
  tetV << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
  Eigen::MatrixX3i tetF(4, 3);
  tetF << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
  EXPECT_EQ(message(tetV, tetF), "a closed genus-0 surface has no conformal modulus (it is conformally a sphere)");

  // Genus 2: two tori with one triangle removed each, glued along the holes (the second one reversed).
  const GeneratedSurface t = torusOfRevolutionMesh(2, 1, 12, 6);
  const int nV = static_cast<int>(t.V.rows()), nF = static_cast<int>(t.F.rows());
  Eigen::MatrixX3d V(2 * nV, 3);
  V << t.V, t.V.rowwise() + Eigen::RowVector3d(10, 0, 0);
  Eigen::MatrixX3i F(2 * nF - 2, 3);
  const Eigen::RowVector3i hole = t.F.row(0);
  auto second = [&](int v) { return v == hole[0] || v == hole[1] || v == hole[2] ? v : v + nV; };
  for (int f = 1; f < nF; ++f) {
    F.row(f - 1) = t.F.row(f);
    F.row(nF - 2 + f) << second(t.F(f, 0)), second(t.F(f, 2)), second(t.F(f, 1));
  }
  EXPECT_EQ(message(V, F), "no error");
  const auto genus2 = makeSurface(V, F);
  const ModuleReport r2 = computeModule(genus2.mesh, *genus2.conn);
  ASSERT_EQ(r2.kind(), ModuleKind::PeriodMatrix);
  EXPECT_EQ(r2.periodMatrix()->classKey, "genus2/0");
  const auto withHole = makeSurface(t.V, t.F.bottomRows(nF - 1));
  const ModuleReport r1 = computeModule(withHole.mesh, *withHole.conn);
  ASSERT_EQ(r1.kind(), ModuleKind::PeriodMatrix);
  EXPECT_EQ(r1.periodMatrix()->classKey, "genus1/1");
  EXPECT_TRUE(r1.periodMatrix()->schottkyDouble);
  EXPECT_EQ(r1.periodMatrix()->genus, 2);
}

TEST(TorusCli, JsonUvAndPictures) {
  const std::string dir = test::scratchDir("torus_cli");
  const std::string mesh = dir + "/ring.obj";
  ASSERT_EQ(test::runCli({"generate", "torus", mesh, "--ring-radius", "3", "--tube-radius", "1", "-n", "40",
                          "--tube-resolution", "20", "--twist", "2"}).exitCode, 0);
  const test::CliResult r = test::runCli({"module", mesh, "--json", "--uv", dir + "/uv.obj", "--png", dir + "/fd.png",
                                          "--refine-to", "0.003"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["method"], "torus");
  const double re = j["tau"]["re"], im = j["tau"]["im"];
  EXPECT_NEAR(im, 2.8284271247461903, 0.03);
  EXPECT_GE(re, 0);
  EXPECT_LE(double(j["tau"]["box"]["im"][0]), im);
  EXPECT_GE(double(j["tau"]["box"]["im"][1]), im);
  EXPECT_GE(int(j["refinement"]["rounds"]), 1);
  EXPECT_LE((double(j["tau"]["box"]["im"][1]) - double(j["tau"]["box"]["im"][0])) / im, 0.003);
  EXPECT_GE(j["tau"]["homology_basis"]["a"].size(), 3u);
  EXPECT_EQ(j["tau"]["reduction"].size(), 4u);
  EXPECT_TRUE(std::filesystem::exists(dir + "/uv.obj"));
  EXPECT_TRUE(std::filesystem::exists(dir + "/fd.png"));
  const test::CliResult pic = test::runCli({"render", mesh, "--png", dir + "/surface.png", "--width", "200"});
  EXPECT_EQ(pic.exitCode, 0) << pic.err;
  // The 24-vertex torus of the bad-input corpus (refused before tori were supported) is now a valid input.
  const test::CliResult coarse = test::runCli({"module", test::testDataPath("bad/torus.obj"), "--json"});
  ASSERT_EQ(coarse.exitCode, 0) << coarse.err;
  EXPECT_EQ(nlohmann::json::parse(coarse.out)["method"], "torus");
  // Flags of other methods are refused.
  const test::CliResult corners = test::runCli({"module", mesh, "--corners", "0,1,2,3"});
  EXPECT_EQ(corners.exitCode, 4);
  EXPECT_NE(corners.err.find("disks only"), std::string::npos) << corners.err;
}
