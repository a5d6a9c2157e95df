#pragma once
/// \file load_mesh.h
/// The one way a mesh file becomes a surface: read → clean → connectivity → topology, each stage timed. Every
/// error names the file ("<path>: <what>"). Used by the CLI, the Python module, the shape index and
/// loadTriangleMesh (triangle_mesh.h).

#include <optional>
#include <string>
#include <vector>

#include "conformod/mesh/polygon_soup.h"
#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/topology.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

struct LoadedMesh {
  std::string path;
  PolygonSoup soup;  ///< its points only (empty if they are mesh.V: nothing dropped or merged); polygons released
  TriangleMesh mesh;
  std::optional<SurfaceMesh> conn;
  TopologyInfo topology;
  double readSeconds = 0;      ///< the file to a polygon soup
  double cleanSeconds = 0;     ///< the soup to a validated triangle mesh and its connectivity
  double topologySeconds = 0;  ///< analyzeTopology

  /// The file's points, one row per input vertex (ids are rows).
  const Eigen::MatrixX3d& inputPoints() const { return soup.points.rows() > 0 ? soup.points : mesh.V; }
};

/// Reads, cleans and analyses a mesh file. \throw the conformod errors of the stages, each message naming `path`.
LoadedMesh loadMesh(const std::string& path, const CleanOptions& options = {});

/// What the cleaning did and found, as reported to a user: "repaired: <repair>" lines, then the mesh's warnings.
std::vector<std::string> meshWarnings(const TriangleMesh& mesh);

}  // namespace conformod
