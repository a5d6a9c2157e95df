// Refusals of computeModule: every message is one line of at most 200 characters; a refused request parameter is
// carried as (field, value, reason), so the CLI names it as its flag and Python as its keyword; a file's errors keep
// their field through rethrowWithContext. Each case is a request or a surface the library must refuse.

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/torus_generators.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/shape/corners_file.h"
#include "conformod/shape/shape_distance.h"
#include "support/test_support.h"

namespace conformod {
namespace {

struct Case {
  std::string name;
  GeneratedSurface surface;
  std::function<void(ModuleRequest&)> request;
  std::string field;  ///< the field the refusal must name ("" for a surface refused whatever the request)
};

Error refusal(const GeneratedSurface& g, const ModuleRequest& request) {
  const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()), &mesh.inputVertex);
  try {
    computeModule(mesh, conn, request);
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "accepted";
  return Error(ErrorKind::Numerical, "");
}

GeneratedSurface twoRectangles() {
  GeneratedSurface a = rectangleMesh(1.0, 0.5, 4, 2);
  const Eigen::Index nV = a.V.rows(), nF = a.F.rows();
  GeneratedSurface both = a;
  both.V.resize(2 * nV, 3);
  both.V << a.V, a.V.rowwise() + Eigen::RowVector3d(5, 0, 0);
  both.F.resize(2 * nF, 3);
  both.F << a.F, a.F.array() + static_cast<int>(nV);
  return both;
}

std::vector<Case> cases() {
  const GeneratedSurface disk = rectangleMesh(1.0, 0.5, 6, 3);
  const GeneratedSurface annulus = coneFrustumMesh(1.0, 2.0, 1.5, 12);
  const GeneratedSurface domain = circlePolygonDomainMesh({{0.4, 0.0}, {-0.4, 0.1}}, {0.2, 0.15}, 0.2);
  const GeneratedSurface torus = torusOfRevolutionMesh(2.0, 0.8, 12, 6);
  GeneratedSurface torusWithHole = torus;
  torusWithHole.F = torus.F.bottomRows(torus.F.rows() - 1);
  const long long far = 100'000'000;
  return {
      {"refine_to negative", disk, [](ModuleRequest& r) { r.refineTolerance = -1; }, "refine_to"},
      {"max_vertices 0", disk, [](ModuleRequest& r) { r.maxVertices = 0; }, "max_vertices"},
      {"order 3", disk, [](ModuleRequest& r) { r.order = 3; }, "order"},
      {"curvature_tolerance 0", disk, [](ModuleRequest& r) { r.curvatureTolerance = 0; }, "curvature_tolerance"},
      {"corner that does not exist", disk, [&](ModuleRequest& r) { r.corners = {{0, 1, 2, far}}; }, "corners"},
      {"cut_vertex on a disk", disk, [](ModuleRequest& r) { r.cutStartVertex = 0; }, "cut_vertex"},
      {"outer_vertex on a disk", disk, [&](ModuleRequest& r) { r.outerVertex = far; }, "outer_vertex"},
      {"axis_vertex on a disk", disk, [](ModuleRequest& r) { r.axisVertex = 0; }, "axis_vertex"},
      {"corners on an annulus", annulus, [](ModuleRequest& r) { r.corners = {{0, 1, 2, 3}}; }, "corners"},
      {"cut_vertex that does not exist", annulus, [&](ModuleRequest& r) { r.cutStartVertex = far; }, "cut_vertex"},
      {"order on a circle domain", domain, [](ModuleRequest& r) { r.order = 1; }, "order"},
      {"solver on a circle domain", domain, [](ModuleRequest& r) { r.solver = LinearSolver::Direct; }, "solver"},
      {"refine_to on a circle domain", domain, [](ModuleRequest& r) { r.refineTolerance = 0.01; }, "refine_to"},
      {"corners on a circle domain", domain, [](ModuleRequest& r) { r.corners = {{0, 1, 2, 3}}; }, "corners"},
      {"outer_vertex that does not exist", domain, [&](ModuleRequest& r) { r.outerVertex = far; }, "outer_vertex"},
      {"corners on a torus", torus, [](ModuleRequest& r) { r.corners = {{0, 1, 2, 3}}; }, "corners"},
      {"cut_vertex on a torus", torus, [](ModuleRequest& r) { r.cutStartVertex = 0; }, "cut_vertex"},
      {"order 2 on a torus", torus, [](ModuleRequest& r) { r.order = 2; }, "order"},
      {"corners on a torus with a hole (a period matrix)", torusWithHole,
       [](ModuleRequest& r) { r.corners = {{0, 1, 2, 3}}; }, "corners"},
      {"two components", twoRectangles(), [](ModuleRequest&) {}, ""},
  };
}

std::string flag(const RequestField& f) { return "--" + f.name + " " + f.value; }

TEST(RequestErrors, EveryRefusalIsOneLineOfAtMost200CharactersNamingItsField) {
  for (const Case& c : cases()) {
    ModuleRequest request;
    c.request(request);
    const Error e = refusal(c.surface, request);
    const std::string what = e.what();
    EXPECT_FALSE(what.empty()) << c.name;
    EXPECT_EQ(what.find('\n'), std::string::npos) << c.name << ": " << what;
    EXPECT_LE(what.size(), 200u) << c.name << ": " << what;
    EXPECT_EQ(what.find("--"), std::string::npos) << c.name << ": the library names no CLI flag: " << what;
    if (c.field.empty()) {
      EXPECT_EQ(e.kind(), ErrorKind::Topology) << c.name << ": " << what;
      EXPECT_FALSE(e.field()) << c.name;
      continue;
    }
    EXPECT_EQ(e.kind(), ErrorKind::InvalidRequest) << c.name << ": " << what;
    ASSERT_TRUE(e.field()) << c.name << ": " << what;
    EXPECT_EQ(e.field()->name, c.field) << c.name << ": " << what;
    EXPECT_EQ(e.message(&flag), flag(*e.field()) + ": " + e.reason()) << c.name;
    EXPECT_EQ(what, e.field()->name + " " + e.field()->value + ": " + e.reason()) << c.name;
  }
}

TEST(RequestErrors, TheFieldSurvivesTheFileContextAndTheExceptionType) {
  const InvalidRequestError e({"outer_vertex", "7"}, "vertex 7 does not exist");
  try {
    rethrowWithContext(e, "a.obj");
  } catch (const InvalidRequestError& withFile) {
    EXPECT_STREQ(withFile.what(), "a.obj: outer_vertex 7: vertex 7 does not exist");
    EXPECT_EQ(withFile.message(&flag), "a.obj: --outer_vertex 7: vertex 7 does not exist");
    try {
      rethrowWithContext(withFile, "a.obj");  // never named twice
    } catch (const InvalidRequestError& again) {
      EXPECT_STREQ(again.what(), withFile.what());
      EXPECT_EQ(again.message(&flag), withFile.message(&flag));
    }
    return;
  } catch (...) {
  }
  FAIL() << "not rethrown as an InvalidRequestError";
}

// Text a parameter never takes, whatever the mesh: InvalidValue, about that field and value, in the library's words.
TEST(RequestErrors, AValueAParameterNeverTakesIsAnInvalidValueOfThatField) {
  const std::vector<std::pair<std::function<void()>, RequestField>> parsers = {
      {[] { weldModeFromString("fuzzy"); }, {"weld", "fuzzy"}},
      {[] { moduleMethodFromString("fast"); }, {"method", "fast"}},
      {[] { parseCornerList("1,2,x,4"); }, {"corners", "1,2,x,4"}},
      {[] { parseCornerList("1,2,3", "corners_a"); }, {"corners_a", "1,2,3"}},
      {[] { distanceMetricFromString("cosine"); }, {"metric", "cosine"}},
      {[] { verdictOfFromString("both"); }, {"of", "both"}},
  };
  for (const auto& [parse, field] : parsers) {
    try {
      parse();
      ADD_FAILURE() << field.name << " " << field.value << ": accepted";
    } catch (const InvalidRequestError& e) {
      EXPECT_EQ(e.kind(), ErrorKind::InvalidValue) << e.what();
      ASSERT_TRUE(e.field()) << e.what();
      EXPECT_EQ(e.field()->name, field.name);
      EXPECT_EQ(e.field()->value, field.value);
      EXPECT_EQ(std::string(e.what()).find("--"), std::string::npos) << e.what();
      EXPECT_EQ(e.message(&flag), flag(field) + ": " + e.reason());
    }
  }
}

// A hint that names fields is rendered by each front end, and keeps its fields through the file context.
TEST(RequestErrors, AHintNamesItsFieldsInTheFrontEndsWords) {
  const InvalidInputError e("vertex 2 is non-manifold", FieldText{"{} merges them", {{"weld", "exact"}}});
  EXPECT_STREQ(e.what(), "vertex 2 is non-manifold; weld exact merges them");
  try {
    rethrowWithContext(e, "a.obj");
  } catch (const InvalidInputError& withFile) {
    EXPECT_STREQ(withFile.what(), "a.obj: vertex 2 is non-manifold; weld exact merges them");
    EXPECT_EQ(withFile.message(&flag), "a.obj: vertex 2 is non-manifold; --weld exact merges them");
    EXPECT_EQ(withFile.reason(), "a.obj: vertex 2 is non-manifold");
    return;
  } catch (...) {
  }
  FAIL() << "not rethrown as an InvalidInputError";
}

TEST(RequestErrors, AFieldTextFillsItsSlotsInOrder) {
  const FieldText t{"refine ({}) or raise {}", {{"refine_to", ""}, {"tolerance", "0.1"}}};
  EXPECT_EQ(t.render(), "refine (refine_to) or raise tolerance 0.1");
  EXPECT_EQ(t.render(&flag), "refine (--refine_to ) or raise --tolerance 0.1");
}

TEST(RequestErrors, TheCliNamesTheFieldAsItsFlag) {
  const std::string dir = test::scratchDir("request_errors");
  const GeneratedSurface domain = circlePolygonDomainMesh({{0.4, 0.0}, {-0.4, 0.1}}, {0.2, 0.15}, 0.2);
  writeObj(dir + "/cd.obj", domain.V, domain.F);
  const auto r = test::runCli({"module", dir + "/cd.obj", "--outer-vertex", "100000000"});
  EXPECT_EQ(r.exitCode, 4) << r.err;
  EXPECT_NE(r.err.find("cd.obj: --outer-vertex 100000000: vertex 100000000 does not exist"), std::string::npos)
      << r.err;
  EXPECT_EQ(r.err.find("outer_vertex"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

}  // namespace
}  // namespace conformod
