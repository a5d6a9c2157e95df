// `--weld exact` on compare and the index (issue #11): the same cleaning as `module --weld exact`, part of the
// index's request key (a welded and an unwelded entry of one file are two rows), refused where it cannot be honoured.

#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace conformod::test;
using nlohmann::json;

namespace {

std::string layout(const std::string& f) { return testDataPath("layouts/" + f); }

json run(const std::vector<std::string>& args) {
  const CliResult r = runCli(args);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return r.exitCode == 0 ? json::parse(r.out) : json::object();
}

double moduleOf(const std::vector<std::string>& args) {
  const json j = run(args);
  return j.contains("module") ? j["module"].get<double>() : NAN;
}

}  // namespace

TEST(WeldShape, CompareWeldsLikeModule) {
  // slit.obj: a 1 x 2 rectangle (h = 1/2) stored slit open along two coincident vertices.
  const std::string slit = layout("slit.obj");
  const double welded = moduleOf({"module", slit, "--corners", "0,4,14,10", "--weld", "exact", "--json"});
  const double kept = moduleOf({"module", slit, "--corners", "0,4,14,10", "--json"});
  ASSERT_NEAR(welded, 0.5, 1e-9);
  ASSERT_GT(std::abs(kept - 0.5), 0.1);
  const json j = run({"compare", slit, slit, "--corners", "0,4,14,10", "--weld", "exact", "--json"});
  EXPECT_EQ(j["weld"], "exact");
  EXPECT_EQ(j["a"]["descriptor"]["invariants"][0].get<double>(), welded);
  EXPECT_EQ(j["a"]["descriptor"]["labelling"][0]["vertices"], 12);
  const json plain = run({"compare", slit, slit, "--corners", "0,4,14,10", "--json"});
  EXPECT_EQ(plain["weld"], "none");
  EXPECT_EQ(plain["a"]["descriptor"]["invariants"][0].get<double>(), kept);
  // Welding never joins pieces: two disks touching along coincident points stay two (exit 4, file named).
  const CliResult r = runCli({"compare", layout("two_touching_disks.obj"), slit, "--weld", "exact"});
  EXPECT_EQ(r.exitCode, 4) << r.err;
  EXPECT_NE(r.err.find("two_touching_disks.obj"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("2 connected components"), std::string::npos) << r.err;
}

TEST(WeldShape, IndexKeysTheWeldInTheRequest) {
  const fs::path dir = fs::temp_directory_path() / ("conformod_weld_index_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string db = (dir / "i.db").string(), corners = (dir / "corners.tsv").string();
  {
    std::ofstream(corners) << "slit.obj\t0,4,14,10\n";
  }
  const std::string slit = layout("slit.obj");
  run({"index", "add", db, slit, "--corners-file", corners, "--weld", "exact", "--json"});
  run({"index", "add", db, slit, "--corners-file", corners, "--json"});  // a second row, not "unchanged"
  const json list = run({"index", "list", db, "--json"});
  ASSERT_EQ(list["entries"].size(), 2u);
  std::map<std::string, double> byRequest;
  for (const auto& e : list["entries"]) byRequest[e["request"]] = e["descriptor"]["invariants"][0].get<double>();
  ASSERT_TRUE(byRequest.count("corners=0,4,14,10;weld=exact")) << list;
  EXPECT_NEAR(byRequest["corners=0,4,14,10;weld=exact"], 0.5, 1e-9);
  EXPECT_GT(std::abs(byRequest["corners=0,4,14,10"] - 0.5), 0.1);
  // A query with the same request finds the welded row itself, at distance 0.
  const json q = run({"index", "query", db, slit, "--corners", "0,4,14,10", "--weld", "exact", "--json"});
  EXPECT_EQ(q["query"]["in_index"], true);
  EXPECT_NEAR(q["query"]["descriptor"]["invariants"][0].get<double>(), 0.5, 1e-9);
  // The Dask path's workers do not weld: refused before anything is written.
  const CliResult r = runCli({"index", "add", db, slit, "--weld", "exact", "--scheduler", "tcp://127.0.0.1:1"});
  EXPECT_EQ(r.exitCode, 4) << r.err;
  EXPECT_NE(r.err.find("--weld exact is not available with --scheduler"), std::string::npos) << r.err;
  EXPECT_EQ(run({"index", "list", db, "--json"})["entries"].size(), 2u);
  fs::remove_all(dir);
}
