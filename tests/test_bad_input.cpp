// Bad input: every broken file or request ends with one line on stderr naming the problem, a documented exit
// code (2 usage, 3 unreadable or invalid file, 4 unsupported topology or invalid request), nothing on stdout and
// no output file; safe repairs are applied, reported, and leave the answer exact.
//
// The corpus is tests/data/bad (written by tests/data/bad/make_corpus.py). Its reference surface is a 2 x 1
// rectangle on a 4 x 2 grid: 15 vertices, id = 5 j + i at (0.5 i, 0.5 j), corners 0, 4, 14, 10, whose
// quadrilateral module is exactly h / w = 0.5 (piecewise-linear harmonic functions reproduce the linear
// solutions exactly, so only rounding separates the result from 0.5).

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <new>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

#include "conformod/errors.h"
#include "conformod/mesh/triangle_mesh.h"
#include "support/test_support.h"

// ---- largest single allocation, to check that absurd headers are refused before allocating ----------------
namespace {
std::atomic<std::size_t> largestAllocation{0};
void* allocate(std::size_t n) {
  std::size_t seen = largestAllocation.load(std::memory_order_relaxed);
  while (n > seen && !largestAllocation.compare_exchange_weak(seen, n, std::memory_order_relaxed)) {
  }
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
}  // namespace
void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
// The nothrow forms too (std::stable_sort's temporary buffer uses them): every form frees through the same free().
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return allocate(n);
  } catch (const std::bad_alloc&) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace conformod::test {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

std::string bad(const std::string& file) { return testDataPath("bad/" + file); }

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& bytes) {
  fs::remove(path);  // a new file, not a truncated one: ext4 flushes truncated files on close (slow)
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// A failed run as documented: the exit code, one line on stderr containing every needle, nothing on stdout.
void expectFailure(const CliResult& r, int exitCode, const std::vector<std::string>& needles) {
  EXPECT_EQ(r.exitCode, exitCode) << "stderr: " << r.err;
  EXPECT_EQ(r.out, "");
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr must be one line: " << r.err;
  EXPECT_TRUE(!r.err.empty() && r.err.back() == '\n') << r.err;
  for (const auto& n : needles) EXPECT_NE(r.err.find(n), std::string::npos) << "'" << n << "' not in: " << r.err;
}

/// Runs `module FILE --map .. --uv .. ARGS` and checks the failure and that no output (nor temp file) exists.
void expectModuleFailure(const std::string& file, const std::vector<std::string>& args, int exitCode,
                         const std::vector<std::string>& needles) {
  const std::string dir = scratchDir("out");
  std::vector<std::string> all = {"module", file, "--map", dir + "/map.obj", "--uv", dir + "/uv.obj"};
  all.insert(all.end(), args.begin(), args.end());
  expectFailure(runCli(all), exitCode, needles);
  EXPECT_TRUE(fs::is_empty(dir)) << "output left behind in " << dir;
}

json moduleJson(const std::string& file, const std::string& corners, std::string* err = nullptr) {
  const CliResult r = runCli({"module", file, "--corners", corners, "--json"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  if (err) *err = r.err;
  return r.exitCode == 0 ? json::parse(r.out) : json::object();
}

json infoJson(const std::string& file) {
  const CliResult r = runCli({"info", file, "--json"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err, "");
  return r.exitCode == 0 ? json::parse(r.out) : json::object();
}

bool contains(const json& list, const std::string& needle) {
  for (const auto& s : list)
    if (s.get<std::string>().find(needle) != std::string::npos) return true;
  return false;
}

// ---- files that cannot be used: exit 3 (info and module), or exit 4 (module) for unsupported topology ------

struct FileCase {
  std::string name;
  std::string file;
  int infoExit;    ///< 0: info describes the mesh; 3: the file itself is refused
  int moduleExit;  ///< 3 or 4
  std::vector<std::string> needles;
};

std::ostream& operator<<(std::ostream& os, const FileCase& c) { return os << c.file; }

const std::vector<FileCase> kFileCases = {
    {"Empty", "empty.obj", 3, 3, {"file is empty"}},
    {"CommentsOnly", "comments_only.obj", 3, 3, {"no vertices"}},
    {"VerticesButNoFaces", "no_faces.obj", 3, 3, {"no faces"}},
    {"UnknownExtension", "rect.xyz", 3, 3, {"unsupported file extension '.xyz'"}},
    {"MissingFile", "does_not_exist.obj", 3, 3, {"does_not_exist.obj", "no such file"}},
    {"TruncatedObj", "truncated.obj", 3, 3, {"line 25", "face has 1 vertex"}},
    {"TruncatedOff", "truncated.off", 3, 3, {"9 of 16 faces", "truncated"}},
    {"TruncatedAsciiPly", "truncated_ascii.ply", 3, 3, {"face 4", "truncated"}},
    {"TruncatedBinaryPly", "truncated_binary.ply", 3, 3, {"face 13", "truncated"}},
    {"TruncatedAsciiStl", "truncated_ascii.stl", 3, 3, {"line 65", "truncated"}},
    {"TruncatedBinaryStl", "truncated_binary.stl", 3, 3, {"16 triangles", "601 bytes", "truncated"}},
    {"GarbageObj", "garbage.obj", 3, 3, {"line 1", "not an OBJ file"}},
    {"GarbageOff", "garbage.off", 3, 3, {"not an OFF file"}},
    {"GarbagePly", "garbage.ply", 3, 3, {"not a PLY file"}},
    {"GarbageStl", "garbage.stl", 3, 3, {"binary STL header claims", "2048 bytes"}},
    {"OffHeaderAbsurdCounts", "huge_counts.off", 3, 3, {"1000000000 vertices", "truncated or corrupt"}},
    {"BinaryStlAbsurdCount", "huge_counts_binary.stl", 3, 3, {"1000000000 triangles", "184 bytes"}},
    {"PlyHeaderAbsurdVertexCount", "huge_vertices.ply", 3, 3, {"1000000000 'vertex'", "truncated or corrupt"}},
    {"AsciiPlyHeaderAbsurdVertexCount", "huge_vertices_ascii.ply", 3, 3, {"1000000000 'vertex'"}},
    {"PlyAbsurdFaceListLength", "huge_face_list.ply", 3, 3, {"face 0", "2147483647"}},
    {"AsciiPlyAbsurdFaceListLength", "huge_face_list_ascii.ply", 3, 3, {"face 0", "99999999999999999"}},
    {"NanObj", "nan.obj", 3, 3, {"vertex 7", "NaN"}},
    {"NanOff", "nan.off", 3, 3, {"vertex 7", "NaN"}},
    {"InfObj", "inf.obj", 3, 3, {"vertex 3", "Inf"}},
    {"NanBinaryPly", "nan_binary.ply", 3, 3, {"vertex 7", "NaN"}},
    {"NanBinaryStl", "nan_binary.stl", 3, 3, {"triangle 3", "NaN"}},
    {"ObjIndexOutOfRange", "index_out_of_range.obj", 3, 3, {"line 31", "face index 99", "out of range"}},
    {"OffIndexOutOfRange", "index_out_of_range.off", 3, 3, {"face 15", "vertex 98"}},
    {"PlyIndexOutOfRange", "index_out_of_range.ply", 3, 3, {"face 15", "vertex 98"}},
    {"ObjRelativeIndexBeforeFirstVertex", "index_negative_out_of_range.obj", 3, 3, {"line 31", "-99"}},
    {"ObjIndexZero", "index_zero.obj", 3, 3, {"line 31", "face index 0"}},
    {"TwoVertexFace", "two_vertex_face.obj", 3, 3, {"line 31", "2 vertices"}},
    {"DegenerateFace", "degenerate_face.obj", 3, 3, {"face 16", "0, 15, 1", "degenerate"}},
    {"FaceRepeatsVertex", "repeated_vertex_face.obj", 3, 3, {"face 15", "degenerate", "vertex 1 twice"}},
    {"FaceUsesVertexAndItsDuplicate", "face_with_its_duplicate.obj", 3, 3, {"face 15", "degenerate", "duplicate 15"}},
    {"NonManifoldEdge", "nonmanifold_edge.obj", 3, 3, {"non-manifold edge (0, 6)", "3 faces"}},
    {"DuplicateFace", "duplicate_face.obj", 3, 3, {"faces 5 and 16", "duplicate face"}},
    {"NonManifoldVertexBowtie", "bowtie.obj", 3, 3, {"vertex 0", "non-manifold"}},
    {"NonManifoldVertexPinchedClosed", "pinched_tetrahedra.obj", 3, 3, {"vertex 0", "non-manifold"}},
    {"MoebiusStrip", "moebius.obj", 3, 3, {"not orientable"}},
    {"ClosedTetrahedron", "tetrahedron.obj", 0, 4, {"closed genus-0 surface has no conformal modulus", "sphere"}},
    {"ClosedTetrahedronOff", "tetrahedron.off", 0, 4, {"closed genus-0 surface has no conformal modulus", "sphere"}},
    {"TwoComponents", "two_components.obj", 0, 4, {"2 connected components"}},
};

class BadFile : public ::testing::TestWithParam<FileCase> {};

TEST_P(BadFile, RefusedWithOneLineAndNoOutput) {
  const FileCase& c = GetParam();
  const std::string path = bad(c.file);
  if (c.file != "does_not_exist.obj") ASSERT_TRUE(fs::exists(path)) << path;
  const CliResult info = runCli({"info", path});
  if (c.infoExit == 0) {
    EXPECT_EQ(info.exitCode, 0) << info.err;
    EXPECT_EQ(info.err, "");
    EXPECT_NE(info.out, "");
  } else {
    expectFailure(info, c.infoExit, c.needles);
  }
  // --json must not change how a failure is reported.
  const std::vector<std::string> args = c.moduleExit == 3 ? std::vector<std::string>{"--corners", "auto", "--json"}
                                                          : std::vector<std::string>{};
  expectModuleFailure(path, args, c.moduleExit, c.needles);
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadFile, ::testing::ValuesIn(kFileCases),
                         [](const ::testing::TestParamInfo<FileCase>& i) { return i.param.name; });

TEST(BadInput, DirectoryInsteadOfFile) {
  const std::string dir = scratchDir("in") + "/mesh.obj";
  fs::create_directories(dir);
  expectFailure(runCli({"info", dir}), 3, {"mesh.obj", "is a directory"});
  expectModuleFailure(dir, {}, 3, {"is a directory"});
}

TEST(BadInput, FifoIsRefusedWithoutBlocking) {
  // Opening a FIFO for reading would wait for a writer forever: it must be refused at once.
  const std::string path = scratchDir("in") + "/pipe.obj";
  fs::remove(path);
  ASSERT_EQ(mkfifo(path.c_str(), 0644), 0);
  expectFailure(runCli({"info", path}), 3, {"pipe.obj", "not a regular file"});
  EXPECT_THROW(conformod::loadTriangleMesh(path), conformod::InvalidInputError);
}

TEST(BadInput, NoExtension) {
  const std::string path = scratchDir("in") + "/rect";
  fs::copy_file(bad("rect.obj"), path);
  expectFailure(runCli({"info", path}), 3, {"unsupported file extension ''"});
}

TEST(BadInput, ExtensionIsCaseInsensitive) {
  const std::string path = scratchDir("in") + "/RECT.OBJ";
  fs::copy_file(bad("rect.obj"), path);
  EXPECT_NEAR(moduleJson(path, "0,4,14,10")["module"].get<double>(), 0.5, 1e-9);
}

TEST(BadInput, UnreadableFile) {
  const std::string path = scratchDir("in") + "/locked.obj";
  fs::copy_file(bad("rect.obj"), path);
  fs::permissions(path, fs::perms::none);
  const CliResult r = runCliWithoutPermissionOverride({"info", path});
  ASSERT_NE(r.exitCode, 126) << "could not drop CAP_DAC_OVERRIDE for the child";
  expectFailure(r, 3, {"cannot open for reading"});
}

TEST(BadInput, TopologyIsStillDescribedByInfo) {
  EXPECT_EQ(infoJson(bad("tetrahedron.obj"))["topology"]["class"], "closed");
  const json torus = infoJson(bad("torus_with_hole.obj"));
  EXPECT_EQ(torus["topology"]["genus"], 1);
  EXPECT_EQ(torus["topology"]["boundary_loops"], 1);
  EXPECT_EQ(infoJson(bad("two_components.obj"))["topology"]["components"], 2);
}

TEST(BadInput, TorusWithHoleIsNoLongerRefused) {
  // A bordered genus-1 surface gets the period matrix of its Schottky double (docs/period-matrices.md).
  const CliResult r = runCli({"module", bad("torus_with_hole.obj"), "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["method"], "period_matrix");
  EXPECT_EQ(j["class_key"], "genus1/1");
  EXPECT_EQ(j["double"]["genus"], 2);
}

// ---- invalid requests on a valid mesh ---------------------------------------------------------------------

struct RequestCase {
  std::string name;
  std::string file;
  std::vector<std::string> args;
  int exitCode;
  std::vector<std::string> needles;
};

std::ostream& operator<<(std::ostream& os, const RequestCase& c) {
  os << c.file;
  for (const auto& a : c.args) os << ' ' << a;
  return os;
}

const std::vector<RequestCase> kRequestCases = {
    {"CornerNotOnBoundary", "rect.obj", {"--corners", "0,4,14,7"}, 4, {"vertex 7", "not a boundary vertex"}},
    {"CornerRepeated", "rect.obj", {"--corners", "0,4,4,10"}, 4, {"same vertex (4)"}},
    {"CornerOutOfRange", "rect.obj", {"--corners", "0,4,14,999"}, 4, {"vertex 999 does not exist"}},
    {"CornerNegative", "rect.obj", {"--corners", "-1,4,14,10"}, 2, {"'-1' is not a vertex id"}},
    {"CornersNotInCyclicOrder", "rect.obj", {"--corners", "0,14,4,10"}, 4, {"cyclic order"}},
    {"CornerIsADroppedVertex", "unreferenced_vertices.obj", {"--corners", "0,6,16,12"}, 4,
     {"vertex 0", "not used by any face"}},
    {"CornersOnAnAnnulus", "annulus.obj", {"--corners", "0,1,2,3"}, 4, {"disks only", "annulus"}},
    {"ThreeCorners", "rect.obj", {"--corners", "0,4,14"}, 2, {"exactly four"}},
    {"FiveCorners", "rect.obj", {"--corners", "0,4,14,10,3"}, 2, {"exactly four"}},
    {"CornerNotAnInteger", "rect.obj", {"--corners", "a,b,c,d"}, 2, {"'a' is not a vertex id"}},
    {"CornerNotAnInteger2", "rect.obj", {"--corners", "0,4,14,10.5"}, 2, {"'10.5' is not a vertex id"}},
    {"CornersWithoutValue", "rect.obj", {"--corners"}, 2, {"--corners"}},
    {"UnknownFlag", "rect.obj", {"--frobnicate"}, 2, {"--frobnicate"}},
    {"NegativeRefineTolerance", "rect.obj", {"--refine-to", "-1"}, 2, {"--refine-to"}},
    {"NonNumericRefineTolerance", "rect.obj", {"--refine-to", "abc"}, 2, {"--refine-to"}},
};

class BadRequest : public ::testing::TestWithParam<RequestCase> {};

TEST_P(BadRequest, RefusedWithOneLineAndNoOutput) {
  const RequestCase& c = GetParam();
  expectModuleFailure(bad(c.file), c.args, c.exitCode, c.needles);
}

INSTANTIATE_TEST_SUITE_P(Requests, BadRequest, ::testing::ValuesIn(kRequestCases),
                         [](const ::testing::TestParamInfo<RequestCase>& i) { return i.param.name; });

TEST(BadUsage, MissingArgumentsAndSubcommand) {
  expectFailure(runCli({"module"}), 2, {"MESH"});
  expectFailure(runCli({"info"}), 2, {"MESH"});
  expectFailure(runCli({}), 2, {"subcommand"});
  expectFailure(runCli({"frobnicate", bad("rect.obj")}), 2, {"subcommand"});
  expectFailure(runCli({"info", bad("rect.obj"), "extra"}), 2, {"extra"});
}

TEST(BadUsage, UnwritableOutputLeavesNothing) {
  const std::string dir = scratchDir("out");
  expectFailure(runCli({"module", bad("rect.obj"), "--map", dir + "/no/such/dir/map.obj"}), 3,
                {"cannot open for writing"});
  EXPECT_TRUE(fs::is_empty(dir));
}

// ---- every format reads the same surface ------------------------------------------------------------------

TEST(GoodInput, EveryFormatGivesTheExactModule) {
  for (const char* file : {"rect.obj", "rect.off", "rect_binary.off", "rect_colours.off", "rect_ascii.ply",
                           "rect_binary_le.ply", "rect_binary_be.ply", "rect_extra_properties.ply"}) {
    SCOPED_TRACE(file);
    std::string err;
    const json j = moduleJson(bad(file), "0,4,14,10", &err);
    EXPECT_NEAR(j["module"].get<double>(), 0.5, 1e-9);
    EXPECT_EQ(j["corners"], json({0, 4, 14, 10}));
    EXPECT_TRUE(j["warnings"].empty()) << j["warnings"];
    EXPECT_EQ(err, "");
    EXPECT_EQ(j["input"]["vertices"], 15);
    EXPECT_EQ(j["input"]["faces"], 16);
  }
}

TEST(GoodInput, StlPointsAreWeldedInOrderOfFirstAppearance) {
  // 48 triangle corners weld to the 15 grid points; STL ids are positions in the welded list:
  // (0,0) -> 0, (2,0) -> 8, (2,1) -> 14, (0,1) -> 10 (see make_corpus.py).
  for (const char* file : {"rect_ascii.stl", "rect_binary.stl", "rect_binary_solid_header.stl"}) {
    SCOPED_TRACE(file);
    const json info = infoJson(bad(file));
    EXPECT_EQ(info["input"]["vertices"], 15);
    EXPECT_EQ(info["input"]["faces"], 16);
    EXPECT_TRUE(info["repairs"].empty()) << info["repairs"];
    const json j = moduleJson(bad(file), "0,8,14,10");
    EXPECT_NEAR(j["module"].get<double>(), 0.5, 1e-9);
  }
}

TEST(GoodInput, BinaryStlWithAutoCorners) {
  // A square: equal arc-length corners from the smallest id land on the four geometric corners.
  const json square = moduleJson(bad("square_binary.stl"), "auto");
  EXPECT_NEAR(square["module"].get<double>(), 1.0, 1e-9);
  std::vector<int> corners = square["corners"].get<std::vector<int>>();
  EXPECT_EQ(corners[0], 0);
  EXPECT_EQ(corners[2], 8);
  std::sort(corners.begin(), corners.end());
  EXPECT_EQ(corners, std::vector<int>({0, 4, 6, 8}));
  // The 2 x 1 rectangle: auto corners are not the geometric ones, but they are the same points as in the
  // OBJ file (ids differ), so the module must agree to rounding.
  const json stl = moduleJson(bad("rect_binary.stl"), "auto");
  const json obj = moduleJson(bad("rect.obj"), "auto");
  EXPECT_NEAR(stl["module"].get<double>(), obj["module"].get<double>(), 1e-12);
  EXPECT_GT(std::abs(obj["module"].get<double>() - 0.5), 1e-3);  // really a different quadrilateral
}

// ---- safe repairs: applied, reported, and the answer stays exact ------------------------------------------

void expectRepaired(const std::string& file, const std::string& corners, const std::string& repair,
                    const std::vector<int>& reportedCorners) {
  SCOPED_TRACE(file);
  EXPECT_TRUE(contains(infoJson(bad(file))["repairs"], repair));
  const std::string dir = scratchDir("out");
  const CliResult r = runCli({"module", bad(file), "--corners", corners, "--json", "--map", dir + "/map.obj", "--uv",
                              dir + "/uv.obj"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["module"].get<double>(), 0.5, 1e-9);
  EXPECT_TRUE(contains(j["warnings"], "repaired: " + repair)) << j["warnings"];
  EXPECT_EQ(j["corners"], json(reportedCorners));
  // The uv file keeps the input numbering: one v and one vt per input vertex.
  const std::string uv = slurp(dir + "/uv.obj");
  std::istringstream lines(uv);
  std::string line;
  int nv = 0, nvt = 0;
  while (std::getline(lines, line)) {
    nv += line.rfind("v ", 0) == 0;
    nvt += line.rfind("vt ", 0) == 0;
  }
  EXPECT_EQ(nv, j["input"]["vertices"].get<int>());
  EXPECT_EQ(nvt, nv);
  EXPECT_TRUE(fs::exists(dir + "/map.obj"));
}

TEST(Repair, UnreferencedVerticesAreDroppedAndIdsKept) {
  // Input ids 0 and 1 are unused, so the corners are 2, 6, 16, 12 in the file's numbering.
  expectRepaired("unreferenced_vertices.obj", "2,6,16,12", "dropped 2 unreferenced vertices", {2, 6, 16, 12});
}

TEST(Repair, ExactDuplicatesAreMergedOnlyWithWeldExact) {
  // The file's faces use copies of vertices 2 and 14 so that, as the file connects them, two boundary loops
  // touch at vertex 2: refused (the file's own topology), with the hint; --weld exact merges the copies.
  expectFailure(runCli({"info", bad("duplicate_vertices.obj")}), 3,
                {"duplicate_vertices.obj", "vertex 2 is non-manifold", "--weld exact"});
  const CliResult r = runCli({"module", bad("duplicate_vertices.obj"), "--corners", "0,4,15,10", "--weld", "exact",
                              "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json j = json::parse(r.out);
  // Vertex 15 is a copy of corner 14: either id names that corner, reported as the smallest.
  EXPECT_NEAR(j["module"].get<double>(), 0.5, 1e-9);
  EXPECT_TRUE(contains(j["warnings"], "repaired: merged 2 exactly duplicated vertices")) << j["warnings"];
  EXPECT_EQ(j["corners"], json({0, 4, 14, 10}));
}

TEST(Repair, InconsistentOrientationIsFixed) {
  expectRepaired("flipped_faces.obj", "0,4,14,10", "flipped 2 faces", {0, 4, 14, 10});
}

TEST(Repair, PolygonsAreTriangulated) {
  expectRepaired("quads.obj", "0,4,14,10", "triangulated 8 polygons", {0, 4, 14, 10});
  expectRepaired("quads.off", "0,4,14,10", "triangulated 8 polygons", {0, 4, 14, 10});
}

TEST(GoodInput, RelativeObjIndicesAreLegal) {
  const json j = moduleJson(bad("negative_indices.obj"), "0,4,14,10");
  EXPECT_NEAR(j["module"].get<double>(), 0.5, 1e-9);
  EXPECT_TRUE(j["warnings"].empty());
}

TEST(GoodInput, ObjWithSlashesTabsAndCrlf) {
  const json j = moduleJson(bad("slashes_tabs_crlf.obj"), "0,4,14,10");
  EXPECT_NEAR(j["module"].get<double>(), 0.5, 1e-9);
  EXPECT_TRUE(j["warnings"].empty());
}

// ---- the readers never crash, hang or allocate on garbage --------------------------------------------------

TEST(Robustness, AbsurdHeadersAreRefusedBeforeAllocating) {
  for (const char* file : {"huge_counts.off", "huge_counts_binary.stl", "huge_vertices.ply", "huge_vertices_ascii.ply",
                           "huge_face_list.ply", "huge_face_list_ascii.ply", "garbage.obj", "garbage.off", "garbage.ply", "garbage.stl"}) {
    SCOPED_TRACE(file);
    const std::string path = bad(file);
    largestAllocation = 0;
    EXPECT_THROW(readPolygonSoup(path), InvalidInputError);
    EXPECT_LT(largestAllocation.load(), std::size_t{1} << 20);
  }
}

/// Reads a file in-process: a clean mesh or an InvalidInputError with a one-line message; nothing else.
void expectCleanOrRefused(const std::string& path) {
  try {
    const TriangleMesh mesh = loadTriangleMesh(path);
    EXPECT_GT(mesh.F.rows(), 0);
  } catch (const InvalidInputError& e) {
    const std::string what = e.what();
    EXPECT_FALSE(what.empty());
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
}

TEST(Robustness, EveryTruncationAndRandomByteDamageIsHandled) {
  const std::string dir = scratchDir("fuzz");
  std::mt19937 rng(12345);
  for (const char* file : {"rect.obj", "rect.off", "rect_binary.off", "rect_colours.off", "rect_ascii.ply",
                           "rect_binary_le.ply", "rect_binary_be.ply", "rect_extra_properties.ply", "rect_ascii.stl",
                           "rect_binary.stl", "quads.off", "slashes_tabs_crlf.obj"}) {
    SCOPED_TRACE(file);
    const std::string original = slurp(bad(file));
    const std::string path = dir + "/" + file;
    const std::size_t step = original.size() > 1000 ? 7 : 1;
    for (std::size_t n = 1; n < original.size(); n += step) {
      spit(path, original.substr(0, n));
      expectCleanOrRefused(path);
    }
    for (int trial = 0; trial < 150; ++trial) {
      std::string damaged = original;
      const int nDamage = 1 + static_cast<int>(rng() % 4);
      for (int k = 0; k < nDamage; ++k) damaged[rng() % damaged.size()] = static_cast<char>(rng() % 256);
      spit(path, damaged);
      expectCleanOrRefused(path);
    }
  }
}

TEST(Robustness, GarbageWithEveryExtensionThroughTheCli) {
  const std::string dir = scratchDir("garbage");
  std::mt19937 rng(777);
  for (const char* ext : {".obj", ".off", ".ply", ".stl"}) {
    for (const char* head : {"", "v ", "OFF\n", "ply\nformat ascii 1.0\n", "solid x\n"}) {
      std::string bytes = head;
      for (int i = 0; i < 512; ++i) bytes += static_cast<char>(rng() % 256);
      const std::string path = dir + "/g" + ext;
      spit(path, bytes);
      SCOPED_TRACE(std::string(ext) + " starting with '" + head + "'");
      const CliResult r = runCli({"info", path});
      EXPECT_EQ(r.exitCode, 3) << r.err;
      EXPECT_EQ(r.out, "");
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    }
  }
}

}  // namespace
}  // namespace conformod::test
