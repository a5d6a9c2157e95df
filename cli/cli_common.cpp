#include "cli_common.h"

#include <iostream>

namespace conformod::cli {

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

LoadedMesh loadMesh(const std::string& path) {
  LoadedMesh m;
  m.path = path;
  auto t0 = Clock::now();
  m.soup = readPolygonSoup(path);
  m.readSeconds = secondsSince(t0);
  t0 = Clock::now();
  m.mesh = cleanPolygonSoup(m.soup);
  m.conn = std::make_unique<SurfaceMesh>(m.mesh.F, static_cast<int>(m.mesh.V.rows()));
  m.topology = analyzeTopology(m.mesh, *m.conn);
  m.cleanSeconds = secondsSince(t0);
  return m;
}

nlohmann::json loopJson(const BoundaryLoop& loop) {
  return {{"min_vertex", loop.minVertex}, {"vertices", loop.vertices.size()}, {"length", loop.length}};
}

nlohmann::json topologyJson(const TopologyInfo& info) {
  return {{"genus", info.genus},
          {"boundary_loops", info.loops.size()},
          {"components", info.components},
          {"euler_characteristic", info.eulerCharacteristic},
          {"class", toString(info.topologyClass)}};
}

nlohmann::json inputJson(const LoadedMesh& m) {
  return {{"path", m.path},
          {"vertices", m.mesh.nInputVertices},
          {"faces", m.mesh.nInputFaces},
          {"mesh_vertices", m.mesh.V.rows()},
          {"mesh_triangles", m.mesh.F.rows()}};
}

void printJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

}  // namespace conformod::cli
