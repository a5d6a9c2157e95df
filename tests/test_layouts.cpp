// Real-world layouts (tests/data/layouts, written by make_layouts.py) and what issue #11 asks of the input path:
// the file's own connectivity is kept (coincident points are distinct unless --weld exact, which never pinches
// a vertex or joins pieces), polygons are triangulated without defects, PLY triangle strips read, the scale of
// the coordinates does not matter, every error line names its file, text from files stays valid UTF-8, and a
// flag that does not apply is refused. The reference surface is the 2 x 1 rectangle (exact module 0.5).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/triangle_mesh.h"
#include "support/test_support.h"

namespace conformod::test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string layout(const std::string& f) { return testDataPath("layouts/" + f); }
std::string bad(const std::string& f) { return testDataPath("bad/" + f); }

json run(const std::vector<std::string>& args, std::string* err = nullptr) {
  const CliResult r = runCli(args);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  if (err) *err = r.err;
  return r.exitCode == 0 ? json::parse(r.out) : json::object();
}

bool contains(const json& list, const std::string& needle) {
  for (const auto& s : list)
    if (s.get<std::string>().find(needle) != std::string::npos) return true;
  return false;
}

/// Exit code, exactly one line on stderr, every needle in it.
void expectError(const std::vector<std::string>& args, int code, const std::vector<std::string>& needles) {
  const CliResult r = runCli(args);
  EXPECT_EQ(r.exitCode, code) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "'" << n << "' not in: " << r.err;
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

TEST(Layouts, EveryExporterLayoutOfTheRectangleGivesTheExactModule) {
  for (const char* f : {"tristrips_ascii.ply", "tristrips_binary.ply", "scanner_binary.ply", "textured_crlf.obj",
                        "noff_one_line.off", "rect_1e-150.obj", "rect_1e150.obj"}) {
    SCOPED_TRACE(f);
    const json j = run({"module", layout(f), "--corners", "0,4,14,10", "--json"});
    EXPECT_NEAR(j["module"].get<double>(), 0.5, 1e-9);
    EXPECT_EQ(j["input"]["mesh_vertices"], 15);
    EXPECT_EQ(j["input"]["mesh_triangles"], 16);
  }
}

TEST(Layouts, ScaleOfTheCoordinatesDoesNotMatterAndLengthsStayInFileUnits) {
  const json one = run({"module", bad("rect.obj"), "--corners", "0,4,14,10", "--json"});
  for (const auto& [file, factor] : {std::pair{"rect_1e-150.obj", 1e-150}, std::pair{"rect_1e150.obj", 1e150}}) {
    SCOPED_TRACE(file);
    const json j = run({"module", layout(file), "--corners", "0,4,14,10", "--json"});
    EXPECT_NEAR(j["module"].get<double>(), one["module"].get<double>(), 1e-12);
    EXPECT_NEAR(j["energies"]["f2"].get<double>(), one["energies"]["f2"].get<double>(), 1e-12);
    EXPECT_NEAR(j["loops"][0]["length"].get<double>() / factor, 6.0, 1e-12);
  }
}

TEST(Layouts, BinaryStlWithSolidHeaderIsWeldedToTheRectangle) {
  const json j = run({"info", layout("solid_header_binary.stl"), "--json"});
  EXPECT_EQ(j["input"]["vertices"], 15);
  EXPECT_EQ(j["topology"]["class"], "disk");
  EXPECT_NEAR(j["loops"][0]["length"].get<double>(), 6.0, 1e-6);  // float32 coordinates
  EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
}

TEST(Layouts, CoincidentVerticesOfASlitAreKeptUnlessWeldExact) {
  // As stored: the rectangle slit from its left side to the centre (16 boundary vertices), a different disk.
  std::string err;
  const json kept = run({"module", layout("slit.obj"), "--corners", "0,4,14,10", "--json"}, &err);
  EXPECT_EQ(kept["loops"][0]["vertices"], 16);
  EXPECT_GT(std::abs(kept["module"].get<double>() - 0.5), 0.1);
  EXPECT_TRUE(contains(kept["warnings"], "2 vertices are exact duplicates")) << kept["warnings"];
  const json welded = run({"module", layout("slit.obj"), "--corners", "0,4,14,10", "--weld", "exact", "--json"});
  EXPECT_NEAR(welded["module"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(welded["loops"][0]["vertices"], 12);
  EXPECT_TRUE(contains(welded["warnings"], "merged 2 exactly duplicated vertices")) << welded["warnings"];
}

TEST(Layouts, TouchingBoundaryPointIsNeverPinched) {
  // A ring of 7 cells whose ends touch at one point stored twice: a disk as stored; merging would pinch it.
  const json kept = run({"module", layout("notch.obj"), "--json"});
  EXPECT_EQ(kept["topology"]["class"], "disk");
  const json welded = run({"module", layout("notch.obj"), "--weld", "exact", "--json"});
  EXPECT_EQ(welded["topology"]["class"], "disk");
  EXPECT_EQ(welded["module"], kept["module"]);
  EXPECT_TRUE(contains(welded["warnings"], "kept 1 exactly coincident vertex apart (16)")) << welded["warnings"];
}

TEST(Layouts, TwoPiecesTouchingAlongCoincidentPointsStayTwo) {
  expectError({"module", layout("two_touching_disks.obj")}, 4, {"two_touching_disks.obj", "2 connected components"});
  expectError({"module", layout("two_touching_disks.obj"), "--weld", "exact"}, 4, {"2 connected components"});
  const json info = run({"info", layout("two_touching_disks.obj"), "--weld", "exact", "--json"});
  EXPECT_TRUE(contains(info["warnings"], "join two components")) << info["warnings"];
  // STL has no indices: its coincident corners are all it says, so the pieces are one rectangle.
  const json stl = run({"info", layout("two_touching_disks.stl"), "--json"});
  EXPECT_EQ(stl["topology"]["class"], "disk");
  EXPECT_EQ(stl["input"]["vertices"], 15);
}

TEST(Layouts, QuadsSharingTwoEdgesAreTriangulatedWithoutDuplicates) {
  // The fan of the dart would repeat the square's triangle (0, 1, 2); the chosen diagonals give the surface of
  // the clean triangle file.
  const json quads = run({"module", layout("quads_sharing_two_edges.obj"), "--corners", "0,3,2,4", "--json"});
  const json clean =
      run({"module", layout("quads_sharing_two_edges_triangles.obj"), "--corners", "0,3,2,4", "--json"});
  EXPECT_NEAR(quads["module"].get<double>(), clean["module"].get<double>(), 1e-12);
  EXPECT_GT(std::abs(clean["module"].get<double>() - 1.0), 1e-3);  // not a symmetric configuration
  EXPECT_TRUE(contains(quads["warnings"], "triangulated 2 polygons")) << quads["warnings"];
}

TEST(Layouts, DegenerateHugePolygonGivesABoundedMessage) {
  const std::string path = scratchDir("layouts") + "/collinear.obj";
  std::string s, f = "f";
  for (int i = 0; i < 20000; ++i) s += "v " + std::to_string(i) + " 0 0\n", f += " " + std::to_string(i + 1);
  spit(path, s + f + "\n");
  const CliResult r = runCli({"info", path});
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_LT(r.err.size(), 400u) << r.err;
  EXPECT_NE(r.err.find("and 19992 more"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("zero area"), std::string::npos) << r.err;
}

TEST(Layouts, TriangleStripsKeepOneOrientationAndSkipTurns) {
  // Strip 0 1 2 3 4 with a repeated index (a turn): triangles (0,1,2), (2,1,3), (2,3,4); the turn adds nothing.
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n"
      "0 0 0\n0 1 0\n1 0 0\n1 1 0\n2 0 0\n6 0 1 2 3 4 4\n";
  const PolygonSoup soup = readPolygonSoupFromBytes(ply, ".ply", "strip");
  ASSERT_EQ(soup.nPolygons(), 3u);
  const std::vector<std::vector<int>> expected = {{0, 1, 2}, {2, 1, 3}, {2, 3, 4}};
  for (std::size_t f = 0; f < 3; ++f) {
    const auto p = soup.polygon(f);
    EXPECT_EQ(std::vector<int>(p.begin(), p.end()), expected[f]);
  }
  const TriangleMesh m = cleanPolygonSoup(soup);
  EXPECT_TRUE(m.repairs.empty());  // already consistently oriented: nothing flipped
}

TEST(Layouts, NOffDimensionOnTheKeywordLineOrItsOwn) {
  // Geomview's OFF spec puts nOFF's dimension on a line of its own; writers also put it after the keyword.
  const std::string body = "0 0 0\n2 0 0\n2 1 0\n0 1 0\n4 0 1 2 3\n";
  for (const std::string& header : {"nOFF 3 4 1 0\n", "nOFF\n3\n4 1 0\n", "nOFF\n3 4 1 0\n", "nOFF 3\n4 1 0\n"}) {
    SCOPED_TRACE(header);
    const PolygonSoup soup = readPolygonSoupFromBytes(header + body, ".off", "square.off");
    ASSERT_EQ(soup.points.rows(), 4);
    EXPECT_EQ(soup.points(2, 0), 2);
    ASSERT_EQ(soup.nPolygons(), 1u);
    EXPECT_EQ(soup.polygon(0).size(), 4u);
  }
  EXPECT_THROW(readPolygonSoupFromBytes("nOFF\n4\n4 1 0\n" + body, ".off", "square.off"), InvalidInputError);
}

// ---- every error line names the file, for every exit code --------------------------------------------------

TEST(ErrorsNameTheFile, ForEveryExitCode) {
  expectError({"module", bad("nonmanifold_edge.obj")}, 3, {bad("nonmanifold_edge.obj") + ": non-manifold edge"});
  expectError({"info", bad("bowtie.obj")}, 3, {bad("bowtie.obj") + ": vertex 0"});
  expectError({"module", bad("two_components.obj")}, 4, {bad("two_components.obj") + ": "});
  expectError({"module", bad("rect.obj"), "--corners", "0,4,14,7"}, 4, {bad("rect.obj") + ": ", "vertex 7"});
  expectError({"module", bad("annulus.obj"), "--corners", "0,1,2,3"}, 4, {bad("annulus.obj") + ": "});
  expectError({"render", bad("tetrahedron.obj"), "--png", scratchDir("err") + "/t.png"}, 4,
              {bad("tetrahedron.obj") + ": "});
  const std::string out = scratchDir("err") + "/no/such/dir/map.obj";
  expectError({"module", bad("rect.obj"), "--map", out}, 3, {out});
}

TEST(ErrorsNameTheFile, NumericalFailure) {
  // A tolerance below what double precision can reach: the flow stops with exit 5 (on any mesh; 1.3K vertices here,
  // not the default 8.6K: the same failure in 1/7 of the time).
  const std::string dir = scratchDir("err");
  ASSERT_EQ(runCli({"generate", "circle-domain", dir + "/cd.obj", "--holes", "0.4,0,0.15,-0.4,0,0.15", "--max-edge",
                    "0.08"}).exitCode, 0);
  expectError({"module", dir + "/cd.obj", "--curvature-tolerance", "1e-300"}, 5, {dir + "/cd.obj: "});
}

TEST(ErrorsNameTheFile, LibraryLoadAddsThePath) {
  try {
    loadTriangleMesh(bad("moebius.obj"));
    FAIL() << "no exception";
  } catch (const InvalidInputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(bad("moebius.obj") + ": ", 0), 0u) << e.what();
  }
}

// ---- text from files and file names stay valid UTF-8 --------------------------------------------------------

TEST(Utf8, BadBytesInAnElementNameDoNotPoisonJsonOrTheIndex) {
  const std::string dir = scratchDir("utf8");
  const std::string path = dir + "/bad_name.ply";
  spit(path, "ply\nformat ascii 1.0\nelement vert\xff\xfe 3\nproperty float x\nelement face 0\n"
             "property list uchar int vertex_indices\nend_header\n1\n2\n3\n");
  expectError({"info", path}, 3, {"bad_name.ply"});
  const std::string db = dir + "/index.db";
  fs::remove(db);
  const json added = run({"index", "add", db, path, bad("rect.obj"), "--json"});
  EXPECT_EQ(added["failed"], 1);
  const json listed = run({"index", "list", db, "--json"});
  EXPECT_EQ(listed["entries"].size(), 2u);
}

TEST(Utf8, NonUtf8FileNameIsWrittenWithReplacement) {
  const std::string path = scratchDir("utf8") + "/rect\xff.obj";
  fs::copy_file(bad("rect.obj"), path, fs::copy_options::overwrite_existing);
  const json info = run({"info", path, "--json"});
  EXPECT_NE(info["input"]["path"].get<std::string>().find("rect\xEF\xBF\xBD.obj"), std::string::npos);
  const json module = run({"module", path, "--corners", "0,4,14,10", "--json"});
  EXPECT_NEAR(module["module"].get<double>(), 0.5, 1e-9);
  // The index too: its JSON (add, list) replaces the bytes, and the stored path stays the file's own.
  const std::string db = (fs::path(path).parent_path() / "names.db").string();
  fs::remove(db);
  const json added = run({"index", "add", db, path, "--json"});
  EXPECT_EQ(added["added"], 1);
  EXPECT_NE(added["files"][0]["path"].get<std::string>().find("rect\xEF\xBF\xBD.obj"), std::string::npos);
  const json listed = run({"index", "list", db, "--json"});
  ASSERT_EQ(listed["entries"].size(), 1u);
  EXPECT_EQ(listed["entries"][0]["status"], "ok");
  EXPECT_EQ(validUtf8("a\xff\xc3\xa9\xe2\x82"), "a\xEF\xBF\xBD\xc3\xa9\xEF\xBF\xBD\xEF\xBF\xBD");
}

// ---- no flag does nothing ------------------------------------------------------------------------------------

TEST(Flags, FlagsThatDoNotApplyAreRefused) {
  expectError({"module", bad("rect.obj"), "--cut-vertex", "0"}, 4, {"rect.obj", "--cut-vertex", "disk"});
  expectError({"module", bad("rect.obj"), "--curvature-tolerance", "1e-8"}, 4, {"--curvature-tolerance", "disk"});
  expectError({"module", bad("annulus.obj"), "--curvature-tolerance", "1e-8"}, 4, {"annulus"});
  expectError({"module", bad("rect.obj"), "--max-vertices", "100"}, 4, {"--max-vertices", "--refine-to"});
  expectError({"module", bad("rect.obj"), "--outer-vertex", "0"}, 4, {"--outer-vertex"});
  expectError({"module", bad("rect.obj"), "--weld", "fuzzy"}, 2, {"--weld"});
  const std::string dir = scratchDir("flags");
  ASSERT_EQ(runCli({"generate", "circle-domain", dir + "/cd.obj", "--holes", "0.4,0,0.15,-0.4,0,0.15"}).exitCode, 0);
  expectError({"module", dir + "/cd.obj", "--cut-vertex", "0"}, 4, {"--cut-vertex", "circle domain"});
  expectError({"module", dir + "/cd.obj", "--refine-to", "0.01"}, 4, {"--refine-to", "circle domain"});
}

}  // namespace
}  // namespace conformod::test
