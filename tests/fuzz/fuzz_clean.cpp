// libFuzzer harness for read + clean + topology: the first byte picks the format (OBJ, OFF, PLY, STL) and
// --weld exact or not, the rest is the file. Every conformod::Error is a correct answer; anything else (crash,
// sanitizer report, std:: exception, a mesh whose ids do not map back to the file) is a bug.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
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
  try {
    const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
    const conformod::PolygonSoup soup = conformod::readPolygonSoupFromBytes(bytes, ext, "fuzz");
    std::optional<conformod::SurfaceMesh> conn;
    const conformod::TriangleMesh mesh = conformod::cleanPolygonSoup(soup, &conn, options);
    const conformod::TopologyInfo info = conformod::analyzeTopology(mesh, *conn);
    for (int v : mesh.inputVertex)
      if (v < 0 || v >= mesh.nInputVertices) std::abort();
    for (const auto& loop : info.loops)
      if (loop.minVertex < 0 || loop.minVertex >= mesh.nInputVertices || !(loop.length >= 0)) std::abort();
  } catch (const conformod::Error&) {
  }
  return 0;
}
