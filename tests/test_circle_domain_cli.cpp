// The CLI's exit paths of issue #9 (circle domains, hyperbolic lengths): every refusal is one line naming the problem
// with the documented exit code (docs/cli.md), and an unbreakable tie is a warning, never a silent choice.

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <thread>

#include "support/test_support.h"

using conformod::test::runCli;
using conformod::test::scratchDir;

namespace {

/// One line on stderr starting with "conformod: error: ".
void expectOneLineError(const conformod::test::CliResult& r, const std::string& containing) {
  EXPECT_EQ(r.err.rfind("conformod: error: ", 0), 0u) << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;
  EXPECT_NE(r.err.find(containing), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace

TEST(CircleDomainCli, HyperbolicMetricOnAnnuliIsAnInvalidRequest) {
  const std::string dir = scratchDir("circle_domain_cli_metric");
  ASSERT_EQ(runCli({"generate", "cylinder", dir + "/cyl.obj", "--radius", "1", "-H", "1", "-n", "16"}).exitCode, 0);
  // Two annuli: same class, but the labelling-free descriptor exists only for n >= 3 loops.
  const auto r = runCli({"compare", dir + "/cyl.obj", dir + "/cyl.obj", "--metric", "hyperbolic"});
  EXPECT_EQ(r.exitCode, 4);
  expectOneLineError(r, "--metric hyperbolic: needs hyperbolic boundary lengths");
  const auto bad = runCli({"compare", dir + "/cyl.obj", dir + "/cyl.obj", "--metric", "hyperbolical"});
  EXPECT_EQ(bad.exitCode, 2);  // an unknown metric is a usage error
}

TEST(CircleDomainCli, NonConvergingFlowIsANumericalFailure) {
  const std::string dir = scratchDir("circle_domain_cli_flow");
  ASSERT_EQ(runCli({"generate", "circle-domain", dir + "/three.obj", "--holes", "0.4,0,0.2,-0.4,0.1,0.15",
                    "--max-edge", "0.1"})
                .exitCode,
            0);
  // A tolerance below the rounding floor cannot be reached: the flow stops with its reached error, exit 5.
  const auto r = runCli({"module", dir + "/three.obj", "--json", "--no-error-estimate", "--curvature-tolerance",
                         "1e-300"});
  EXPECT_EQ(r.exitCode, 5);
  expectOneLineError(r, "three.obj: circle-domain flow");
  // The option is refused where it cannot apply (an annulus): exit 4.
  ASSERT_EQ(runCli({"generate", "cylinder", dir + "/cyl.obj", "--radius", "1", "-H", "1", "-n", "16"}).exitCode, 0);
  const auto a = runCli({"module", dir + "/cyl.obj", "--curvature-tolerance", "1e-12"});
  EXPECT_EQ(a.exitCode, 4);
  expectOneLineError(a, "--curvature-tolerance applies to circle domains");
}

TEST(CircleDomainCli, ThreefoldSymmetricDomainWarnsOfTheTie) {
  const std::string dir = scratchDir("circle_domain_cli_tie");
  // Three equal holes at 120°: the three inner loops have the same hyperbolic length up to discretisation.
  ASSERT_EQ(runCli({"generate", "circle-domain", dir + "/sym.obj", "--holes",
                    "0.5,0,0.15,-0.25,0.433012701892,0.15,-0.25,-0.433012701892,0.15", "--max-edge", "0.08"})
                .exitCode,
            0);
  const auto r = runCli({"module", dir + "/sym.obj", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["warnings"].size(), 1u) << j["warnings"];
  const std::string w = j["warnings"][0];
  EXPECT_NE(w.find("hyperbolic lengths tie among loops"), std::string::npos) << w;
  EXPECT_NE(w.find("not determined by the conformal class"), std::string::npos) << w;
  // The tied lengths agree within their uncertainties; the outer loop is not among them.
  const auto& c = j["circles"];
  for (int k = 2; k <= 3; ++k)
    EXPECT_LE(std::abs(c[k]["hyperbolic_length"].get<double>() - c[1]["hyperbolic_length"].get<double>()),
              c[k]["hyperbolic_length_uncertainty"].get<double>() + c[1]["hyperbolic_length_uncertainty"].get<double>());
  EXPECT_GT(c[0]["hyperbolic_length"].get<double>(), 1.5 * c[1]["hyperbolic_length"].get<double>());
}

TEST(CircleDomainCli, StagesReportStepsFactorizationsAndSecondsOfEverySolve) {
  const std::string dir = scratchDir("circle_domain_cli_stages");
  ASSERT_EQ(runCli({"generate", "circle-domain", dir + "/three.obj", "--holes", "0.4,0,0.2,-0.4,0.1,0.15",
                    "--max-edge", "0.15"})
                .exitCode,
            0);
  // Subdivided: its boundary midpoints are off the circles, so every flow has work to do (the generated mesh, with
  // every boundary vertex on its circle, is its own discrete circle domain: 0 Newton steps).
  ASSERT_EQ(runCli({"generate", "subdivide", dir + "/three4.obj", "--input", dir + "/three.obj"}).exitCode, 0);
  const auto r = runCli({"module", dir + "/three4.obj", "--json"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  const auto& s = j["stages"];
  // The same counts as the per-solve blocks; every Newton step factors its system at least once.
  EXPECT_EQ(s["flow"]["newton_steps"], j["flow"]["newton_steps"]);
  EXPECT_EQ(s["hyperbolic"]["newton_steps"], j["hyperbolic"]["newton_steps"]);
  EXPECT_EQ(s["fine_flow"]["newton_steps"], j["error_estimate"]["fine_newton_steps"]);
  EXPECT_EQ(s["fine_hyperbolic"]["newton_steps"], j["error_estimate"]["fine_hyperbolic_newton_steps"]);
  double seconds = 0;
  for (const char* stage : {"hyperbolic", "flow", "fine_hyperbolic", "fine_flow"}) {
    SCOPED_TRACE(stage);
    EXPECT_GE(s[stage]["newton_steps"].get<int>(), 1);
    EXPECT_GE(s[stage]["factorizations"].get<int>(), s[stage]["newton_steps"].get<int>());
    EXPECT_GT(s[stage]["seconds"].get<double>(), 0);
    // With two cores or more the CLI runs the fine hyperbolic solve beside the flows, and the flow beside the
    // hyperbolic solve when it guessed its outer loop right: their seconds overlap the others'.
    const bool beside = s[stage]["second_thread"].get<bool>();
    if (stage == std::string("fine_hyperbolic")) EXPECT_EQ(beside, std::thread::hardware_concurrency() > 1);
    if (stage == std::string("hyperbolic") || stage == std::string("fine_flow")) EXPECT_FALSE(beside);
    if (beside) EXPECT_LE(s[stage]["seconds"].get<double>(), j["timings_s"]["solve"].get<double>());
    else seconds += s[stage]["seconds"].get<double>();
  }
  EXPECT_LE(seconds, j["timings_s"]["solve"].get<double>());  // parts of the solve, none counted twice
  const auto n = runCli({"module", dir + "/three4.obj", "--json", "--no-error-estimate"});
  ASSERT_EQ(n.exitCode, 0) << n.err;
  const auto k = nlohmann::json::parse(n.out);
  EXPECT_TRUE(k["stages"]["fine_flow"].is_null());
  EXPECT_TRUE(k["stages"]["fine_hyperbolic"].is_null());
  EXPECT_EQ(k["stages"]["flow"]["newton_steps"], j["stages"]["flow"]["newton_steps"]);  // the same first flow
}
