// End-to-end runs of the CLI on the real scans of CONFORMOD_MESH_DIR (data/meshes: disks and annuli).

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fstream>
#include <sstream>

#include "conformod/invariants/annulus.h"
#include "conformod/invariants/quadrilateral.h"
#include "support/surfaces.h"
#include "support/test_support.h"

using namespace conformod;
using conformod::test::meshPath;
using conformod::test::runCli;
using nlohmann::json;

namespace {

struct ManifestRow {
  std::string file;
  int vertices = 0, faces = 0, loops = 0;
};

std::vector<ManifestRow> manifest() {
  std::ifstream in(meshPath("MANIFEST.tsv"));
  std::string line;
  std::getline(in, line);  // header
  std::vector<ManifestRow> rows;
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, '\t')) cols.push_back(c);
    if (cols.size() < 9) continue;
    rows.push_back({cols[1], std::stoi(cols[6]), std::stoi(cols[7]), std::stoi(cols[8])});
  }
  return rows;
}

json moduleJson(const std::vector<std::string>& args) {
  const auto r = runCli(args);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return json::parse(r.out);
}

}  // namespace

TEST(RealScans, EveryDiskAndAnnulusEndToEnd) {
  REQUIRE_MESH_DIR();
  int checked = 0;
  for (const auto& row : manifest()) {
    if (row.loops != 1 && row.loops != 2) continue;
    SCOPED_TRACE(row.file);
    const json j = moduleJson({"module", meshPath(row.file), "--json"});
    EXPECT_EQ(j["input"]["vertices"], row.vertices);
    EXPECT_EQ(j["input"]["faces"], row.faces);
    EXPECT_EQ(j["topology"]["boundary_loops"], row.loops);
    EXPECT_EQ(j["topology"]["genus"], 0);
    EXPECT_EQ(j["method"], row.loops == 1 ? "quadrilateral" : "annulus");
    const double m = j["module"], lo = j["bounds"][0], hi = j["bounds"][1];
    // P1 functions are P2 functions on the same mesh: the P2 (default) bracket lies inside the P1 bracket.
    const json p1 = moduleJson({"module", meshPath(row.file), "--order", "1", "--json"});
    EXPECT_LT(p1["bounds"][0].get<double>(), lo);
    EXPECT_GT(p1["bounds"][1].get<double>(), hi);
    // Corner singularities make real-scan brackets up to a few percent wide at these sizes (the maze ribbon
    // with 3064 boundary vertices and 109 ear triangles is the stress case).
    EXPECT_LT((hi - lo) / m, row.file.find("maze") != std::string::npos ? 0.15 : 0.06);
    for (const char* key : {"read", "solve", "total"}) EXPECT_GE(j["timings_s"][key].get<double>(), 0.0);
    EXPECT_EQ(j["loops"].size(), static_cast<std::size_t>(row.loops));
    ++checked;
  }
  EXPECT_EQ(checked, 8);
}

TEST(RealScans, FaceScanWithUserCornersAndReciprocity) {
  REQUIRE_MESH_DIR();
  const std::string face = meshPath("disk_face_bff.obj");
  const json a = moduleJson({"module", face, "--corners", "610,106,2303,14923", "--json"});
  EXPECT_EQ(a["corners"], json::array({610, 106, 2303, 14923}));
  const double ha = a["module"];
  // The quarter-turned labelling, refined adaptively on its own mesh sequence to 1e-3, must land inside the
  // reciprocal of the coarse bracket (h(p2,p3,p4,p1) = 1/h(p1..p4) for the same surface).
  const json b = moduleJson({"module", face, "--corners", "106,2303,14923,610", "--refine-to", "1e-3", "--json"});
  EXPECT_GE(b["bounds"][0].get<double>(), 1 / a["bounds"][1].get<double>());
  EXPECT_LE(b["bounds"][1].get<double>(), 1 / a["bounds"][0].get<double>());
  EXPECT_LE((b["bounds"][1].get<double>() - b["bounds"][0].get<double>()) / b["module"].get<double>(), 1e-3);
  // A different corner choice on the same surface is a different quadrilateral.
  const json c = moduleJson({"module", face, "--corners", "auto", "--json"});
  EXPECT_GT(std::abs(c["module"].get<double>() - ha), 10 * (a["bounds"][1].get<double>() - a["bounds"][0].get<double>()));
}

TEST(RealScans, InvariantUnderRigidMotionAndReindexing) {
  REQUIRE_MESH_DIR();
  const TriangleMesh mesh = loadTriangleMesh(meshPath("disk_chinese_lion_choi.obj"));
  const auto s = test::makeSurface(mesh.V, mesh.F);
  const auto corners = autoCorners(s.mesh, *s.conn);
  const double h = computeQuadrilateralModule(s.mesh, *s.conn, corners).module;
  const auto moved = test::makeSurface(test::rigidMotion(mesh.V, 4.2), mesh.F);
  EXPECT_NEAR(computeQuadrilateralModule(moved.mesh, *moved.conn, corners).module, h, 1e-9 * h);
  const auto re = test::reindex(mesh.V, mesh.F);
  const auto shuffled = test::makeSurface(re.V, re.F);
  std::array<int, 4> c2{};
  for (int k = 0; k < 4; ++k) c2[k] = re.newId[corners[k]];
  EXPECT_NEAR(computeQuadrilateralModule(shuffled.mesh, *shuffled.conn, c2).module, h, 1e-9 * h);
}

TEST(RealScans, AnnulusScanIndependentOfCut) {
  REQUIRE_MESH_DIR();
  const TriangleMesh mesh = loadTriangleMesh(meshPath("annulus_face_sophie_mouth_choi.obj"));
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  const auto r0 = computeAnnulusModule(mesh, conn);
  const auto& outer = conn.boundaryLoops()[r0.outerLoop];
  AnnulusOptions opt;
  opt.cutStartVertex = outer[outer.size() / 3];
  const auto r1 = computeAnnulusModule(mesh, conn, opt);
  EXPECT_NE(r0.cut, r1.cut);
  EXPECT_NEAR(r1.module, r0.module, 1e-9 * r0.module);
  // The CLI exposes the same choice by input vertex id.
  const json j = moduleJson({"module", meshPath("annulus_face_sophie_mouth_choi.obj"), "--cut-vertex",
                             std::to_string(mesh.inputVertex[outer[outer.size() / 3]]), "--json"});
  EXPECT_NEAR(j["module"].get<double>(), r0.module, 1e-9 * r0.module);
}

TEST(RealScans, RefineToOneInAThousand) {
  REQUIRE_MESH_DIR();
  const std::string face = meshPath("disk_face_dense_gpp.obj");
  const json coarse = moduleJson({"module", face, "--corners", "auto", "--json"});
  const json fine = moduleJson({"module", face, "--corners", "auto", "--refine-to", "1e-3", "--json"});
  const double lo = fine["bounds"][0], hi = fine["bounds"][1], m = fine["module"];
  EXPECT_LE((hi - lo) / m, 1e-3);
  EXPECT_FALSE(fine["refinement"]["limited"].get<bool>());
  EXPECT_GT(fine["refinement"]["vertices"].get<int>(), coarse["input"]["vertices"].get<int>());
  // Nested brackets: refinement keeps the surface, so the fine bracket lies within the coarse one.
  EXPECT_GE(lo, coarse["bounds"][0].get<double>());
  EXPECT_LE(hi, coarse["bounds"][1].get<double>());
}
