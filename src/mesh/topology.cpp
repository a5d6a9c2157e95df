#include "conformod/mesh/topology.h"

#include <algorithm>
#include <numeric>

#include "conformod/errors.h"

namespace conformod {

std::string toString(TopologyClass c) {
  switch (c) {
    case TopologyClass::Closed: return "closed";
    case TopologyClass::Disk: return "disk";
    case TopologyClass::Annulus: return "annulus";
    case TopologyClass::MultiplyConnected: return "multiply_connected";
    case TopologyClass::Unsupported: return "unsupported";
  }
  return "unsupported";
}

TopologyInfo analyzeTopology(const TriangleMesh& mesh, const SurfaceMesh& conn) {
  TopologyInfo info;
  info.components = conn.nComponents();
  info.eulerCharacteristic = conn.eulerCharacteristic();
  for (const auto& loopVertices : conn.boundaryLoops()) {
    BoundaryLoop loop;
    loop.vertices = loopVertices;
    loop.minVertex = mesh.nInputVertices;
    const std::size_t n = loopVertices.size();
    for (std::size_t i = 0; i < n; ++i) {
      const int v = loopVertices[i], w = loopVertices[(i + 1) % n];
      loop.minVertex = std::min(loop.minVertex, mesh.inputVertex[v]);
      loop.length += (mesh.V.row(w) - mesh.V.row(v)).norm();
    }
    loop.length *= mesh.lengthUnit;  // in the file's units
    info.loops.push_back(std::move(loop));
  }
  std::sort(info.loops.begin(), info.loops.end(), [](const BoundaryLoop& a, const BoundaryLoop& b) {
    return a.length != b.length ? a.length > b.length : a.minVertex < b.minVertex;
  });
  // chi = sum over components of (2 - 2 g_i - b_i).
  const int b = static_cast<int>(info.loops.size());
  info.genus = (2 * info.components - b - info.eulerCharacteristic) / 2;
  if (b == 0) info.topologyClass = TopologyClass::Closed;
  else if (info.components != 1 || info.genus != 0) info.topologyClass = TopologyClass::Unsupported;
  else if (b == 1) info.topologyClass = TopologyClass::Disk;
  else if (b == 2) info.topologyClass = TopologyClass::Annulus;
  else info.topologyClass = TopologyClass::MultiplyConnected;
  return info;
}

void requireGenusZeroWithLoops(const TopologyInfo& info, int nLoops, const std::string& what) {
  const int b = static_cast<int>(info.loops.size());
  if (info.components != 1)
    throw TopologyError(what + " needs one connected surface; this mesh has " + std::to_string(info.components) +
                        " components");
  if (b == 0) throw TopologyError(what + " needs a surface with boundary; this mesh is closed");
  if (info.genus != 0)
    throw TopologyError(what + " needs a genus-0 surface; this mesh has genus " + std::to_string(info.genus));
  if (nLoops >= 0 && b != nLoops)
    throw TopologyError(what + " needs " + std::to_string(nLoops) + " boundary loop" + (nLoops == 1 ? "" : "s") +
                        "; this mesh has " + std::to_string(b));
}

}  // namespace conformod
