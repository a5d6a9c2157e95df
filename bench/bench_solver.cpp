// Sparse SPD solver phases on a grid Laplacian the size of a subdivided scan (365² = 133,225 vertices, and
// 707² = 499,849 for the fast variants): analyse, first factorization (fresh factor memory, as in a CLI run),
// refactorization (same pattern, memory reused, as for the second harmonic function), solve.
//
// Variants, all in one process:
//   library            conformod::SparseCholesky defaults with the solver tuning on (CHOLMOD supernodal, AMD,
//                      OpenMP regions inline, OpenBLAS on the calling thread; solver_tuning.h)
//   stock_openmp       same, but with the stock threading: CHOLMOD's OpenMP regions through libgomp, OpenBLAS
//                      with its own thread count
//   parallel_blas      library, but OpenBLAS with its own thread count
//   stock_cholmod      Eigen's CholmodSupernodalLLT as shipped: CHOLMOD's defaults, libgomp, SuiteSparse's
//                      allocation hooks reset to plain malloc/calloc (no huge-page hint) while it runs
//   metis, simplicial  ordering / factorization studies, fast path on
//   eigen_ldlt         Eigen::SimplicialLDLT (no CHOLMOD)
// Counters: rows, inlined_regions per call (0 = libgomp path), threads of the process after the run.

#include <benchmark/benchmark.h>

#include <Eigen/CholmodSupport>
#include <Eigen/SparseCholesky>
#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "conformod/solve/solver_tuning.h"
#include "conformod/solve/sparse_cholesky.h"

namespace {

/// Fastest repetition: on a shared machine noise only adds time, so next to the median this is the best
/// estimate of the uncontended cost.
double minimum(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::min_element(v.begin(), v.end()); }

using SpMat = Eigen::SparseMatrix<double>;
using Clock = std::chrono::steady_clock;

/// 5-point Laplacian of an n x n grid with Dirichlet boundary rows and columns replaced by the identity while
/// keeping their pattern (explicit zeros), exactly what HarmonicSolver hands to the factorization.
const SpMat& gridMatrix(int n) {
  static std::map<int, SpMat> cache;
  auto it = cache.find(n);
  if (it != cache.end()) return it->second;
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(5 * std::size_t(n) * n);
  auto id = [n](int i, int j) { return i * n + j; };
  auto onBoundary = [n](int i, int j) { return i == 0 || j == 0 || i == n - 1 || j == n - 1; };
  const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const bool b = onBoundary(i, j);
      t.emplace_back(id(i, j), id(i, j), b ? 1.0 : 4.0);
      for (int k = 0; k < 4; ++k) {
        const int a = i + di[k], c = j + dj[k];
        if (a < 0 || c < 0 || a >= n || c >= n) continue;
        t.emplace_back(id(i, j), id(a, c), (b || onBoundary(a, c)) ? 0.0 : -1.0);
      }
    }
  SpMat A(n * n, n * n);
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  return cache.emplace(n, std::move(A)).first->second;
}

enum class Variant { Library, StockOpenMP, ParallelBlas, StockCholmod, Metis, Simplicial, EigenLDLT };

conformod::CholeskyOptions optionsFor(Variant v) {
  conformod::CholeskyOptions o;
  if (v == Variant::StockOpenMP) o.inlineOpenMP = false, o.serialBlas = false;
  if (v == Variant::ParallelBlas) o.serialBlas = false;
  if (v == Variant::Metis) o.ordering = conformod::FillOrdering::Metis;
  if (v == Variant::Simplicial) o.supernodal = false;
  return o;
}

/// SuiteSparse's allocation hooks back to the C library's for the lifetime of the scope (stock_cholmod).
class PlainSuiteSparseAllocation {
 public:
  PlainSuiteSparseAllocation()
      : malloc_(SuiteSparse_config.malloc_func), calloc_(SuiteSparse_config.calloc_func) {
    SuiteSparse_config.malloc_func = &std::malloc;
    SuiteSparse_config.calloc_func = &std::calloc;
  }
  ~PlainSuiteSparseAllocation() {
    SuiteSparse_config.malloc_func = malloc_;
    SuiteSparse_config.calloc_func = calloc_;
  }

 private:
  void* (*malloc_)(std::size_t);
  void* (*calloc_)(std::size_t, std::size_t);
};

/// One solver of any kind behind the three phases.
class Solver {
 public:
  explicit Solver(Variant v) {
    if (v == Variant::EigenLDLT)
      ldlt_ = std::make_unique<Eigen::SimplicialLDLT<SpMat>>();
    else if (v == Variant::StockCholmod)
      stock_ = std::make_unique<Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>>();
    else
      library_ = std::make_unique<conformod::SparseCholesky>(optionsFor(v));
  }
  void analyse(const SpMat& A) {
    if (library_) return library_->analyzePattern(A);
    if (stock_) return stock_->analyzePattern(A), check(*stock_);
    ldlt_->analyzePattern(A);
  }
  void factor(const SpMat& A) {
    if (library_) return library_->factorize(A);
    if (stock_) return stock_->factorize(A), check(*stock_);
    ldlt_->factorize(A), check(*ldlt_);
  }
  Eigen::VectorXd solve(const Eigen::VectorXd& b) {
    if (library_) return library_->solve(b);
    return stock_ ? Eigen::VectorXd(stock_->solve(b)) : Eigen::VectorXd(ldlt_->solve(b));
  }
  long long inlinedRegions() const { return library_ ? library_->stats().inlinedOpenMPRegions : 0; }

 private:
  template <class S>
  static void check(const S& s) {
    if (s.info() != Eigen::Success) throw std::runtime_error("factorization failed");
  }

  std::unique_ptr<conformod::SparseCholesky> library_;
  std::unique_ptr<Eigen::CholmodSupernodalLLT<SpMat, Eigen::Lower>> stock_;
  std::unique_ptr<Eigen::SimplicialLDLT<SpMat>> ldlt_;
};

double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

int processThreads() {
  int n = 0;
  std::error_code ec;
  for (auto it = std::filesystem::directory_iterator("/proc/self/task", ec); !ec && it != decltype(it)(); ++it) ++n;
  return n;
}

enum class Phase { Analyse, FirstFactor, Factor, Solve };

void run(benchmark::State& state, Variant v, Phase phase) {
  const SpMat& A = gridMatrix(int(state.range(0)));
  const Eigen::VectorXd b = Eigen::VectorXd::Ones(A.rows());
  std::optional<PlainSuiteSparseAllocation> plain;
  if (v == Variant::StockCholmod) plain.emplace();
  long long regions = 0, calls = 0;
  std::unique_ptr<Solver> warm;
  if (phase == Phase::Factor || phase == Phase::Solve) {
    warm = std::make_unique<Solver>(v);
    warm->analyse(A);
    warm->factor(A);
  }
  for (auto _ : state) {
    std::unique_ptr<Solver> fresh;
    if (!warm) fresh = std::make_unique<Solver>(v);
    Solver& s = warm ? *warm : *fresh;
    if (phase == Phase::FirstFactor) s.analyse(A);
    const long long before = s.inlinedRegions();
    const auto t0 = Clock::now();
    switch (phase) {
      case Phase::Analyse: s.analyse(A); break;
      case Phase::FirstFactor: s.factor(A); break;
      case Phase::Factor: s.factor(A); break;
      case Phase::Solve: benchmark::DoNotOptimize(s.solve(b)); break;
    }
    const auto t1 = Clock::now();
    state.SetIterationTime(seconds(t0, t1));
    regions += s.inlinedRegions() - before;
    ++calls;
  }
  state.counters["rows"] = double(A.rows());
  state.counters["inlined_regions"] = calls ? double(regions) / double(calls) : 0.0;
  state.counters["threads"] = processThreads();
}

void registerAll() {
  struct Named { const char* name; Variant v; bool large; };
  const Named variants[] = {{"library", Variant::Library, true},
                            {"stock_openmp", Variant::StockOpenMP, true},
                            {"parallel_blas", Variant::ParallelBlas, false},
                            {"stock_cholmod", Variant::StockCholmod, false},
                            {"metis", Variant::Metis, false},
                            {"simplicial", Variant::Simplicial, false},
                            {"eigen_ldlt", Variant::EigenLDLT, false}};
  const std::pair<const char*, Phase> phases[] = {{"analyse", Phase::Analyse},
                                                  {"factor_first", Phase::FirstFactor},
                                                  {"factor", Phase::Factor},
                                                  {"solve", Phase::Solve}};
  for (const auto& var : variants)
    for (const auto& [phaseName, phase] : phases) {
      const std::string name = std::string("grid/") + var.name + "/" + phaseName;
      for (int n : {365, 707}) {
        if (n == 707 && !var.large) continue;
        benchmark::RegisterBenchmark(name.c_str(), [v = var.v, p = phase](benchmark::State& s) { run(s, v, p); })
            ->Arg(n)
            ->UseManualTime()
            ->Unit(benchmark::kMillisecond)
            ->Iterations(1)
            ->Repetitions(n == 707 ? 3 : 5)
            ->ComputeStatistics("min", minimum)
            ->ReportAggregatesOnly(true);
      }
    }
}

}  // namespace

int main(int argc, char** argv) {
  conformod::applySolverTuningDefault(true);  // the fast variants need it; stock_openmp opts out per solver
  registerAll();
  benchmark::AddCustomContext("cholmod", std::to_string(CHOLMOD_MAIN_VERSION) + "." +
                                             std::to_string(CHOLMOD_SUB_VERSION) + "." +
                                             std::to_string(CHOLMOD_SUBSUB_VERSION));
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
