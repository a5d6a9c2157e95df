// libFuzzer harness for read + clean + topology: the first byte picks the format (OBJ, OFF, PLY, STL) and
// --weld exact or not, the rest is the file. Every conformod::Error is a correct answer; anything else (crash,
// sanitizer report, std:: exception, a mesh whose ids do not map back to the file) is a bug. The file is cleaned
// twice, by cleanPolygonSoup and by cleanPolygonSoupReleasing (the CLI's and loadTriangleMesh's path, which frees
// the soup as it goes): a different mesh, connectivity or error between the two is a bug too.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "conformod/errors.h"
#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* const kExtensions[] = {".obj", ".off", ".ply", ".stl"};
  const char* ext = kExtensions[data[0] & 3];
  conformod::CleanOptions options;
  options.weld = (data[0] & 4) ? conformod::WeldMode::Exact : conformod::WeldMode::None;
  conformod::PolygonSoup soup;
  try {
    const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
    soup = conformod::readPolygonSoupFromBytes(bytes, ext, "fuzz");
  } catch (const conformod::Error&) {
    return 0;
  }
  std::string error, releasingError;
  std::optional<conformod::SurfaceMesh> conn, releasingConn;
  conformod::TriangleMesh mesh, releasing;
  try {
    mesh = conformod::cleanPolygonSoup(soup, &conn, options);
    const conformod::TopologyInfo info = conformod::analyzeTopology(mesh, *conn);
    for (int v : mesh.inputVertex)
      if (v < 0 || v >= mesh.nInputVertices) std::abort();
    for (const auto& loop : info.loops)
      if (loop.minVertex < 0 || loop.minVertex >= mesh.nInputVertices || !(loop.length >= 0)) std::abort();
  } catch (const conformod::Error& e) {
    error = e.what();
  }
  try {
    releasing = conformod::cleanPolygonSoupReleasing(soup, &releasingConn, options);
  } catch (const conformod::Error& e) {
    releasingError = e.what();
  }
  if (error != releasingError) std::abort();
  if (!error.empty()) return 0;
  if (mesh.V != releasing.V || mesh.F != releasing.F || mesh.inputVertex != releasing.inputVertex ||
      mesh.internalVertex != releasing.internalVertex || mesh.repairs != releasing.repairs ||
      mesh.warnings != releasing.warnings)
    std::abort();
  if (conn->nHalfedges() != releasingConn->nHalfedges() || conn->boundaryLoops() != releasingConn->boundaryLoops())
    std::abort();
  for (int h = 0; h < conn->nHalfedges(); ++h)
    if (conn->twin(h) != releasingConn->twin(h) || conn->edge(h) != releasingConn->edge(h) ||
        conn->tipVertex(h) != releasingConn->tipVertex(h) || conn->next(h) != releasingConn->next(h))
      std::abort();
  return 0;
}
