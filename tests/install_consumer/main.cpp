// Computes the module of a 2x1 rectangle through the installed library: prints 0.5, and its JSON through the io
// layer's codec names the method.
#include <conformod/invariants/module.h>
#include <conformod/io/module_json.h>
#include <conformod/mesh/generators.h>

#include <cmath>
#include <cstdio>

int main() {
  const auto g = conformod::rectangleMesh(2.0, 1.0, 8, 4);
  const auto mesh = conformod::triangleMeshFromArrays(g.V, g.F);
  const conformod::SurfaceMesh conn(mesh.F, static_cast<int>(mesh.V.rows()));
  conformod::ModuleRequest request;
  request.corners = std::array<long long, 4>{g.marked[0], g.marked[1], g.marked[2], g.marked[3]};
  const auto report = conformod::computeModule(mesh, conn, request);
  std::printf("%.12f\n", report.module);
  const std::string json = conformod::moduleReportToJson(report, mesh, {});
  if (json.find("\"method\":\"quadrilateral\"") == std::string::npos) return 1;
  return std::abs(report.module - 0.5) < 1e-12 ? 0 : 1;
}
