#include "conformod/mesh/load_mesh.h"

#include <chrono>

#include "conformod/elapsed.h"
#include "conformod/errors.h"

namespace conformod {

LoadedMesh loadMesh(const std::string& path, const CleanOptions& options) {
  LoadedMesh m;
  m.path = path;
  auto t0 = std::chrono::steady_clock::now();
  m.soup = readPolygonSoup(path);  // its errors name the file already
  m.readSeconds = secondsSince(t0);
  try {
    t0 = std::chrono::steady_clock::now();
    m.mesh = cleanPolygonSoupReleasing(m.soup, &m.conn, options);  // keeps soup.points unless they become V
    m.cleanSeconds = secondsSince(t0);
    t0 = std::chrono::steady_clock::now();
    m.topology = analyzeTopology(m.mesh, *m.conn);
    m.topologySeconds = secondsSince(t0);
  } catch (const Error& e) {
    rethrowWithContext(e, path);
  }
  return m;
}

std::vector<std::string> meshWarnings(const TriangleMesh& mesh) {
  std::vector<std::string> warnings;
  for (const auto& w : mesh.repairs) warnings.push_back("repaired: " + w);
  warnings.insert(warnings.end(), mesh.warnings.begin(), mesh.warnings.end());
  return warnings;
}

}  // namespace conformod
