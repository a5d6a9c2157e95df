// Shape descriptors: built from real module computations, exact round trip through the SQLite index,
// the content hash's reference values, the corners-file format.

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <filesystem>
#include <fstream>

#include "conformod/errors.h"
#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/module.h"
#include "conformod/shape/content_hash.h"
#include "conformod/shape/corners_file.h"
#include "conformod/shape/shape_descriptor.h"
#include "conformod/shape/shape_index.h"
#include "support/surfaces.h"
#include "support/test_support.h"

namespace conformod {
namespace {

bool sanitized() { return std::getenv("CONFORMOD_SANITIZED") != nullptr; }

TEST(ContentHash, Fnv1a64ReferenceValues) {
  // Published FNV-1a 64 test vectors.
  EXPECT_EQ(hashToHex(fnv1a64("")), "cbf29ce484222325");
  EXPECT_EQ(hashToHex(fnv1a64("a")), "af63dc4c8601ec8c");
  EXPECT_EQ(hashToHex(fnv1a64("foobar")), "85944171f73967e8");
  // Chunking does not matter.
  Fnv1a64 h;
  h.update("foo");
  h.update("bar");
  EXPECT_EQ(h.value(), fnv1a64("foobar"));
}

TEST(ContentHash, FileHashMatchesBytesAndDetectsAChange) {
  const std::string dir = test::scratchDir("hash");
  const std::string p = dir + "/x.bin";
  std::string bytes(3 << 20, '\0');  // spans several 1 MiB read chunks
  for (std::size_t i = 0; i < bytes.size(); ++i) bytes[i] = static_cast<char>((i * 2654435761u) >> 13);
  std::ofstream(p, std::ios::binary) << bytes;
  const ContentHash h = hashFile(p);
  EXPECT_EQ(h.value, fnv1a64(bytes));
  EXPECT_EQ(h.bytes, bytes.size());
  bytes[bytes.size() / 2] ^= 1;
  std::ofstream(p, std::ios::binary) << bytes;
  EXPECT_NE(hashFile(p).value, h.value);
  EXPECT_THROW(hashFile(dir + "/missing.obj"), InvalidInputError);
}

TEST(ShapeDescriptor, QuadrilateralCarriesModuleBracketAndCorners) {
  const auto g = rectangleMesh(1.0, 2.0, 8, 16);
  auto s = test::makeSurface(g);
  ModuleRequest req;
  req.corners = std::array<long long, 4>{g.marked[0], g.marked[1], g.marked[2], g.marked[3]};
  const ModuleReport r = computeModule(s.mesh, *s.conn, req);
  const ShapeDescriptor d = describe(r);
  EXPECT_EQ(d.kind, ModuleKind::Quadrilateral);
  EXPECT_EQ(d.loopCount, 1);
  EXPECT_EQ(d.classKey(), "quadrilateral/1");
  ASSERT_EQ(d.invariants.size(), 1u);
  EXPECT_NEAR(d.invariants[0], 2.0, 1e-10);  // rectangle: h = b/a exactly
  ASSERT_TRUE(d.bounds);
  EXPECT_TRUE(d.bounds->contains(d.invariants[0]));
  EXPECT_GE(d.uncertainty[0], 0);
  EXPECT_DOUBLE_EQ(d.uncertainty[0], std::max(d.bounds->hi - d.invariants[0], d.invariants[0] - d.bounds->lo));
  ASSERT_TRUE(d.corners);
  EXPECT_EQ(*d.corners, *req.corners);
  ASSERT_EQ(d.loops.size(), 1u);
  EXPECT_EQ(d.loops[0].role, "boundary");
  EXPECT_NEAR(d.loops[0].length, 6.0, 1e-12);
}

TEST(ShapeDescriptor, AnnulusLabelsOuterAndInner) {
  const auto g = coneFrustumMesh(1.0, 2.0, 1.5, sanitized() ? 32 : 64);
  auto s = test::makeSurface(g);
  const ShapeDescriptor d = describe(computeModule(s.mesh, *s.conn));
  EXPECT_EQ(d.classKey(), "annulus/2");
  EXPECT_NEAR(d.invariants[0], g.exactModule, 2e-3);
  ASSERT_EQ(d.loops.size(), 2u);
  EXPECT_EQ(d.loops[0].role, "outer");
  EXPECT_EQ(d.loops[1].role, "inner");
  EXPECT_GT(d.loops[0].length, d.loops[1].length);  // outer = longer loop
  EXPECT_FALSE(d.corners);
}

TEST(ShapeDescriptor, CircleDomainFromItsComputation) {
  const auto g = circlePolygonDomainMesh({{0.0, 0.0}, {0.45, 0.3}}, {0.3, 0.12}, sanitized() ? 0.08 : 0.05);
  auto s = test::makeSurface(g);
  const TopologyInfo topo = analyzeTopology(s.mesh, *s.conn);
  const CircleDomainResult cd = computeCircleDomain(s.mesh, *s.conn);
  const ShapeDescriptor d = describe(cd, topo);
  EXPECT_EQ(d.classKey(), "circle_domain/3");
  ASSERT_EQ(d.invariants.size(), 3u);  // r1, c2, r2
  EXPECT_EQ(d.invariants, cd.invariants);
  EXPECT_TRUE(d.isRadiusEntry(0));
  EXPECT_FALSE(d.isRadiusEntry(1));
  EXPECT_TRUE(d.isRadiusEntry(2));
  EXPECT_FALSE(d.bounds);
  ASSERT_EQ(d.loops.size(), 3u);
  EXPECT_EQ(d.loops[0].role, "outer");
  EXPECT_EQ(d.loops[1].role, "concentric");
  EXPECT_EQ(d.loops[2].role, "axis");
  double worst = 0;
  for (const auto& c : cd.circles) worst = std::max(worst, c.roundness);
  EXPECT_DOUBLE_EQ(d.quality, worst);
  EXPECT_EQ(d.uncertaintySource, "richardson");
  EXPECT_EQ(d.uncertainty, cd.uncertainty);  // the error estimate of every invariant
  for (double u : d.uncertainty) EXPECT_GT(u, 0);
}

TEST(ShapeDescriptor, LegacyCircleDomainLabellingLoadsWithUnknownUncertainty) {
  // A labelling written before the error estimate (no "uncertainty_source"): its uncertainty was the roundness.
  ShapeDescriptor d;
  d.kind = ModuleKind::CircleDomain;
  d.loopCount = 3;
  d.invariants = {0.3, 0.2, 0.1};
  d.uncertainty = {1e-12, 1e-12, 1e-12};
  labellingFromJson(R"({"loops":[{"min_vertex":0,"vertices":10,"length":1.0,"role":"outer","roundness":1e-12}]})", d);
  EXPECT_EQ(d.uncertaintySource, "roundness");
  for (double u : d.uncertainty) EXPECT_TRUE(std::isinf(u));
  validateDescriptor(d);  // still a valid descriptor
  // The same for a bracketed kind keeps its (rigorous) uncertainty.
  ShapeDescriptor q;
  q.kind = ModuleKind::Quadrilateral;
  q.loopCount = 1;
  q.invariants = {1.0};
  q.uncertainty = {0.01};
  labellingFromJson(R"({"loops":[],"corners":[0,1,2,3]})", q);
  EXPECT_EQ(q.uncertaintySource, "bracket");
  EXPECT_EQ(q.uncertainty[0], 0.01);
}

TEST(ShapeDescriptor, ExpectedSizesAndRadiusEntries) {
  EXPECT_EQ(ShapeDescriptor::expectedSize(ModuleKind::CircleDomain, 3), 3u);
  EXPECT_EQ(ShapeDescriptor::expectedSize(ModuleKind::CircleDomain, 4), 6u);
  EXPECT_EQ(ShapeDescriptor::expectedSize(ModuleKind::CircleDomain, 11), 27u);
  ShapeDescriptor d;
  d.kind = ModuleKind::CircleDomain;
  d.loopCount = 5;  // r1 c2 r2 | c3x c3y r3 | c4x c4y r4
  const std::vector<bool> radius = {true, false, true, false, false, true, false, false, true};
  for (std::size_t i = 0; i < radius.size(); ++i) EXPECT_EQ(d.isRadiusEntry(i), radius[i]) << i;
}

TEST(ShapeDescriptor, ValidationRejectsInconsistentDescriptors) {
  ShapeDescriptor d;
  d.kind = ModuleKind::Annulus;
  d.loopCount = 2;
  d.invariants = {0.5};
  d.uncertainty = {0.01};
  d.bounds = Interval{0.49, 0.51};
  EXPECT_NO_THROW(validateDescriptor(d));
  auto bad = d;
  bad.bounds = Interval{0.6, 0.7};  // does not contain the module
  EXPECT_THROW(validateDescriptor(bad), InvalidRequestError);
  bad = d;
  bad.loopCount = 3;
  EXPECT_THROW(validateDescriptor(bad), InvalidRequestError);
  bad = d;
  bad.invariants = {-0.5};
  bad.bounds.reset();
  EXPECT_THROW(validateDescriptor(bad), InvalidRequestError);
  bad = d;
  bad.uncertainty = {};
  EXPECT_THROW(validateDescriptor(bad), InvalidRequestError);
}

/// Every field, bit for bit.
void expectSameDescriptor(const ShapeDescriptor& a, const ShapeDescriptor& b) {
  EXPECT_EQ(a.kind, b.kind);
  EXPECT_EQ(a.loopCount, b.loopCount);
  ASSERT_EQ(a.invariants.size(), b.invariants.size());
  for (std::size_t i = 0; i < a.invariants.size(); ++i) {
    EXPECT_EQ(std::memcmp(&a.invariants[i], &b.invariants[i], sizeof(double)), 0) << i;
    EXPECT_EQ(std::memcmp(&a.uncertainty[i], &b.uncertainty[i], sizeof(double)), 0) << i;
  }
  ASSERT_EQ(a.bounds.has_value(), b.bounds.has_value());
  if (a.bounds) {
    EXPECT_EQ(a.bounds->lo, b.bounds->lo);
    EXPECT_EQ(a.bounds->hi, b.bounds->hi);
  }
  EXPECT_EQ(a.quality, b.quality);
  EXPECT_EQ(a.corners, b.corners);
  ASSERT_EQ(a.loops.size(), b.loops.size());
  for (std::size_t i = 0; i < a.loops.size(); ++i) {
    EXPECT_EQ(a.loops[i].minVertex, b.loops[i].minVertex);
    EXPECT_EQ(a.loops[i].vertices, b.loops[i].vertices);
    EXPECT_EQ(a.loops[i].length, b.loops[i].length);
    EXPECT_EQ(a.loops[i].role, b.loops[i].role);
    EXPECT_EQ(a.loops[i].roundness, b.loops[i].roundness);
  }
}

TEST(ShapeDescriptor, RoundTripThroughSQLiteIsExact) {
  const std::string dir = test::scratchDir("roundtrip");
  std::vector<IndexEntry> entries;
  {
    const auto g = rectangleMesh(1.0, 1.0 / 3.0, 12, 5);
    auto s = test::makeSurface(g);
    ModuleRequest req;
    req.corners = std::array<long long, 4>{g.marked[0], g.marked[1], g.marked[2], g.marked[3]};
    IndexEntry e;
    e.contentHash = hashToHex(1);
    e.path = "/x/quad.obj";
    e.request = indexRequestKey(req.corners, 0);
    e.label = "rect, \"thin\"";  // quoting survives
    e.ok = true;
    e.descriptor = describe(computeModule(s.mesh, *s.conn, req));
    entries.push_back(e);
  }
  {
    IndexEntry e;  // a circle domain with awkward values (negative centre, tiny uncertainty, infinite quality)
    e.contentHash = hashToHex(2);
    e.path = "/x/cd.obj";
    e.request = "corners=auto";
    e.ok = true;
    ShapeDescriptor& d = e.descriptor;
    d.kind = ModuleKind::CircleDomain;
    d.loopCount = 4;
    d.invariants = {0.1 + 1e-17, 0.3333333333333333, 1.0 / 7.0, -0.25, std::nextafter(0.5, 1.0), 1e-300};
    d.uncertainty = {5e-324, 0.125, 0, 1e300, 3.0, 0.1};
    d.quality = std::numeric_limits<double>::infinity();
    d.loops = {{10, 100, 6.28, "outer", 1e-9}, {3, 20, 1.0, "concentric", 2e-3}, {7, 8, 0.5, "axis", 0},
               {1, 9, 0.25, "free", 0.5}};
    entries.push_back(e);
  }
  {
    IndexEntry e;  // an error row
    e.path = "/x/missing.obj";
    e.request = "corners=auto";
    e.ok = false;
    e.errorKind = "invalid_input";
    e.errorMessage = "/x/missing.obj: cannot open (No such file or directory)";
    entries.push_back(e);
  }
  std::vector<long long> ids;
  {
    ShapeIndex index(dir + "/i.db");
    ids = index.put(entries);
  }
  ShapeIndex index(dir + "/i.db", ShapeIndex::Mode::ReadOnly);  // reopened: really from disk
  ASSERT_EQ(ids.size(), 3u);
  for (std::size_t k = 0; k < entries.size(); ++k) {
    SCOPED_TRACE(k);
    const auto back = index.entry(ids[k]);
    ASSERT_TRUE(back);
    EXPECT_EQ(back->contentHash, entries[k].contentHash);
    EXPECT_EQ(back->path, entries[k].path);
    EXPECT_EQ(back->request, entries[k].request);
    EXPECT_EQ(back->label, entries[k].label);
    EXPECT_EQ(back->ok, entries[k].ok);
    EXPECT_EQ(back->errorKind, entries[k].errorKind);
    EXPECT_EQ(back->errorMessage, entries[k].errorMessage);
    if (entries[k].ok) expectSameDescriptor(back->descriptor, entries[k].descriptor);
  }
  EXPECT_TRUE(index.find(hashToHex(1), entries[0].request));
  EXPECT_FALSE(index.find(hashToHex(1), "corners=auto"));
}

TEST(ShapeIndexFile, RejectsFilesThatAreNotAnIndex) {
  const std::string dir = test::scratchDir("notindex");
  std::ofstream(dir + "/garbage.db") << "this is not an SQLite database, it is just text that goes on for a while.";
  EXPECT_THROW(ShapeIndex(dir + "/garbage.db"), InvalidInputError);
  EXPECT_THROW(ShapeIndex(dir + "/none.db", ShapeIndex::Mode::ReadOnly), InvalidInputError);
  EXPECT_FALSE(std::filesystem::exists(dir + "/none.db"));
}

TEST(CornersFile, ParsesPathsBasenamesAutoAndComments) {
  const CornersFile f = CornersFile::parse(
      "# corners\n\ndisk_face_bff.obj\t610,106,2303,14923\n/data/scans/cow.obj   auto\r\nrel/dir/m.off 1,2,3,4\n",
      "c.tsv");
  EXPECT_EQ(f.size(), 3u);
  const auto* face = f.find("/anywhere/disk_face_bff.obj");  // basename match
  ASSERT_TRUE(face);
  ASSERT_TRUE(face->has_value());
  EXPECT_EQ(**face, (CornerIds{610, 106, 2303, 14923}));
  const auto* cow = f.find("/data/scans/cow.obj");
  ASSERT_TRUE(cow);
  EXPECT_FALSE(cow->has_value());  // auto
  EXPECT_TRUE(f.find("rel/dir/m.off"));
  EXPECT_FALSE(f.find("other.obj"));
}

TEST(CornersFile, MalformedLinesNameFileAndLine) {
  auto message = [](const std::string& text) {
    try {
      CornersFile::parse(text, "c.tsv");
    } catch (const InvalidInputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("a.obj 1,2,3\n").find("c.tsv:1"), std::string::npos);
  EXPECT_NE(message("ok.obj auto\nb.obj 1,2,x,4\n").find("c.tsv:2"), std::string::npos);
  EXPECT_NE(message("a.obj\n").find("c.tsv:1"), std::string::npos);
  EXPECT_NE(message("a.obj auto\na.obj 1,2,3,4\n").find("twice"), std::string::npos);
  EXPECT_NE(message("a.obj 1,2,3,4 extra\n").find("extra"), std::string::npos);
  EXPECT_THROW(parseCornerList("1,2,3,4,"), InvalidRequestError);
  EXPECT_THROW(parseCornerList("-1,2,3,4"), InvalidRequestError);
}

}  // namespace
}  // namespace conformod
