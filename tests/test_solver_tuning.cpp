// The solver-tuning switch (solve/solver_tuning.h). Running CHOLMOD's OpenMP regions inline and the huge-page
// hooks change who computes and where memory comes from, never an operation: with OpenBLAS on one thread the
// numbers are bit-identical on and off. OpenBLAS itself is not: its multi-threaded kernels round differently from
// the serial ones, so with 2 BLAS threads "off" differs from "on" in the last bits (measured: relative 1e-15) and
// each bracket still contains the other run's module. And the switch really is on or off: the inlined-region
// counter of the interposer linked into this test.
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <cmath>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <functional>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "conformod/invariants/circle_domain.h"
#include "conformod/invariants/module.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"
#include "conformod/solve/solver_tuning.h"
#include "conformod/solve/sparse_cholesky.h"
#include "support/test_support.h"

namespace {

using namespace conformod;

/// OpenBLAS's thread count (libcholmod's BLAS), set for the scope's lifetime.
class BlasThreads {
 public:
  explicit BlasThreads(int n) {
    get_ = reinterpret_cast<int (*)()>(dlsym(RTLD_DEFAULT, "openblas_get_num_threads"));
    set_ = reinterpret_cast<void (*)(int)>(dlsym(RTLD_DEFAULT, "openblas_set_num_threads"));
    if (get_ && set_) saved_ = get_(), set_(n);
  }
  ~BlasThreads() {
    if (get_ && set_) set_(saved_);
  }
  bool available() const { return get_ && set_; }

 private:
  int (*get_)() = nullptr;
  void (*set_)(int) = nullptr;
  int saved_ = 1;
};

/// Runs `f` with the tuning off, then on (OpenBLAS on `blasThreads` threads), and restores the previous setting.
template <class Result>
std::pair<Result, Result> offAndOn(const std::function<Result()>& f, int blasThreads = 1) {
  const BlasThreads blas(blasThreads);
  EXPECT_TRUE(blas.available()) << "libcholmod's BLAS is not OpenBLAS";
  const bool before = solverTuningEnabled();
  setSolverTuning(false);
  Result off = f();
  setSolverTuning(true);
  Result on = f();
  setSolverTuning(before);
  return {std::move(off), std::move(on)};
}

ModuleReport moduleOf(const GeneratedSurface& g, const ModuleRequest& request) {
  const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  return computeModule(mesh, conn, request);
}

/// 5-point Dirichlet Laplacian of an n x n grid (SPD).
Eigen::SparseMatrix<double> gridLaplacian(int n) {
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      t.emplace_back(i * n + j, i * n + j, 4.0);
      if (i + 1 < n) t.emplace_back(i * n + j, (i + 1) * n + j, -1.0), t.emplace_back((i + 1) * n + j, i * n + j, -1.0);
      if (j + 1 < n) t.emplace_back(i * n + j, i * n + j + 1, -1.0), t.emplace_back(i * n + j + 1, i * n + j, -1.0);
    }
  Eigen::SparseMatrix<double> A(n * n, n * n);
  A.setFromTriplets(t.begin(), t.end());
  return A;
}

struct Solved {
  Eigen::VectorXd x;
  FactorizationStats stats;
};

Solved solveGrid(const CholeskyOptions& options = {}) {
  const auto A = gridLaplacian(120);
  SparseCholesky solver(options);
  solver.factorize(A);
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(A.rows(), -1.0, 2.0);
  Solved s;
  s.x = solver.solve(b);
  s.stats = solver.stats();
  return s;
}

TEST(SolverTuning, InterposerIsLinkedIntoThisTest) { EXPECT_TRUE(solverTuningInlinesOpenMP()); }

TEST(SolverTuning, FactorizationIsBitIdenticalAndInlinedOnlyWhenOn) {
  const auto [off, on] = offAndOn<Solved>([] { return solveGrid(); });
  EXPECT_EQ(off.stats.inlinedOpenMPRegions, 0);
  EXPECT_GT(on.stats.inlinedOpenMPRegions, 100);  // one region per supernode step at least
  ASSERT_EQ(off.x.size(), on.x.size());
  for (Eigen::Index i = 0; i < on.x.size(); ++i) ASSERT_EQ(off.x[i], on.x[i]) << "entry " << i;
  // The per-solver opt-out holds while the switch is on.
  const bool before = solverTuningEnabled();
  setSolverTuning(true);
  CholeskyOptions stock;
  stock.inlineOpenMP = false;
  EXPECT_EQ(solveGrid(stock).stats.inlinedOpenMPRegions, 0);
  setSolverTuning(before);
}

TEST(SolverTuning, QuadrilateralModuleAndBracketAreBitIdentical) {
  // Schwarz–Christoffel quadrilateral (docs/math.md "Quadrilateral"), P2 with its rigorous bracket.
  const GeneratedSurface g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.12);
  ModuleRequest request;
  request.corners = std::array<long long, 4>{g.marked[0], g.marked[1], g.marked[2], g.marked[3]};
  const auto [off, on] = offAndOn<ModuleReport>([&] { return moduleOf(g, request); });
  EXPECT_EQ(off.module, on.module);
  EXPECT_EQ(off.bounds->lo, on.bounds->lo);
  EXPECT_EQ(off.bounds->hi, on.bounds->hi);
  EXPECT_LE(on.bounds->lo, 1.17336589158553);  // the exact value, so the run is a real one
  EXPECT_GE(on.bounds->hi, 1.17336589158553);
  ASSERT_TRUE(on.quadrilateral() && off.quadrilateral());
  EXPECT_GT(on.quadrilateral()->solver.inlinedOpenMPRegions, 0);
  EXPECT_EQ(off.quadrilateral()->solver.inlinedOpenMPRegions, 0);
}

TEST(SolverTuning, WithTwoBlasThreadsOffDiffersOnlyInRounding) {
  const GeneratedSurface g = polygonQuadrilateralMesh({7, 5}, {-1, 2}, 0.12);
  ModuleRequest request;
  request.corners = std::array<long long, 4>{g.marked[0], g.marked[1], g.marked[2], g.marked[3]};
  const auto [off, on] = offAndOn<ModuleReport>([&] { return moduleOf(g, request); }, 2);
  EXPECT_NEAR(off.module, on.module, 1e-13 * on.module);
  EXPECT_LE(off.bounds->lo, on.module);
  EXPECT_GE(off.bounds->hi, on.module);
  EXPECT_LE(on.bounds->lo, off.module);
  EXPECT_GE(on.bounds->hi, off.module);
}

TEST(SolverTuning, AnnulusModuleAndBracketAreBitIdentical) {
  const GeneratedSurface g = coneFrustumMesh(1.0, 2.0, 1.5, 48);
  const auto [off, on] = offAndOn<ModuleReport>([&] { return moduleOf(g, {}); });
  ASSERT_EQ(on.kind(), ModuleKind::Annulus);
  EXPECT_EQ(off.module, on.module);
  EXPECT_EQ(off.bounds->lo, on.bounds->lo);
  EXPECT_EQ(off.bounds->hi, on.bounds->hi);
  EXPECT_LE(on.bounds->lo, g.exactModule * 1.01);  // the discrete bracket sits near the smooth r
  EXPECT_GE(on.bounds->hi, g.exactModule * 0.99);
}

TEST(SolverTuning, CircleDomainIsBitIdentical) {
  const GeneratedSurface g = circlePolygonDomainMesh({{0.35, 0.1}, {-0.3, -0.25}}, {0.2, 0.15}, 0.06);
  ModuleRequest request;
  request.errorEstimate = false;
  const auto [off, on] = offAndOn<ModuleReport>([&] { return moduleOf(g, request); });
  ASSERT_EQ(on.kind(), ModuleKind::CircleDomain);
  ASSERT_EQ(off.invariants.size(), on.invariants.size());
  for (std::size_t i = 0; i < on.invariants.size(); ++i) EXPECT_EQ(off.invariants[i], on.invariants[i]) << i;
  ASSERT_TRUE(on.circleDomain() && off.circleDomain());
  ASSERT_EQ(off.circleDomain()->u.size(), on.circleDomain()->u.size());
  EXPECT_TRUE((off.circleDomain()->u.array() == on.circleDomain()->u.array()).all());
}

/// The circle domain with its error estimate, with the threads its solves were logged from.
struct LoggedCircleDomain {
  CircleDomainResult result;
  std::set<std::thread::id> hyperbolicThreads, flowThreads;
};

TEST(SolverTuning, CircleDomainEstimateIsBitIdenticalAndOnASecondThreadOnlyWhenOn) {
  // 3 loops: the hyperbolic labelling and its fine solve run, whose uncertainties the second thread computes.
  const GeneratedSurface g = circlePolygonDomainMesh({{0.35, 0.1}, {-0.3, -0.25}}, {0.2, 0.15}, 0.06);
  const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  const auto [off, on] = offAndOn<LoggedCircleDomain>([&] {
    LoggedCircleDomain out;
    std::mutex m;
    CircleDomainOptions options;
    options.log = [&](const std::string& line) {
      std::lock_guard<std::mutex> lock(m);
      (line.rfind("hyperbolic", 0) == 0 ? out.hyperbolicThreads : out.flowThreads).insert(std::this_thread::get_id());
    };
    out.result = computeCircleDomain(mesh, conn, options);
    return out;
  });
  const std::set<std::thread::id> caller{std::this_thread::get_id()};
  EXPECT_EQ(off.hyperbolicThreads, caller);
  EXPECT_EQ(off.flowThreads, caller);
  // On: the coarse hyperbolic solve and the fine flow on the caller's thread, the coarse flow and the fine hyperbolic
  // solve beside them (a one-core machine keeps one thread).
  const std::size_t threads = std::thread::hardware_concurrency() > 1 ? 2 : 1;
  EXPECT_EQ(on.hyperbolicThreads.size(), threads);
  EXPECT_EQ(on.flowThreads.size(), threads);
  EXPECT_EQ(on.result.flowAhead, threads == 2);  // the guessed outer loop was the rule's
  EXPECT_FALSE(off.result.flowAhead);
  ASSERT_TRUE(on.result.estimate.computed && off.result.estimate.computed);
  EXPECT_EQ(off.result.invariants, on.result.invariants);
  EXPECT_EQ(off.result.uncertainty, on.result.uncertainty);
  ASSERT_EQ(off.result.circles.size(), on.result.circles.size());
  for (std::size_t k = 0; k < on.result.circles.size(); ++k) {
    EXPECT_EQ(off.result.circles[k].hyperbolicLength, on.result.circles[k].hyperbolicLength) << k;
    EXPECT_EQ(off.result.circles[k].hyperbolicLengthUncertainty, on.result.circles[k].hyperbolicLengthUncertainty) << k;
    EXPECT_TRUE(std::isfinite(on.result.circles[k].hyperbolicLengthUncertainty)) << k;
  }
  EXPECT_EQ(off.result.fineHyperbolicFlow.newtonSteps, on.result.fineHyperbolicFlow.newtonSteps);
  EXPECT_GT(on.result.fineHyperbolicFlow.newtonSteps, 0);
}

TEST(SolverTuning, AFlowAheadOnTheWrongOuterLoopIsRedoneOnTheRulesLoop) {
  // Inversion in |z| = 0.5 swaps the unit circle and the hole |z| = 0.25 and maps the small hole (orthogonal to
  // |z| = 0.5) onto itself: the two long loops tie in hyperbolic length, and on this mesh the capacity guess
  // (likelyOuterLoop) is the other one of the pair, so the flow that ran ahead is discarded.
  const double r = 0.05;
  const GeneratedSurface g = circleDomainMesh({{0, 0}, {std::sqrt(0.25 + r * r), 0}}, {0.25, r}, 0.08);
  const TriangleMesh mesh = triangleMeshFromArrays(g.V, g.F);
  const SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  CircleDomainOptions options;
  options.errorEstimate = false;
  const auto [off, on] = offAndOn<CircleDomainResult>([&] { return computeCircleDomain(mesh, conn, options); });
  if (std::thread::hardware_concurrency() > 1) ASSERT_FALSE(on.flowAhead) << "the guess was right: no test of the redo";
  EXPECT_EQ(off.invariants, on.invariants);
  EXPECT_TRUE((off.u.array() == on.u.array()).all());
  ASSERT_EQ(off.circles.size(), on.circles.size());
  for (std::size_t k = 0; k < on.circles.size(); ++k) EXPECT_EQ(off.circles[k].minVertex, on.circles[k].minVertex) << k;
}

TEST(SolverTuning, EnvironmentOverridesTheProgramDefault) {
  const bool before = solverTuningEnabled();
  const char* saved = std::getenv("CONFORMOD_SOLVER_TUNING");
  const std::string savedValue = saved ? saved : "";
  setenv("CONFORMOD_SOLVER_TUNING", "0", 1);
  applySolverTuningDefault(true);
  EXPECT_FALSE(solverTuningEnabled());
  setenv("CONFORMOD_SOLVER_TUNING", "1", 1);
  applySolverTuningDefault(false);
  EXPECT_TRUE(solverTuningEnabled());
  unsetenv("CONFORMOD_SOLVER_TUNING");
  applySolverTuningDefault(false);
  EXPECT_FALSE(solverTuningEnabled());
  applySolverTuningDefault(true);
  EXPECT_TRUE(solverTuningEnabled());
  if (saved) setenv("CONFORMOD_SOLVER_TUNING", savedValue.c_str(), 1);
  setSolverTuning(before);
}

/// `module --json` of the CLI with CONFORMOD_SOLVER_TUNING=value.
std::string cliModuleJson(const std::string& mesh, const char* value) {
  setenv("CONFORMOD_SOLVER_TUNING", value, 1);
  const auto r = test::runCli({"module", mesh, "--json"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return r.out;
}

TEST(SolverTuning, CliNumbersAreTheSameWithTheEnvironmentSwitchOff) {
  // A mesh small enough that OpenBLAS stays on one thread either way (the CLI sets OPENBLAS_NUM_THREADS=1 only
  // with the tuning on).
  const std::string dir = test::scratchDir("solver_tuning");
  ASSERT_EQ(test::runCli({"generate", "cylinder", dir + "/cyl.obj", "--radius", "1", "-H", "1.5", "-n", "40"}).exitCode, 0);
  const char* saved = std::getenv("CONFORMOD_SOLVER_TUNING");
  const std::string savedValue = saved ? saved : "";
  const auto on = nlohmann::json::parse(cliModuleJson(dir + "/cyl.obj", "1"));
  const auto off = nlohmann::json::parse(cliModuleJson(dir + "/cyl.obj", "0"));
  if (saved) setenv("CONFORMOD_SOLVER_TUNING", savedValue.c_str(), 1);
  else unsetenv("CONFORMOD_SOLVER_TUNING");
  EXPECT_NEAR(on["module"].get<double>(), std::exp(-1.5), 1e-2);  // the cylinder's r = exp(-H/R), coarse mesh
  for (const char* key : {"module", "bounds", "invariants", "energies", "energy_bounds"})
    EXPECT_EQ(on[key], off[key]) << key;  // the same doubles, printed to the last digit
}

}  // namespace
