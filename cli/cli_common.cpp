#include "cli_common.h"

#include <iostream>
#include <sstream>

#include "conformod/errors.h"

namespace conformod::cli {

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

LoadedMesh loadMesh(const std::string& path) {
  LoadedMesh m;
  m.path = path;
  auto t0 = Clock::now();
  m.soup = readPolygonSoup(path);
  m.readSeconds = secondsSince(t0);
  t0 = Clock::now();
  m.mesh = cleanPolygonSoup(m.soup, &m.conn);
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

std::optional<std::array<long long, 4>> parseCornersOption(const std::string& text) {
  if (text.empty() || text == "auto") return std::nullopt;
  if (text.back() == ',') throw UsageError("--corners takes exactly four vertex ids, e.g. --corners 12,40,77,103");
  std::array<long long, 4> c{};
  std::stringstream s(text);
  std::string item;
  int k = 0;
  while (std::getline(s, item, ',')) {
    if (k == 4) throw UsageError("--corners takes exactly four vertex ids, e.g. --corners 12,40,77,103");
    try {
      std::size_t used = 0;
      c[k] = std::stoll(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw UsageError("--corners: '" + item + "' is not a vertex id");
    }
    ++k;
  }
  if (k != 4) throw UsageError("--corners takes exactly four vertex ids, e.g. --corners 12,40,77,103");
  return c;
}

void printJson(const nlohmann::json& j) { std::cout << j.dump(2) << std::endl; }

}  // namespace conformod::cli
