// Period matrices in the shape layer (spectrum_distance.h, docs/period-matrices.md "In the shape layer"): descriptors
// of genus >= 2 and bordered surfaces by their energy spectra, the verdict's invariance (rigid motion, scale,
// renumbering, inversion), two meshings of one surface, Silhol's L3 against S6 (different exact Ω), the codec, an
// index of genus-2 and genus-3 entries queried, classified and tabulated, and the picture of the homology basis.

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <set>
#include <nlohmann/json.hpp>

#include "conformod/errors.h"
#include "conformod/invariants/exact_moduli.h"
#include "conformod/invariants/module.h"
#include "conformod/invariants/siegel_reduction.h"
#include "conformod/io/shape_json.h"
#include "conformod/mesh/closed_surface_generators.h"
#include "conformod/mesh/corner_uv_lengths.h"
#include "conformod/mesh/load_mesh.h"
#include "conformod/mesh/refinement.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/render/scene_builders.h"
#include "conformod/render/surface_render.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_distance.h"
#include "conformod/shape/shape_index.h"
#include "conformod/shape/spectrum_distance.h"
#include "support/codec_paths.h"
#include "support/surfaces.h"
#include "support/test_support.h"

using namespace conformod;

namespace {

ShapeDescriptor describeArrays(const Eigen::MatrixX3d& V, const Eigen::MatrixX3i& F) {
  const test::Surface s = test::makeSurface(V, F);
  return describe(computeModule(s.mesh, *s.conn));
}

/// A square-tiled surface of Silhol's with m cells per square side, given exactly by its uv metric (as
/// `module --lengths-from uv`), described with its sampling uncertainty (0: the metric is given).
ShapeDescriptor describeSquareTiled(const std::string& name, int m) {
  const std::string path = test::scratchDir("spectrum_square_tiled") + "/" + name + "_" + std::to_string(m) + ".obj";
  const test::CliResult r = test::runCli({"generate", "square-tiled", path, "--surface", name, "-n", std::to_string(m)});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  const LoadedMesh loaded = loadMesh(path);
  ModuleRequest request;
  request.intrinsicLengths = std::make_shared<const Eigen::VectorXd>(objCornerUvLengths(path, loaded.mesh, *loaded.conn));
  const ModuleReport report = computeModule(loaded.mesh, *loaded.conn, loaded.topology, request);
  return describeWithSampling(report, loaded.mesh, *loaded.conn);
}

ComparisonOptions ofMesh(double tolerance = 0.05) {
  ComparisonOptions o;
  o.of = VerdictOf::Mesh;
  o.tolerance = tolerance;
  return o;
}

const GeneratedSurface& pretzel2() {
  static const GeneratedSurface p = pretzelMesh(2, 0.12);
  return p;
}

TEST(SpectrumDistance, DescriptorCarriesTheSpectrumWithItsBracketsAndTheReducedOmega) {
  const test::Surface s = test::makeSurface(pretzel2());
  const ModuleReport report = computeModule(s.mesh, *s.conn);
  const ShapeDescriptor d = describe(report);
  const PeriodMatrixModule& pm = *report.periodMatrix();
  EXPECT_EQ(d.kind, ModuleKind::PeriodMatrix);
  EXPECT_EQ(d.classKey(), "genus2/0");
  EXPECT_EQ(d.classKey(), pm.classKey);  // the module JSON's class_key
  EXPECT_EQ(d.periodMatrixGenus(), 2);
  ASSERT_EQ(d.invariants.size(), kPeriodMatrixSpectrumSize);
  ASSERT_EQ(d.invariantBounds.size(), kPeriodMatrixSpectrumSize);
  for (std::size_t k = 0; k < d.invariants.size(); ++k) {
    EXPECT_EQ(d.invariants[k], pm.spectrum[k].energy);
    EXPECT_EQ(d.invariantBounds[k].lo, pm.spectrum[k].bounds.lo);
    EXPECT_EQ(d.invariantBounds[k].hi, pm.spectrum[k].bounds.hi);
  }
  EXPECT_EQ((d.reducedPeriodMatrix - pm.reduced).cwiseAbs().maxCoeff(), 0);
  // The reduced Ω's form has the same spectrum (it is the display of the same surface).
  const std::vector<LatticeValue> fromOmega = smallestLatticeValues(energyForm(d.reducedPeriodMatrix), 8);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_NEAR(fromOmega[k].value, d.invariants[k], 1e-10 * d.invariants[k]) << k;
}

TEST(SpectrumDistance, VerdictIsInvariantUnderRigidMotionScaleRenumberingAndInversion) {
  const GeneratedSurface& p = pretzel2();
  const ShapeDescriptor d = describeArrays(p.V, p.F);
  auto expectSame = [&](const ShapeDescriptor& e, const char* what) {
    for (std::size_t k = 0; k < d.invariants.size(); ++k)
      EXPECT_NEAR(e.invariants[k], d.invariants[k], 1e-10 * d.invariants[k]) << what << " energy " << k;
    const ShapeComparison c = compareShapes(d, e, ofMesh());
    EXPECT_EQ(c.equivalent, Equivalence::Yes) << what << ": " << c.reason;
    EXPECT_TRUE(c.rigorous);
    EXPECT_LT(c.distance, 1e-9) << what;
    EXPECT_NEAR(shapeDistance(d, e), shapeDistance(e, d), 1e-15);
  };
  expectSame(describeArrays(test::rigidMotion(p.V, 3.7), p.F), "rigid motion and scale 3.7");
  const test::Reindexed r = test::reindex(p.V, p.F);
  expectSame(describeArrays(r.V, r.F), "renumbered");

  // Midpoint subdivision: the same polyhedral surface, nested brackets (test_period_matrix), so "yes" with a hull of
  // the coarse bracket's width.
  Eigen::MatrixX3d V = p.V;
  Eigen::MatrixX3i F = p.F;
  subdivideMidpoint(V, F);
  const ShapeComparison sub = compareShapes(d, describeArrays(V, F), ofMesh());
  EXPECT_EQ(sub.equivalent, Equivalence::Yes) << sub.reason;

  // An inversion in a sphere centred off the surface is conformal on the smooth surface, not on the mesh: another
  // polyhedral surface: its brackets overlap the original's (measured hull 0.024 on the log scale, distance 3e-4).
  Eigen::MatrixX3d W = p.V;
  const Eigen::RowVector3d centre(0.3, 0.2, 2.0);
  for (Eigen::Index v = 0; v < W.rows(); ++v) W.row(v) = (W.row(v) - centre) / (W.row(v) - centre).squaredNorm();
  const ShapeDescriptor inverted = describeArrays(W, p.F);
  const ShapeComparison c = compareShapes(d, inverted, ofMesh());
  EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
  EXPECT_EQ(c.distanceBounds.lo, 0);
  EXPECT_GT(c.distance, 1e-6);  // the meshes really differ
}

TEST(SpectrumDistance, TwoMeshingsOfOnePretzelAreEquivalent) {
  const GeneratedSurface coarse = pretzelMesh(2, 0.1), fine = pretzelMesh(2, 0.05);
  const ShapeDescriptor a = describeArrays(coarse.V, coarse.F), b = describeArrays(fine.V, fine.F);
  const ShapeComparison c = compareShapes(a, b, ofMesh());
  // Measured: log distance 0.0101, hull 0.0162 (the coarse brackets are 1.4 % wide).
  EXPECT_EQ(c.equivalent, Equivalence::Yes) << c.reason;
  EXPECT_TRUE(c.rigorous);
  EXPECT_LE(c.distanceBounds.lo, c.distance);
  EXPECT_LE(c.distance, c.distanceBounds.hi);
  // A tolerance below the hull: the same overlapping brackets, not narrow enough.
  EXPECT_EQ(compareShapes(a, b, ofMesh(0.01)).equivalent, Equivalence::Undecided);
  // About the smooth surface (brackets widened by the sampling uncertainty, 0.015-0.1 here): never "no".
  const test::Surface sa = test::makeSurface(coarse), sb = test::makeSurface(fine);
  const ShapeDescriptor smoothA = describeWithSampling(computeModule(sa.mesh, *sa.conn), sa.mesh, *sa.conn);
  const ShapeDescriptor smoothB = describeWithSampling(computeModule(sb.mesh, *sb.conn), sb.mesh, *sb.conn);
  ASSERT_TRUE(smoothA.hasSamplingUncertainty() && smoothB.hasSamplingUncertainty());
  ComparisonOptions ofSmooth;
  ofSmooth.of = VerdictOf::Smooth;
  const ShapeComparison smooth = compareShapes(smoothA, smoothB, ofSmooth);
  EXPECT_NE(smooth.equivalent, Equivalence::No) << smooth.reason;
  EXPECT_FALSE(smooth.rigorous);
}

TEST(SpectrumDistance, SquareTiledSurfacesAtTwoResolutionsAgreeAndL3IsNotS6) {
  // One exact surface at two mesh sizes: both brackets hold the exact spectrum (test_period_matrix), so they
  // overlap (measured hull 0.029 on the log scale at m = 8 and 16).
  const ShapeDescriptor s6a = describeSquareTiled("S6", 8), s6b = describeSquareTiled("S6", 16);
  ComparisonOptions ofSmooth;  // the front ends' default
  ofSmooth.of = VerdictOf::Smooth;
  const ShapeComparison same = compareShapes(s6a, s6b, ofSmooth);
  EXPECT_EQ(same.equivalent, Equivalence::Yes) << same.reason;
  EXPECT_LT(same.distance, 1e-12);  // the estimate is exact on square-tiled surfaces
  const std::vector<LatticeValue> exact = smallestLatticeValues(energyForm(exactSilholPeriodMatrix("S6")), 8);
  for (std::size_t k = 0; k < 8; ++k) EXPECT_TRUE(s6b.invariantBounds[k].contains(exact[k].value)) << k;

  // L3: Ω = (i/3)[[5, −4], [−4, 5]], smallest energy 2/3; S6: Ω = (i/√3)[[2, −1], [−1, 2]], smallest 2/√3.
  const ShapeDescriptor l3 = describeSquareTiled("L3", 8);
  EXPECT_NEAR(l3.invariants[0], 2.0 / 3, 1e-12);
  EXPECT_NEAR(s6a.invariants[0], 2 / std::sqrt(3.0), 1e-12);
  const ShapeComparison c = compareShapes(l3, s6a, ofMesh());
  EXPECT_EQ(c.equivalent, Equivalence::No) << c.reason;
  EXPECT_TRUE(c.rigorous);
  EXPECT_GT(c.distanceBounds.lo, 0);
  EXPECT_NE(c.reason.find("energy 1"), std::string::npos) << c.reason;
  // The smooth verdict (the front ends' default) is the same and as rigorous: a given cone metric is not sampled.
  const ShapeComparison smooth = compareShapes(l3, s6a, ofSmooth);
  EXPECT_EQ(smooth.equivalent, Equivalence::No);
  EXPECT_TRUE(smooth.rigorous);
  EXPECT_EQ(smooth.reason, c.reason);
}

TEST(SpectrumDistance, OtherClassesAndGeneraAreNotComparable) {
  const ShapeDescriptor g2 = describeArrays(pretzel2().V, pretzel2().F);
  const GeneratedSurface p3 = pretzelMesh(3, 0.2);
  const ShapeDescriptor g3 = describeArrays(p3.V, p3.F);
  EXPECT_EQ(g3.classKey(), "genus3/0");
  EXPECT_THROW(compareShapes(g2, g3), InvalidRequestError);
  // A torus with one face removed: genus 1, one loop, computed through its double (genus 2).
  GeneratedSurface t = torusOfRevolutionMesh(2, 1, 24, 12);
  t.F.conservativeResize(t.F.rows() - 1, 3);
  const ShapeDescriptor holed = describeArrays(t.V, t.F);
  EXPECT_EQ(holed.classKey(), "genus1/1");
  EXPECT_EQ(holed.periodMatrixGenus(), 2);
  EXPECT_EQ(holed.reducedPeriodMatrix.rows(), 2);
  EXPECT_THROW(compareShapes(g2, holed), InvalidRequestError);
  ComparisonOptions hyperbolic = ofMesh();
  hyperbolic.metric = DistanceMetric::Hyperbolic;
  EXPECT_THROW(compareShapes(g2, g2, hyperbolic), InvalidRequestError);
}

TEST(SpectrumDistance, CodecAndIndexRowRoundTripEveryField) {
  ShapeDescriptor d = describeArrays(pretzel2().V, pretzel2().F);
  d.samplingUncertainty.assign(d.invariants.size(), 1e-3);
  auto expectEqual = [&](const ShapeDescriptor& e, const char* what) {
    EXPECT_EQ(e.classKey(), d.classKey()) << what;
    EXPECT_EQ(e.invariants, d.invariants) << what;
    EXPECT_EQ(e.uncertainty, d.uncertainty) << what;
    ASSERT_EQ(e.invariantBounds.size(), d.invariantBounds.size()) << what;
    for (std::size_t k = 0; k < d.invariantBounds.size(); ++k) {
      EXPECT_EQ(e.invariantBounds[k].lo, d.invariantBounds[k].lo) << what;
      EXPECT_EQ(e.invariantBounds[k].hi, d.invariantBounds[k].hi) << what;
    }
    EXPECT_EQ(e.reducedPeriodMatrix, d.reducedPeriodMatrix) << what;
    EXPECT_EQ(e.samplingUncertainty, d.samplingUncertainty) << what;
  };
  const nlohmann::json j = io::toJson(d);
  EXPECT_EQ(j["class"], "period_matrix");
  EXPECT_EQ(j["class_key"], "genus2/0");
  EXPECT_EQ(j["genus"], 2);
  EXPECT_EQ(j["invariant_bounds"].size(), 8u);
  EXPECT_EQ(j["reduced_period_matrix"]["im"].size(), 2u);
  test::forEachCodecPath(d, expectEqual);

  // Inconsistent or incomplete period-matrix descriptors are refused.
  nlohmann::json broken = j;
  broken.erase("invariant_bounds");
  EXPECT_THROW(io::descriptorFromJson(broken), InvalidInputError);
  broken = j;
  broken["invariant_bounds"][3] = {10.0, 11.0};
  EXPECT_THROW(io::descriptorFromJson(broken), InvalidRequestError);
  broken = j;
  broken["genus"] = 1;  // a closed surface of genus 1 is a torus
  EXPECT_THROW(io::descriptorFromJson(broken), InvalidRequestError);
}

TEST(SpectrumDistance, IndexOfGenusTwoAndThreeEntriesQueriedClassifiedAndTabulated) {
  const std::string dir = test::scratchDir("spectrum_index");
  std::vector<std::string> files;
  auto generate = [&](const std::string& name, int genus, double maxEdge) {
    const std::string path = dir + "/" + name + ".obj";
    const test::CliResult r = test::runCli({"generate", "pretzel", path, "--genus", std::to_string(genus),
                                            "--max-edge", std::to_string(maxEdge)});
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return path;
  };
  const std::string g2a = generate("g2a", 2, 0.1), g2b = generate("g2b", 2, 0.07), g3a = generate("g3a", 3, 0.1),
                    g3b = generate("g3b", 3, 0.07), g2query = generate("g2q", 2, 0.05);
  std::remove((dir + "/i.db").c_str());
  ShapeIndex index(dir + "/i.db");
  IndexAddOptions opt;
  opt.label = "two-holed";
  ASSERT_EQ(index.add({g2a, g2b}, opt).added, 2);
  opt.label = "three-holed";
  ASSERT_EQ(index.add({g3a, g3b}, opt).added, 2);
  // Silhol's surfaces, exact metrics, through put (a uv metric is not an index request).
  std::vector<IndexEntry> exact;
  for (const char* name : {"L3", "S6"}) {
    IndexEntry e;
    e.contentHash = std::string("00000000000000") + (name[0] == 'L' ? "01" : "02");
    e.path = std::string("/silhol/") + name + ".obj";
    e.request = "corners=auto";
    e.label = name;
    e.ok = true;
    e.descriptor = describeSquareTiled(name, 6);
    exact.push_back(e);
  }
  index.put(exact);

  const IndexStats st = index.stats();
  EXPECT_EQ(st.byClass.at("genus2/0"), 4);
  EXPECT_EQ(st.byClass.at("genus3/0"), 2);

  const IndexEntry q = index.describeQuery(g2query, std::nullopt, 0);
  ComparisonOptions mesh = ofMesh();
  const std::vector<Neighbour> ns = index.nearest(q.descriptor, 10, mesh);
  ASSERT_EQ(ns.size(), 4u);  // the genus-2 entries only
  for (const Neighbour& n : ns) EXPECT_EQ(n.entry.descriptor.classKey(), "genus2/0");
  EXPECT_EQ(ns[0].entry.label, "two-holed");
  EXPECT_EQ(ns[1].entry.label, "two-holed");
  EXPECT_EQ(ns[0].comparison.equivalent, Equivalence::Yes) << ns[0].comparison.reason;
  EXPECT_EQ(ns[3].comparison.equivalent, Equivalence::No) << ns[3].comparison.reason;  // a square-tiled surface
  for (std::size_t i = 1; i < ns.size(); ++i) EXPECT_LE(ns[i - 1].distance, ns[i].distance);
  EXPECT_NEAR(ns[0].distance, shapeDistance(q.descriptor, ns[0].entry.descriptor), 1e-15);

  EXPECT_EQ(index.classify(q.descriptor, 2, mesh).label, "two-holed");
  const GeneratedSurface p3 = pretzelMesh(3, 0.05);
  const Classification c3 = index.classify(describeArrays(p3.V, p3.F), 3, mesh);
  EXPECT_EQ(c3.label, "three-holed");
  EXPECT_EQ(c3.neighbours.size(), 2u);  // only two genus-3 entries

  EntryFilter genus3;
  genus3.kind = ModuleKind::PeriodMatrix;
  genus3.genus = 3;
  EXPECT_EQ(index.entries(genus3).size(), 2u);
  const DistanceMatrix all = index.matrix({});
  ASSERT_EQ(all.entries.size(), 6u);
  for (std::size_t i = 0; i < 6; ++i)
    for (std::size_t k = 0; k < 6; ++k) {
      const bool same = all.entries[i].descriptor.classKey() == all.entries[k].descriptor.classKey();
      EXPECT_EQ(std::isnan(all.at(i, k)), !same) << i << "," << k;
      if (same) EXPECT_EQ(all.at(i, k), shapeDistance(all.entries[i].descriptor, all.entries[k].descriptor));
    }
}

TEST(SpectrumDistance, CliCompareAndIndexClassFilter) {
  const std::string dir = test::scratchDir("spectrum_cli");
  const std::string a = dir + "/a.obj", b = dir + "/b.obj", c = dir + "/c.obj";
  ASSERT_EQ(test::runCli({"generate", "pretzel", a, "--genus", "2", "--max-edge", "0.1"}).exitCode, 0);
  ASSERT_EQ(test::runCli({"generate", "pretzel", b, "--genus", "2", "--max-edge", "0.05"}).exitCode, 0);
  ASSERT_EQ(test::runCli({"generate", "pretzel", c, "--genus", "3", "--max-edge", "0.1"}).exitCode, 0);
  const test::CliResult r = test::runCli({"compare", a, b, "--of", "mesh", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["class"], "genus2/0");
  EXPECT_EQ(j["verdict"], "yes");
  EXPECT_EQ(j["rigorous"], true);
  EXPECT_EQ(j["a"]["descriptor"]["invariant_bounds"].size(), 8u);
  const test::CliResult other = test::runCli({"compare", a, c});
  EXPECT_EQ(other.exitCode, 4);
  EXPECT_NE(other.err.find("genus3/0"), std::string::npos) << other.err;

  // Square-tiled surfaces through their uv metric.
  const std::string l3 = dir + "/l3.obj", s6 = dir + "/s6.obj";
  ASSERT_EQ(test::runCli({"generate", "square-tiled", l3, "--surface", "L3", "-n", "4"}).exitCode, 0);
  ASSERT_EQ(test::runCli({"generate", "square-tiled", s6, "--surface", "S6", "-n", "4"}).exitCode, 0);
  const test::CliResult uv = test::runCli({"compare", l3, s6, "--lengths-from", "uv", "--json"});
  ASSERT_EQ(uv.exitCode, 0) << uv.err;
  const nlohmann::json u = nlohmann::json::parse(uv.out);
  EXPECT_EQ(u["verdict"], "no");
  EXPECT_EQ(u["rigorous"], true);
  EXPECT_NEAR(u["a"]["descriptor"]["invariants"][0].get<double>(), 2.0 / 3, 1e-12);
  EXPECT_EQ(test::runCli({"compare", l3, s6, "--lengths-from", "uv", "--refine-to", "0.01"}).exitCode, 2);
  const test::CliResult noUv = test::runCli({"compare", a, b, "--lengths-from", "uv"});
  EXPECT_EQ(noUv.exitCode, 3);
  EXPECT_NE(noUv.err.find("a.obj"), std::string::npos) << noUv.err;

  const std::string db = dir + "/i.db";
  std::remove(db.c_str());
  ASSERT_EQ(test::runCli({"index", "add", db, a, b, c, "--label", "pretzel"}).exitCode, 0);
  const test::CliResult m = test::runCli({"index", "matrix", db, "--class", "genus2/0", "--csv", "-"});
  ASSERT_EQ(m.exitCode, 0) << m.err;
  EXPECT_EQ(std::count(m.out.begin(), m.out.end(), '\n'), 3) << m.out;  // header + the two genus-2 rows
  EXPECT_EQ(test::runCli({"index", "matrix", db, "--class", "genusX/0", "--csv", "-"}).exitCode, 2);
}

TEST(SpectrumDistance, PictureDrawsTheCanonicalCyclesAsChainsOfMeshEdges) {
  const GeneratedSurface p = pretzelMesh(3, 0.15);
  const test::Surface s = test::makeSurface(p);
  const ModuleReport report = computeModule(s.mesh, *s.conn);
  const SurfaceScene scene = periodMatrixSurfaceScene(*report.periodMatrix(), s.mesh.V, s.mesh.F, "pretzel");
  ASSERT_EQ(scene.paths.size(), 6u);
  std::set<std::array<int, 2>> meshEdges;
  for (Eigen::Index f = 0; f < s.mesh.F.rows(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int u = s.mesh.F(f, k), v = s.mesh.F(f, (k + 1) % 3);
      meshEdges.insert({std::min(u, v), std::max(u, v)});
    }
  const std::vector<std::string> labels = {"a1", "a2", "a3", "b1", "b2", "b3"};
  for (std::size_t m = 0; m < 6; ++m) {
    EXPECT_EQ(scene.paths[m].label, labels[m]);
    // A non-trivial class: a non-empty chain; a cycle: every vertex meets an even number of its edges (the
    // canonical cycles are single loops or sums with coefficients ±1 here, so parity is the boundary mod 2).
    ASSERT_FALSE(scene.paths[m].edges.empty()) << labels[m];
    std::map<int, int> degree;
    for (const auto& e : scene.paths[m].edges) {
      EXPECT_TRUE(meshEdges.count(e)) << labels[m] << ": not a mesh edge";
      ++degree[e[0]];
      ++degree[e[1]];
    }
    for (const auto& [v, d] : degree) EXPECT_EQ(d % 2, 0) << labels[m] << " vertex " << v;
  }
  const RgbaImage image = renderSurface(scene, {});
  EXPECT_GT(image.height, 0);
  // The bordered torus: its basis lives on the double; the picture draws none and says so.
  GeneratedSurface t = torusOfRevolutionMesh(2, 1, 24, 12);
  t.F.conservativeResize(t.F.rows() - 1, 3);
  const test::Surface holed = test::makeSurface(t);
  const ModuleReport r = computeModule(holed.mesh, *holed.conn);
  const SurfaceScene none = periodMatrixSurfaceScene(*r.periodMatrix(), holed.mesh.V, holed.mesh.F);
  EXPECT_TRUE(none.paths.empty());
  EXPECT_NE(none.caption.find("Schottky double"), std::string::npos);

  const std::string png = test::scratchDir("spectrum_render") + "/p.png", obj = test::scratchDir("spectrum_render") + "/p.obj";
  ASSERT_EQ(test::runCli({"generate", "pretzel", obj, "--genus", "2", "--max-edge", "0.2"}).exitCode, 0);
  const test::CliResult cli = test::runCli({"render", obj, "--png", png, "--width", "200"});
  EXPECT_EQ(cli.exitCode, 0) << cli.err;
  EXPECT_NE(cli.out.find("genus2/0"), std::string::npos) << cli.out;
}

}  // namespace
