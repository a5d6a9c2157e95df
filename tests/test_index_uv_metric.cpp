// `index add / query / classify --lengths-from uv`: the metric from the OBJ's per-corner texture coordinates, as
// `module` and `compare` take it. Silhol's L3 (Ω = (i/3)[[5, −4], [−4, 5]], smallest energy 2/3, docs/period-matrices.md
// "Exact answers") comes out exactly; the entry's request records the metric (lengths=uv), so adding the same files
// again finds them unchanged and a query with the same flag reuses the stored descriptor; without the flag the
// same file is another request (its placeholder embedding, another spectrum).
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>
#include <string>

#include "support/test_support.h"

using namespace conformod;
using nlohmann::json;

namespace {

json runJson(const std::vector<std::string>& args) {
  const test::CliResult r = test::runCli(args);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return r.exitCode == 0 ? json::parse(r.out) : json();
}

}  // namespace

TEST(IndexUvMetric, AddStoresTheMetricInTheRequestAndQueriesReuseIt) {
  const std::string dir = test::scratchDir("index_uv_metric");
  const std::string l3 = dir + "/l3.obj", s6 = dir + "/s6.obj", pretzel = dir + "/pretzel.obj", db = dir + "/i.db";
  std::remove(db.c_str());
  ASSERT_EQ(test::runCli({"generate", "square-tiled", l3, "--surface", "L3", "-n", "3"}).exitCode, 0);
  ASSERT_EQ(test::runCli({"generate", "square-tiled", s6, "--surface", "S6", "-n", "3"}).exitCode, 0);
  ASSERT_EQ(test::runCli({"generate", "pretzel", pretzel, "--genus", "2", "--max-edge", "0.2"}).exitCode, 0);

  const json added = runJson({"index", "add", db, l3, s6, "--lengths-from", "uv", "--json"});
  EXPECT_EQ(added["added"], 2);
  const json again = runJson({"index", "add", db, l3, s6, "--lengths-from", "uv", "--json"});
  EXPECT_EQ(again["unchanged"], 2);  // the same (content, request): reproducible, not recomputed

  const json list = runJson({"index", "list", db, "--json"});
  ASSERT_EQ(list["entries"].size(), 2u);
  for (const json& e : list["entries"]) {
    EXPECT_EQ(e["request"], "corners=auto;lengths=uv");
    EXPECT_EQ(e["descriptor"]["class_key"], "genus2/0");
  }
  const json& l3Entry = list["entries"][0]["path"].get<std::string>().find("l3") != std::string::npos
                            ? list["entries"][0]
                            : list["entries"][1];
  EXPECT_NEAR(l3Entry["descriptor"]["invariants"][0].get<double>(), 2.0 / 3, 1e-12);

  const json q = runJson({"index", "query", db, l3, "--lengths-from", "uv", "--json"});
  EXPECT_EQ(q["query"]["in_index"], true);
  EXPECT_EQ(q["neighbours"][0]["distance"], 0.0);
  EXPECT_EQ(q["neighbours"][1]["verdict"], "no");  // L3 and S6: disjoint rigorous brackets
  const json embedded = runJson({"index", "query", db, l3, "--json"});
  EXPECT_EQ(embedded["query"]["in_index"], false);
  EXPECT_GT(embedded["neighbours"][0]["distance"].get<double>(), 0.1);

  // A file without texture coordinates is an error row naming it; flags compare refuses are refused here too.
  const test::CliResult noUv = test::runCli({"index", "add", db, pretzel, "--lengths-from", "uv", "--json"});
  ASSERT_EQ(noUv.exitCode, 0) << noUv.err;
  EXPECT_EQ(json::parse(noUv.out)["failed"], 1);
  EXPECT_NE(noUv.err.find("pretzel.obj"), std::string::npos) << noUv.err;
  EXPECT_EQ(test::runCli({"index", "add", db, l3, "--lengths-from", "uv", "--refine-to", "0.1"}).exitCode, 2);
  EXPECT_EQ(test::runCli({"index", "query", db, l3, "--lengths-from", "uv", "--corners", "0,1,2,3"}).exitCode, 2);
  EXPECT_EQ(test::runCli({"index", "add", db, l3, "--lengths-from", "uv", "--scheduler", "tcp://127.0.0.1:1"}).exitCode, 2);
  EXPECT_EQ(test::runCli({"index", "add", db, l3, "--lengths-from", "dual"}).exitCode, 2);
}
