// The command-line tool as a user meets it: output formats, files written, exit codes.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "conformod/mesh/triangle_mesh.h"
#include "support/test_support.h"

using conformod::test::runCli;
using conformod::test::scratchDir;
using nlohmann::json;
namespace fs = std::filesystem;

TEST(Cli, GenerateThenModuleMatchesExactValue) {
  const std::string dir = scratchDir("gen");
  const auto g = runCli({"generate", "disk", dir + "/disk.obj", "--angles", "0,1,2.5,4", "--max-edge", "0.04"});
  ASSERT_EQ(g.exitCode, 0) << g.err;
  const json gj = json::parse(g.out);
  EXPECT_NEAR(gj["exact_module"].get<double>(), 1.156355937353167, 1e-12);
  std::string corners;
  for (int c : gj["corners"]) corners += (corners.empty() ? "" : ",") + std::to_string(c);
  const auto m = runCli({"module", dir + "/disk.obj", "--corners", corners, "--json"});
  ASSERT_EQ(m.exitCode, 0) << m.err;
  const json j = json::parse(m.out);
  EXPECT_NEAR(j["module"].get<double>(), 1.156355937353167, 1.2e-3);
  for (const char* key : {"input", "topology", "module", "bounds", "corners", "loops", "timings_s", "warnings"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["topology"]["class"], "disk");
  for (int c : gj["corners"]) EXPECT_LE(j["loops"][0]["min_vertex"].get<int>(), c);  // smallest id on the loop
}

TEST(Cli, MapAndUvOutputsAreValidMeshes) {
  const std::string dir = scratchDir("map");
  ASSERT_EQ(runCli({"generate", "cylinder", dir + "/cyl.obj", "--radius", "1", "-H", "1", "-n", "32"}).exitCode, 0);
  const auto m = runCli({"module", dir + "/cyl.obj", "--json", "--map", dir + "/map.obj", "--uv", dir + "/uv.obj"});
  ASSERT_EQ(m.exitCode, 0) << m.err;
  const double r = json::parse(m.out)["module"];
  // The map lies in the annulus r <= |z| <= 1; the uv file has the input's vertices and a vt per vertex.
  const auto map = conformod::loadTriangleMesh(dir + "/map.obj");
  const Eigen::VectorXd radius = map.V.leftCols(2).rowwise().norm();
  EXPECT_NEAR(radius.maxCoeff(), 1.0, 1e-9);
  EXPECT_NEAR(radius.minCoeff(), r, 1e-9);
  const auto uv = conformod::loadTriangleMesh(dir + "/uv.obj");
  const auto input = conformod::loadTriangleMesh(dir + "/cyl.obj");
  EXPECT_EQ(uv.V.rows(), input.V.rows());
  EXPECT_TRUE(uv.V.isApprox(input.V));
  std::ifstream in(dir + "/uv.obj");
  int vt = 0;
  for (std::string line; std::getline(in, line);) vt += line.rfind("vt ", 0) == 0;
  EXPECT_EQ(vt, input.V.rows());
}

TEST(Cli, HumanReadableSummaryAndInfo) {
  const std::string dir = scratchDir("human");
  ASSERT_EQ(runCli({"generate", "rectangle", dir + "/r.obj", "--width", "2", "--height", "1", "-n", "8"}).exitCode, 0);
  const auto m = runCli({"module", dir + "/r.obj", "--corners", "0,8,44,36"});
  ASSERT_EQ(m.exitCode, 0) << m.err;
  EXPECT_NE(m.out.find("quadrilateral module h = 0.5"), std::string::npos) << m.out;
  const auto i = runCli({"info", dir + "/r.obj", "--json"});
  ASSERT_EQ(i.exitCode, 0);
  const json j = json::parse(i.out);
  EXPECT_EQ(j["topology"]["class"], "disk");
  EXPECT_EQ(j["loops"][0]["vertices"], 24);
  EXPECT_NEAR(j["loops"][0]["length"].get<double>(), 6.0, 1e-12);
}

TEST(Cli, HelpOnEverySubcommand) {
  for (const char* sub : {"info", "module", "generate"}) {
    const auto r = runCli({sub, "--help"});
    EXPECT_EQ(r.exitCode, 0) << sub;
    EXPECT_NE(r.out.find("--"), std::string::npos) << sub;
  }
  EXPECT_EQ(runCli({"--help"}).exitCode, 0);
}

TEST(Cli, UsageErrorsExitTwoWithOneLine) {
  const std::string dir = scratchDir("usage");
  ASSERT_EQ(runCli({"generate", "rectangle", dir + "/r.obj", "-n", "4"}).exitCode, 0);
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{}, {"module"}, {"module", dir + "/r.obj", "--bogus"}, {"frobnicate"},
        {"module", dir + "/r.obj", "--corners", "1,2,3"}, {"module", dir + "/r.obj", "--corners", "a,b,c,d"},
        {"module", dir + "/r.obj", "--refine-to", "-1"}}) {
    const auto r = runCli(args);
    EXPECT_EQ(r.exitCode, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
}

TEST(Cli, FailedRunWritesNoOutputFile) {
  const std::string dir = scratchDir("nofile");
  ASSERT_EQ(runCli({"generate", "rectangle", dir + "/r.obj", "-n", "4"}).exitCode, 0);
  const auto r = runCli({"module", dir + "/r.obj", "--corners", "0,4,24,6", "--map", dir + "/map.obj", "--uv",
                         dir + "/uv.obj", "--json"});
  EXPECT_EQ(r.exitCode, 4);
  EXPECT_NE(r.err.find("not a boundary vertex"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  EXPECT_FALSE(fs::exists(dir + "/map.obj"));
  EXPECT_FALSE(fs::exists(dir + "/uv.obj"));
  for (const auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().filename().string().rfind(".~", 0), std::string::npos);
}

TEST(Cli, OutputsAppearAllTogetherOrNotAtAll) {
  const std::string dir = scratchDir("allornone");
  ASSERT_EQ(runCli({"generate", "rectangle", dir + "/r.obj", "-n", "4"}).exitCode, 0);
  auto onlyTheInput = [&] {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
    EXPECT_EQ(names, std::vector<std::string>{"r.obj"});
  };
  // The --png folder does not exist: refused (exit 3) before any work, and --map is not written either.
  auto r = runCli({"module", dir + "/r.obj", "--corners", "auto", "--map", dir + "/map.obj", "--png",
                   dir + "/missing/p.png"});
  EXPECT_EQ(r.exitCode, 3) << r.err;
  EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  onlyTheInput();
  // An output naming an existing directory is a usage error, found before the work.
  fs::create_directory(dir + "/sub");
  r = runCli({"module", dir + "/r.obj", "--corners", "auto", "--map", dir + "/map.obj", "--svg", dir + "/sub"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  EXPECT_NE(r.err.find("names a directory"), std::string::npos) << r.err;
  fs::remove(dir + "/sub");
  onlyTheInput();
  // Two outputs naming one file is a usage error.
  r = runCli({"module", dir + "/r.obj", "--corners", "auto", "--map", dir + "/x.obj", "--uv", dir + "/./x.obj"});
  EXPECT_EQ(r.exitCode, 2) << r.err;
  onlyTheInput();
  // Success: every file (including the --uv material and texture) and no staging folder left.
  r = runCli({"module", dir + "/r.obj", "--corners", "auto", "--map", dir + "/map.obj", "--uv", dir + "/uv.obj",
              "--svg", dir + "/p.svg"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  EXPECT_EQ(names, (std::vector<std::string>{"map.obj", "p.svg", "r.obj", "uv.mtl", "uv.obj", "uv_checker.png"}));
}

TEST(Cli, EmptyCornersIsAUsageError) {
  const std::string dir = scratchDir("emptycorners");
  ASSERT_EQ(runCli({"generate", "rectangle", dir + "/r.obj", "-n", "4"}).exitCode, 0);
  for (const char* command : {"module", "render"}) {
    const auto r = runCli({command, dir + "/r.obj", "--corners", "", "--png", dir + "/p.png"});
    EXPECT_EQ(r.exitCode, 2) << command << ": " << r.err;
    EXPECT_NE(r.err.find("--corners"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir + "/p.png"));
  }
}

// An option that shapes another kind of surface would do nothing: `--height` is the rectangle's, the cylinder's
// height is `-H`. Refused (exit 2, naming it) instead of writing a cylinder that ignores it.
TEST(Cli, GenerateRefusesOptionsOfOtherKinds) {
  const std::string dir = scratchDir("genopts");
  const auto wrong = runCli({"generate", "cylinder", dir + "/c.obj", "--height", "2", "-n", "16"});
  EXPECT_EQ(wrong.exitCode, 2);
  EXPECT_NE(wrong.err.find("--height does not apply to generate cylinder"), std::string::npos) << wrong.err;
  EXPECT_FALSE(fs::exists(dir + "/c.obj"));
  // The cylinder's own -H changes its module r = exp(-H/R): two heights give two modules.
  ASSERT_EQ(runCli({"generate", "cylinder", dir + "/a.obj", "-H", "1.5", "-n", "16"}).exitCode, 0);
  ASSERT_EQ(runCli({"generate", "cylinder", dir + "/b.obj", "--half-height", "1.2", "-n", "16"}).exitCode, 0);
  const json a = json::parse(runCli({"module", dir + "/a.obj", "--json"}).out);
  const json b = json::parse(runCli({"module", dir + "/b.obj", "--json"}).out);
  EXPECT_NEAR(a["module"].get<double>(), std::exp(-1.5), 5e-3);
  EXPECT_NEAR(b["module"].get<double>(), std::exp(-1.2), 5e-3);
}
