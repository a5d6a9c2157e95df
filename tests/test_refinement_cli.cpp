// `conformod module` flags of issue #10: --refine-to validation, --order, and a capped refinement reported in the
// JSON and as a warning. The P2 bracket of the CLI must contain the exact disk value (elliptic formula).

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "support/test_support.h"

using conformod::test::runCli;
using conformod::test::scratchDir;
using nlohmann::json;

namespace {

/// A generated quadrilateral: its file and its corners as `--corners` takes them.
struct Quadrilateral {
  std::string path, corners;
};

/// `conformod generate KIND FILE options...` in a scratch folder of its own.
Quadrilateral generatedQuadrilateral(const std::string& name, const std::string& kind,
                                     const std::vector<std::string>& options) {
  const std::string path = scratchDir(name) + "/" + kind + ".obj";
  std::vector<std::string> args{"generate", kind, path};
  args.insert(args.end(), options.begin(), options.end());
  const auto g = runCli(args);
  EXPECT_EQ(g.exitCode, 0) << g.err;
  std::string corners;
  const json gj = json::parse(g.out);
  for (int c : gj["corners"]) corners += (corners.empty() ? "" : ",") + std::to_string(c);
  return {path, corners};
}

Quadrilateral generatedDisk(const std::string& name, const std::string& maxEdge) {
  return generatedQuadrilateral(name, "disk", {"--angles", "0,1,2.5,4", "--max-edge", maxEdge});
}

/// The Schwarz–Christoffel quadrilateral A = 7+5i, B = −1+2i (docs/math.md "Quadrilateral") and its module.
Quadrilateral generatedSc75(const std::string& name) {
  return generatedQuadrilateral(name, "polygon", {"--A", "7", "5", "--B", "-1", "2", "--max-edge", "0.4"});
}
constexpr double kSc75Module = 1.17336589158553;

/// Whether one of the JSON's warnings contains `text`.
bool hasWarning(const json& j, const std::string& text) {
  for (const auto& w : j["warnings"])
    if (w.get<std::string>().find(text) != std::string::npos) return true;
  return false;
}

}  // namespace

TEST(RefinementCli, RefineToMustBeAPositiveFiniteNumber) {
  const Quadrilateral d = generatedDisk("refine_to_values", "0.2");
  for (const std::string bad : {"0", "-1e-3", "nan", "inf", "-inf", "abc", "1e-3x", ""}) {
    const auto r = runCli({"module", d.path, "--corners", d.corners, "--refine-to", bad});
    EXPECT_EQ(r.exitCode, 2) << "--refine-to '" << bad << "': " << r.err;
    EXPECT_NE(r.err.find("--refine-to"), std::string::npos) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST(RefinementCli, UnsupportedOrderIsAUsageError) {
  const Quadrilateral d = generatedDisk("order_values", "0.2");
  for (const std::string bad : {"3", "0", "-1", "two"}) {
    const auto r = runCli({"module", d.path, "--corners", d.corners, "--order", bad});
    EXPECT_EQ(r.exitCode, 2) << "--order " << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--order"), std::string::npos) << r.err;
  }
}

TEST(RefinementCli, BothOrdersBracketTheEllipticValueAndP2IsNarrower) {
  const Quadrilateral d = generatedDisk("orders", "0.08");
  constexpr double exact = 1.156355937353167;  // K'(r)/K(r) for the angles (0, 1, 2.5, 4) (docs/math.md "Quadrilateral")
  double width[3] = {0, 0, 0};
  for (int order : {1, 2}) {
    const auto r = runCli({"module", d.path, "--corners", d.corners, "--order", std::to_string(order), "--json"});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    const double lo = j["bounds"][0], hi = j["bounds"][1];
    // The disk is polygonal here; its module differs from the round disk's by O(max-edge²) ≈ 1e-3, which the
    // coarse brackets (≥ 1e-2 wide) dwarf.
    EXPECT_LT(lo, exact);
    EXPECT_GT(hi, exact);
    EXPECT_EQ(j["refinement"]["order"], order);
    width[order] = hi - lo;
    // The energy enclosures are reported and consistent with the bracket.
    EXPECT_LE(j["energy_bounds"]["f2"][1].get<double>(), hi);
    EXPECT_GE(1.0 / j["energy_bounds"]["f1"][1].get<double>(), lo);
  }
  EXPECT_LT(width[2], 0.5 * width[1]);
}

TEST(RefinementCli, VertexLimitIsReportedWithTheMiss) {
  const Quadrilateral d = generatedDisk("limit", "0.1");
  const auto r = runCli({"module", d.path, "--corners", d.corners, "--refine-to", "1e-9", "--max-vertices", "1500",
                         "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json j = json::parse(r.out);
  const json& ref = j["refinement"];
  EXPECT_TRUE(ref["limited"].get<bool>());
  EXPECT_FALSE(ref["reached"].get<bool>());
  EXPECT_LE(ref["vertices"].get<int>(), 1500);
  const double width = ref["relative_width"];
  EXPECT_NEAR(ref["missed_by"].get<double>(), width / 1e-9, 1e-6 * width / 1e-9);
  EXPECT_GT(ref["missed_by"].get<double>(), 1.0);
  EXPECT_EQ(ref["history"].size(), ref["rounds"].get<std::size_t>() + 1);
  // History widths shrink round by round (nested spaces).
  for (std::size_t i = 1; i < ref["history"].size(); ++i)
    EXPECT_LE(ref["history"][i]["relative_width"].get<double>(), ref["history"][i - 1]["relative_width"].get<double>());
  // The round the limit stopped at was far above the tolerance, where a round reports the width of its floating-point
  // energies; the result is still that round's rigorous bracket: enclosures of positive width, [1/E(f1), E(f2)].
  const json& e = j["energy_bounds"];
  EXPECT_LT(e["f1"][0].get<double>(), e["f1"][1].get<double>());
  EXPECT_LT(e["f2"][0].get<double>(), e["f2"][1].get<double>());
  EXPECT_EQ(j["bounds"][1].get<double>(), e["f2"][1].get<double>());
  EXPECT_LE(j["bounds"][0].get<double>(), 1.0 / e["f1"][1].get<double>());
  EXPECT_GT(ref["rounding_floor"].get<double>(), 0.0);
  EXPECT_EQ(ref["history"].back()["relative_width"].get<double>(), width);
  EXPECT_TRUE(hasWarning(j, "times the requested")) << j["warnings"];
}

// A tolerance below what floating point allows for the bracket (the two energy enclosures' relative widths) is
// answered after the first solve with the measured floor, instead of refining to the vertex limit; the bracket still
// holds the Schwarz–Christoffel value (docs/math.md "Quadrilateral"). 1e-13 is ~3x below the first mesh's floor
// (measured 2.9e-13 there; 3.6e-13 at 840K unknowns).
TEST(RefinementCli, ToleranceBelowTheRoundingFloorIsAnsweredAtOnce) {
  const Quadrilateral sc = generatedSc75("rounding_floor");
  const auto r = runCli({"module", sc.path, "--corners", sc.corners, "--refine-to", "1e-13", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json j = json::parse(r.out);
  const json& ref = j["refinement"];
  EXPECT_TRUE(ref["below_rounding_floor"].get<bool>());
  EXPECT_FALSE(ref["reached"].get<bool>());
  EXPECT_FALSE(ref["limited"].get<bool>());
  EXPECT_EQ(ref["rounds"].get<int>(), 0);
  // The floor is half the enclosures' relative widths (the width with the energies at their midpoints), above the
  // tolerance.
  const auto& e = j["energy_bounds"];
  double floor = 0;
  for (const char* f : {"f1", "f2"})
    floor += 0.5 * (e[f][1].get<double>() - e[f][0].get<double>()) / e[f][0].get<double>();
  EXPECT_DOUBLE_EQ(ref["rounding_floor"].get<double>(), floor);
  EXPECT_GT(floor, 1e-13);
  EXPECT_LE(j["bounds"][0].get<double>(), kSc75Module);
  EXPECT_GE(j["bounds"][1].get<double>(), kSc75Module);
  EXPECT_TRUE(hasWarning(j, "floating-point floor")) << j["warnings"];
  // A tolerance above the floor is refined to as before, without the flag.
  const auto ok = runCli({"module", sc.path, "--corners", sc.corners, "--refine-to", "1e-6", "--json"});
  ASSERT_EQ(ok.exitCode, 0) << ok.err;
  const json okJson = json::parse(ok.out);
  const json& okRef = okJson["refinement"];
  EXPECT_TRUE(okRef["reached"].get<bool>());
  EXPECT_FALSE(okRef.contains("below_rounding_floor"));
  EXPECT_LT(okRef["rounding_floor"].get<double>(), 1e-6);
}

// A tolerance above the floor but out of the vertex limit's reach (7+5i to 5e-13 would need ~13M unknowns, the
// limit allows ~12M) is given up as soon as the rounds predict it, not after minutes and gigabytes of rounds up to the
// limit; the result is the last round's rigorous bracket, holding the Schwarz–Christoffel value.
TEST(RefinementCli, ToleranceBeyondTheVertexLimitIsGivenUpOnThePrediction) {
  const Quadrilateral sc = generatedSc75("beyond_limit");
  const auto r = runCli({"module", sc.path, "--corners", sc.corners, "--refine-to", "5e-13", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const json j = json::parse(r.out);
  const json& ref = j["refinement"];
  EXPECT_TRUE(ref["limited"].get<bool>());
  EXPECT_FALSE(ref.contains("below_rounding_floor"));
  EXPECT_LT(ref["rounding_floor"].get<double>(), 5e-13);
  EXPECT_LT(ref["vertices"].get<int>(), 100'000);  // stopped long before the 3M-vertex limit
  EXPECT_GT(ref["missed_by"].get<double>(), 1.0);
  EXPECT_LE(j["bounds"][0].get<double>(), kSc75Module);
  EXPECT_GE(j["bounds"][1].get<double>(), kSc75Module);
  const json& e = j["energy_bounds"];
  EXPECT_LT(e["f1"][0].get<double>(), e["f1"][1].get<double>());  // the last round enclosed
  // The unknowns predicted, beyond those the 3M-vertex limit allows (at the mesh's dofs per vertex).
  EXPECT_GT(ref["predicted_dofs"].get<double>(), 3e6 * ref["dofs"].get<double>() / ref["vertices"].get<double>());
  EXPECT_TRUE(hasWarning(j, "vertex limit")) << j["warnings"];
}

TEST(RefinementCli, OrderOnACircleDomainIsRefused) {
  // Circle domains use no finite elements of selectable order: the flag must not be silently ignored.
  const std::string dir = scratchDir("order_circle_domain");
  ASSERT_EQ(runCli({"generate", "circle-domain", dir + "/cd.obj", "--holes", "0.4,0,0.15,-0.4,0,0.15", "--max-edge",
                    "0.2"}).exitCode, 0);
  const auto r = runCli({"module", dir + "/cd.obj", "--order", "1"});
  EXPECT_EQ(r.exitCode, 4) << r.err;
  EXPECT_NE(r.err.find("--order"), std::string::npos) << r.err;
}
