// The `module --json` contract: on one mesh of each class (tests/data/module_json/cases.tsv), every field of the
// reference output of main's CLI before the result-model refactor keeps its name, JSON type and value.
// Only timings may differ (any value); added fields are allowed (and printed).

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "conformod/errors.h"
#include "conformod/invariants/module.h"
#include "support/test_support.h"

using nlohmann::json;
using namespace conformod::test;

namespace {

struct Case {
  std::string name;
  std::vector<std::string> generate, module;
};

std::vector<std::string> words(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

std::vector<Case> readCases() {
  std::ifstream in(testDataPath("module_json/cases.tsv"));
  std::vector<Case> cases;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    const auto tab1 = line.find('\t'), tab2 = line.find('\t', tab1 + 1);
    cases.push_back({line.substr(0, tab1), words(line.substr(tab1 + 1, tab2 - tab1 - 1)),
                     words(tab2 == std::string::npos ? "" : line.substr(tab2 + 1))});
  }
  return cases;
}

bool isTiming(const std::string& key) {
  auto endsWith = [&key](const std::string& s) {
    return key.size() >= s.size() && key.compare(key.size() - s.size(), s.size(), s) == 0;
  };
  return endsWith("_s") || endsWith("seconds");
}

/// Same JSON type (integers and floats told apart) and value; doubles to 1e-12 relative (bit-identical in this
/// branch; the slack only absorbs a merged branch's reordering of floating-point sums).
void expectSame(const json& ref, const json& got, const std::string& where, bool timing, std::vector<std::string>& added) {
  ASSERT_EQ(ref.type_name(), std::string(got.type_name())) << where;
  if (ref.is_number()) {
    ASSERT_EQ(ref.is_number_float(), got.is_number_float()) << where;
    if (timing) return;
    if (ref.is_number_float()) {
      const double a = ref.get<double>(), b = got.get<double>();
      EXPECT_LE(std::abs(a - b), 1e-12 * std::max({1.0, std::abs(a), std::abs(b)})) << where << ": " << a << " vs " << b;
    } else {
      EXPECT_EQ(ref, got) << where;
    }
  } else if (ref.is_object()) {
    for (const auto& [key, value] : ref.items()) {
      ASSERT_TRUE(got.contains(key)) << where << "." << key << " is missing";
      expectSame(value, got.at(key), where + "." + key, timing || isTiming(key), added);
    }
    for (const auto& [key, value] : got.items())
      if (!ref.contains(key)) added.push_back(where + "." + key);
  } else if (ref.is_array()) {
    if (timing) return;
    ASSERT_EQ(ref.size(), got.size()) << where;
    for (std::size_t i = 0; i < ref.size(); ++i)
      expectSame(ref[i], got[i], where + "[" + std::to_string(i) + "]", timing, added);
  } else if (!timing) {
    EXPECT_EQ(ref, got) << where;
  }
}

TEST(ModuleJsonContract, EveryReferenceFieldKeepsItsNameTypeAndValue) {
  const std::vector<Case> cases = readCases();
  ASSERT_EQ(cases.size(), 7u);
  const std::string dir = scratchDir("module_json_contract");
  std::set<std::string> methods;
  std::vector<std::string> added;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string mesh = dir + "/" + c.name + ".obj";
    std::vector<std::string> generate = {"generate"};
    generate.insert(generate.end(), c.generate.begin(), c.generate.end());
    generate.push_back(mesh);
    ASSERT_EQ(runCli(generate).exitCode, 0);
    std::vector<std::string> module = {"module", mesh};
    module.insert(module.end(), c.module.begin(), c.module.end());
    module.push_back("--json");
    const CliResult r = runCli(module);
    ASSERT_EQ(r.exitCode, 0) << r.err;
    std::ifstream in(testDataPath("module_json/" + c.name + ".json"));
    json ref = json::parse(in), got = json::parse(r.out);
    // The reference was made in another folder: the path keeps its file name.
    EXPECT_EQ(std::filesystem::path(got["input"]["path"].get<std::string>()).filename(),
              std::filesystem::path(ref["input"]["path"].get<std::string>()).filename());
    ref["input"].erase("path");
    got["input"].erase("path");
    expectSame(ref, got, c.name, false, added);
    methods.insert(got["method"].get<std::string>());
  }
  EXPECT_EQ(methods, (std::set<std::string>{"quadrilateral", "annulus", "circle_domain", "torus"}));
  // Printed after the last CLI run (a child process must not inherit unflushed output).
  for (const auto& a : added) std::cout << "added field " << a << std::endl;
}

// One place checks the request's ranges (validateRequest, called by computeModule): the CLI reports its verdict as
// a usage error naming the flag, Python as InvalidRequestError naming the keyword (tests/python).
TEST(ModuleRequest, RangesAreCheckedByTheLibrary) {
  EXPECT_NO_THROW(conformod::validateRequest({}));
  auto bad = [](auto change) {
    conformod::ModuleRequest r;
    change(r);
    return r;
  };
  const std::vector<std::pair<conformod::ModuleRequest, std::string>> cases = {
      {bad([](auto& r) { r.refineTolerance = -1; }), "refine_to"},
      {bad([](auto& r) { r.refineTolerance = INFINITY; }), "refine_to"},
      {bad([](auto& r) { r.refineTolerance = NAN; }), "refine_to"},
      {bad([](auto& r) { r.maxVertices = 0; }), "max_vertices"},
      {bad([](auto& r) { r.order = 3; }), "order"},
      {bad([](auto& r) { r.order = -1; }), "order"},
      {bad([](auto& r) { r.curvatureTolerance = 0; }), "curvature_tolerance"},
      {bad([](auto& r) { r.curvatureTolerance = NAN; }), "curvature_tolerance"},
  };
  for (const auto& [request, name] : cases) {
    try {
      conformod::validateRequest(request);
      ADD_FAILURE() << name << " accepted";
    } catch (const conformod::InvalidRequestError& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  }
  const std::string dir = scratchDir("request");
  ASSERT_EQ(runCli({"generate", "rectangle", "--width", "2", "--height", "1", "-n", "4", dir + "/r.obj"}).exitCode, 0);
  for (const auto& [flag, value] : std::vector<std::pair<std::string, std::string>>{
           {"--max-vertices", "0"}, {"--curvature-tolerance", "-1"}, {"--order", "3"}}) {
    const CliResult r = runCli({"module", dir + "/r.obj", flag, value});
    EXPECT_EQ(r.exitCode, 2) << flag << ": " << r.err;
    EXPECT_NE(r.err.find(flag), std::string::npos) << r.err;
  }
}

}  // namespace
