// The one JSON codec of the shape layer (conformod/io/shape_json.h) and the two halves of ShapeIndex::add (prepare /
// computeIndexEntry / commit) that let an entry computed elsewhere (a Dask worker) be stored. Checked: exact
// round trips (17 digits; unknown uncertainties as null -> +inf), rejection of inconsistent descriptors, and that
// prepare + commit of entries computed out of the index gives exactly the rows add() writes; every kind's computed
// descriptor survives the JSON and the index row field by field (hyperbolic lengths and their uncertainties too).

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "conformod/errors.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/shape/shape_index.h"
#include "conformod/io/shape_json.h"
#include "support/test_support.h"

namespace conformod {
namespace {

ShapeDescriptor circleDomainDescriptor() {
  ShapeDescriptor d;
  d.kind = ModuleKind::CircleDomain;
  d.loopCount = 3;
  d.invariants = {0.1 + 1e-16, -0.3333333333333333, 0.27182818284590452};  // r1, c2, r2
  d.uncertainty = {1e-12, std::numeric_limits<double>::infinity(), 3e-5};
  d.quality = 3e-5;
  d.loops = {{5, 40, 6.28, "outer", 1e-9}, {60, 12, 0.6, "concentric", 2e-5}, {90, 10, 0.5, "axis", 3e-5}};
  return d;
}

TEST(ShapeJson, DescriptorsRoundTripExactlyWithUnknownUncertaintyAsNull) {
  const ShapeDescriptor d = circleDomainDescriptor();
  const std::string text = descriptorToJson(d);
  EXPECT_TRUE(nlohmann::json::parse(text)["uncertainty"][1].is_null());
  const ShapeDescriptor back = descriptorFromJson(text);
  EXPECT_EQ(back.invariants, d.invariants);  // bit for bit
  EXPECT_EQ(back.uncertainty[1], std::numeric_limits<double>::infinity());
  EXPECT_EQ(back.loops[1].role, "concentric");
  EXPECT_EQ(back.loops[2].roundness, 3e-5);
  EXPECT_EQ(descriptorToJson(back), text);

  const auto g = rectangleMesh(1.0, 0.7, 6, 4);
  const std::string dir = test::scratchDir("shape_json");
  writeObj(dir + "/r.obj", g.V, g.F);
  const ShapeDescriptor q = describeFile(dir + "/r.obj", CornerIds{g.marked[0], g.marked[1], g.marked[2], g.marked[3]}).descriptor;
  const ShapeDescriptor q2 = descriptorFromJson(descriptorToJson(q));
  EXPECT_EQ(q2.invariants, q.invariants);
  EXPECT_EQ(q2.bounds->lo, q.bounds->lo);
  EXPECT_EQ(q2.bounds->hi, q.bounds->hi);
  EXPECT_EQ(q2.corners, q.corners);
}

/// Equal as doubles, NaN (unknown) equal to NaN.
bool sameNumber(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

void expectSameDescriptor(const ShapeDescriptor& a, const ShapeDescriptor& b, const std::string& what) {
  EXPECT_EQ(a.kind, b.kind) << what;
  EXPECT_EQ(a.loopCount, b.loopCount) << what;
  EXPECT_EQ(a.invariants, b.invariants) << what;
  EXPECT_EQ(a.uncertainty, b.uncertainty) << what;
  EXPECT_EQ(a.uncertaintySource, b.uncertaintySource) << what;
  EXPECT_TRUE(sameNumber(a.quality, b.quality)) << what;
  EXPECT_EQ(a.bounds.has_value(), b.bounds.has_value()) << what;
  if (a.bounds && b.bounds) EXPECT_TRUE(a.bounds->lo == b.bounds->lo && a.bounds->hi == b.bounds->hi) << what;
  EXPECT_EQ(a.corners, b.corners) << what;
  ASSERT_EQ(a.loops.size(), b.loops.size()) << what;
  for (std::size_t i = 0; i < a.loops.size(); ++i) {
    const LoopLabel &x = a.loops[i], &y = b.loops[i];
    EXPECT_TRUE(x.minVertex == y.minVertex && x.vertices == y.vertices && x.length == y.length && x.role == y.role &&
                x.roundness == y.roundness)
        << what << " loop " << i;
    EXPECT_TRUE(sameNumber(x.hyperbolicLength, y.hyperbolicLength)) << what << " loop " << i;
    EXPECT_TRUE(sameNumber(x.hyperbolicLengthUncertainty, y.hyperbolicLengthUncertainty)) << what << " loop " << i;
  }
}

TEST(ShapeJson, EveryKindRoundTripsThroughTheCodecAndTheIndexFieldByField) {
  const std::string dir = test::scratchDir("shape_json_kinds");
  const auto rect = rectangleMesh(1.0, 0.6, 8, 5);
  writeObj(dir + "/quadrilateral.obj", rect.V, rect.F);
  const auto frustum = coneFrustumMesh(1.0, 2.0, 1.5, 16);
  writeObj(dir + "/annulus.obj", frustum.V, frustum.F);
  const auto holes = circlePolygonDomainMesh({{0.35, 0.1}, {-0.3, -0.2}}, {0.2, 0.12}, 0.12);
  writeObj(dir + "/circle_domain.obj", holes.V, holes.F);
  const auto torus = torusOfRevolutionMesh(2.0, 0.8, 18, 9);
  writeObj(dir + "/torus.obj", torus.V, torus.F);
  std::vector<IndexEntry> computed = {
      computeIndexEntry(dir + "/quadrilateral.obj",
                        CornerIds{rect.marked[0], rect.marked[1], rect.marked[2], rect.marked[3]}),
      computeIndexEntry(dir + "/annulus.obj"), computeIndexEntry(dir + "/circle_domain.obj"),
      computeIndexEntry(dir + "/torus.obj")};
  const ModuleKind kinds[] = {ModuleKind::Quadrilateral, ModuleKind::Annulus, ModuleKind::CircleDomain,
                              ModuleKind::Torus};
  ShapeIndex index(dir + "/kinds.db");
  for (std::size_t k = 0; k < computed.size(); ++k) {
    const IndexEntry& e = computed[k];
    ASSERT_TRUE(e.ok) << e.path << ": " << e.errorMessage;
    ASSERT_EQ(e.descriptor.kind, kinds[k]) << e.path;
    expectSameDescriptor(descriptorFromJson(descriptorToJson(e.descriptor)), e.descriptor, e.path + " (descriptor)");
    expectSameDescriptor(entryFromJson(entryToJson(e)).descriptor, e.descriptor, e.path + " (entry)");
    const long long id = index.put({e}).at(0);
    expectSameDescriptor(index.entry(id)->descriptor, e.descriptor, e.path + " (index row)");
  }
  // The circle domain carries what the Dask path used to lose: every loop's hyperbolic length and uncertainty.
  const ShapeDescriptor& c = computed[2].descriptor;
  EXPECT_EQ(c.uncertaintySource, "richardson");
  ASSERT_EQ(c.loops.size(), 3u);
  for (const LoopLabel& l : c.loops) {
    EXPECT_GT(l.hyperbolicLength, 0);
    EXPECT_GT(l.hyperbolicLengthUncertainty, 0);
    EXPECT_TRUE(std::isfinite(l.hyperbolicLengthUncertainty));
  }
  const nlohmann::json loop = nlohmann::json::parse(descriptorToJson(c))["labelling"][0];
  EXPECT_EQ(loop["hyperbolic_length"].get<double>(), c.loops[0].hyperbolicLength);
  EXPECT_EQ(loop["hyperbolic_length_uncertainty"].get<double>(), c.loops[0].hyperbolicLengthUncertainty);
}

TEST(ShapeJson, DescriptorsWithoutAnUncertaintySourceReadTheOneTheirUncertaintiesImply) {
  nlohmann::json j = nlohmann::json::parse(descriptorToJson(circleDomainDescriptor()));
  j.erase("uncertainty_source");  // written before the field existed
  EXPECT_EQ(descriptorFromJson(j.dump()).uncertaintySource, "richardson");
  j["uncertainty"] = {nullptr, nullptr, nullptr};
  EXPECT_EQ(descriptorFromJson(j.dump()).uncertaintySource, "none");
}

TEST(ShapeJson, InconsistentOrMalformedDescriptorsAreRefused) {
  nlohmann::json j = nlohmann::json::parse(descriptorToJson(circleDomainDescriptor()));
  auto refused = [](const nlohmann::json& x) { return descriptorFromJson(x.dump()); };
  nlohmann::json noRadius = j;
  noRadius["invariants"][2] = -1.0;  // a radius must be positive
  EXPECT_THROW(refused(noRadius), InvalidRequestError);
  nlohmann::json shortVector = j;
  shortVector["invariants"].erase(2);
  EXPECT_THROW(refused(shortVector), InvalidRequestError);
  nlohmann::json missing = j;
  missing.erase("labelling");
  EXPECT_THROW(refused(missing), InvalidInputError);
  EXPECT_THROW(descriptorFromJson("{not json"), InvalidInputError);
}

TEST(ShapeJson, PrepareComputeCommitWritesTheRowsOfAdd) {
  const std::string dir = test::scratchDir("shape_json_commit");
  std::vector<std::string> paths;
  for (int k = 0; k < 3; ++k) {
    const auto g = rectangleMesh(1.0, 0.5 + 0.25 * k, 6, 4 + 2 * k);
    paths.push_back(dir + "/r" + std::to_string(k) + ".obj");
    writeObj(paths.back(), g.V, g.F);
  }
  const auto a = coneFrustumMesh(1.0, 2.0, 1.5, 16);
  paths.push_back(dir + "/a.obj");
  writeObj(paths.back(), a.V, a.F);
  std::ofstream(dir + "/bad.obj") << "v 0 0 0\nf 1 2 3\n";
  paths.push_back(dir + "/bad.obj");
  paths.push_back(dir + "/missing.obj");
  const CornersFile corners = CornersFile::parse("r1.obj\t0,6,34,28\n", "c.tsv");
  IndexAddOptions options;
  options.label = "batch";
  options.cornersFile = &corners;

  ShapeIndex local(dir + "/local.db");
  local.add(paths, options);
  ShapeIndex remote(dir + "/remote.db");
  for (auto it = paths.rbegin(); it != paths.rend(); ++it) {  // another order, as results arrive from a cluster
    const IndexTask task = remote.prepare(*it, options);
    ASSERT_FALSE(task.done);
    EXPECT_EQ(task.readable, it->find("missing") == std::string::npos);
    // Through the JSON a worker sends back.
    const IndexEntry computed = entryFromJson(entryToJson(
        computeIndexEntry(task.entry.path, task.corners, options.refineTolerance, options.maxVertices)));
    const IndexAddOutcome out = remote.commit(task, computed, options);
    const bool bad = it->find("bad") != std::string::npos || it->find("missing") != std::string::npos;
    EXPECT_EQ(out.status, bad ? AddStatus::Failed : AddStatus::Added) << *it;
  }
  auto rows = [](const ShapeIndex& index) {
    std::vector<std::string> out;
    for (IndexEntry e : index.entries()) {
      e.id = -1;
      e.readSeconds = e.solveSeconds = e.totalSeconds = 0;
      e.addedAt.clear();
      out.push_back(entryToJson(e));
    }
    std::sort(out.begin(), out.end());
    return out;
  };
  EXPECT_EQ(rows(remote), rows(local));
  // Already indexed: prepare() says so and nothing is computed; a new label is applied there.
  IndexAddOptions relabel = options;
  relabel.label = "again";
  const IndexTask again = remote.prepare(paths[0], relabel);
  ASSERT_TRUE(again.done);
  EXPECT_EQ(again.done->status, AddStatus::Relabelled);
  EXPECT_EQ(remote.entry(again.done->id)->label, "again");
}

}  // namespace
}  // namespace conformod
