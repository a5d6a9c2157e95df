// Links only conformod::core (no Cairo, SQLite, CGAL, nlohmann-json visible at configure or link time): the module
// of the rectangle [0,2] x [0,1], meshed here by a 8 x 4 grid. Linear functions are in the P1 and P2 spaces, so
// the discrete module is the smooth one, h = 1/2, and the rigorous bracket must contain it. Prints h and exits 0.
#include <conformod/invariants/module.h>
#include <conformod/mesh/surface_mesh.h>
#include <conformod/mesh/triangle_mesh.h>

#include <cmath>
#include <cstdio>

int main() {
  const int nx = 8, ny = 4;
  Eigen::MatrixX3d V((nx + 1) * (ny + 1), 3);
  Eigen::MatrixX3i F(2 * nx * ny, 3);
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) V.row(j * (nx + 1) + i) << 2.0 * i / nx, 1.0 * j / ny, 0.0;
  int f = 0;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const int a = j * (nx + 1) + i, b = a + 1, c = a + nx + 2, d = a + nx + 1;
      F.row(f++) << a, b, c;
      F.row(f++) << a, c, d;
    }
  const auto mesh = conformod::triangleMeshFromArrays(V, F);
  const conformod::SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  conformod::ModuleRequest request;
  // Corners (0,0), (2,0), (2,1), (0,1): h = height / width of the side pair p1p2, p3p4.
  request.corners = std::array<long long, 4>{0, nx, (nx + 1) * (ny + 1) - 1, ny * (nx + 1)};
  const auto report = conformod::computeModule(mesh, conn, request);
  std::printf("%.15f [%.15f, %.15f]\n", report.module, report.bounds->lo, report.bounds->hi);
  const bool exact = std::abs(report.module - 0.5) < 1e-12;
  const bool bracketed = report.bounds && report.bounds->lo <= 0.5 && report.bounds->hi >= 0.5;  // rigorous: contains h
  return exact && bracketed ? 0 : 1;
}
