// Adversarial inputs found by fuzzing (issue #11): every validation pass must stay linear or n log n whatever
// the file does. Each case is an OBJ text in memory (made before the timed loop), read and cleaned as
// loadTriangleMesh does (reader + triangulation + welding guard + orientation + connectivity), the error (if any)
// being the expected answer. Baseline in the same run: a clean grid of about the same size.

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "conformod/errors.h"
#include "conformod/mesh/generators.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/triangle_mesh.h"

namespace {

void readAndClean(benchmark::State& state, const std::string& obj, conformod::WeldMode weld) {
  for (auto _ : state) {
    try {
      auto soup = conformod::readPolygonSoupFromBytes(obj, ".obj", "bench");
      benchmark::DoNotOptimize(conformod::cleanPolygonSoupReleasing(soup, nullptr, {weld}));  // as loadTriangleMesh
    } catch (const conformod::InvalidInputError& e) {
      benchmark::DoNotOptimize(e.what());
    }
  }
  state.counters["bytes"] = static_cast<double>(obj.size());
}

std::string point(double x, double y, double z) {
  char line[96];
  std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", x, y, z);
  return line;
}

/// One edge (1, 2) shared by n faces (a book of n pages): refused as a non-manifold edge.
std::string edgeInManyFaces(int n) {
  std::string s = point(0, 0, 0) + point(0, 0, 1);
  for (int k = 0; k < n; ++k) s += point(std::cos(k * 1e-4), std::sin(k * 1e-4), 0.5);
  for (int k = 0; k < n; ++k) s += "f 1 2 " + std::to_string(k + 3) + "\n";
  return s;
}

/// One polygon with n vertices: a regular n-gon (triangulated) or n collinear points (degenerate). Written with
/// all 17 digits: rounded to 6 decimals the million-gon has many flat (reflex) vertices, and ear clipping is then
/// O(n r) (r reflex vertices), still quadratic for such a polygon (see bench/RESULTS.md).
std::string bigPolygon(int n, bool collinear) {
  std::string s, f = "f";
  for (int k = 0; k < n; ++k) {
    const double t = 2 * M_PI * k / n;
    s += collinear ? point(k, 0, 0) : point(std::cos(t), std::sin(t), 0);
    f += " " + std::to_string(k + 1);
  }
  return s + f + "\n";
}

/// Baseline: the grid rectangle with about `faces` triangles, as an OBJ.
std::string grid(int faces) {
  const int n = static_cast<int>(std::sqrt(faces / 2.0));
  const auto g = conformod::rectangleMesh(1, 1, n, n);
  std::string s;
  for (Eigen::Index i = 0; i < g.V.rows(); ++i) s += point(g.V(i, 0), g.V(i, 1), g.V(i, 2));
  for (Eigen::Index f = 0; f < g.F.rows(); ++f)
    s += "f " + std::to_string(g.F(f, 0) + 1) + " " + std::to_string(g.F(f, 1) + 1) + " " +
         std::to_string(g.F(f, 2) + 1) + "\n";
  return s;
}

void BM_EdgeInHundredThousandFaces(benchmark::State& s) { readAndClean(s, edgeInManyFaces(100000), conformod::WeldMode::None); }
void BM_EdgeInHundredThousandFacesWeld(benchmark::State& s) {
  readAndClean(s, edgeInManyFaces(100000), conformod::WeldMode::Exact);
}
void BM_MillionVertexConvexPolygon(benchmark::State& s) { readAndClean(s, bigPolygon(1000000, false), conformod::WeldMode::None); }
void BM_MillionVertexCollinearPolygon(benchmark::State& s) { readAndClean(s, bigPolygon(1000000, true), conformod::WeldMode::None); }
void BM_BaselineGridHundredThousandFaces(benchmark::State& s) { readAndClean(s, grid(100000), conformod::WeldMode::None); }
void BM_BaselineGridHundredThousandFacesWeld(benchmark::State& s) { readAndClean(s, grid(100000), conformod::WeldMode::Exact); }

BENCHMARK(BM_EdgeInHundredThousandFaces)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_EdgeInHundredThousandFacesWeld)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MillionVertexConvexPolygon)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_MillionVertexCollinearPolygon)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineGridHundredThousandFaces)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BaselineGridHundredThousandFacesWeld)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
