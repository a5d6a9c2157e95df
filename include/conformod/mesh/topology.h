#pragma once
/// \file topology.h
/// Topological summary of a mesh: components, genus, boundary loops and the resulting class.

#include <string>
#include <vector>

#include "conformod/mesh/surface_mesh.h"
#include "conformod/mesh/triangle_mesh.h"

namespace conformod {

enum class TopologyClass { Closed, Disk, Annulus, MultiplyConnected, Unsupported };

/// "closed", "disk", "annulus", "multiply_connected" or "unsupported".
std::string toString(TopologyClass c);

/// One boundary loop, described with input vertex ids.
struct BoundaryLoop {
  std::vector<int> vertices; ///< internal ids, in order with the surface on the left
  int minVertex = -1;        ///< smallest input id on the loop: a stable name for the loop
  double length = 0;         ///< 3D length
};

struct TopologyInfo {
  int components = 0;
  int genus = 0;            ///< total genus over all components
  int eulerCharacteristic = 0;
  std::vector<BoundaryLoop> loops; ///< sorted by decreasing 3D length (ties: smaller minVertex first)
  /// Disk / Annulus / MultiplyConnected need one component of genus 0; Closed is any component count
  /// with no boundary; Unsupported otherwise.
  TopologyClass topologyClass = TopologyClass::Unsupported;
};

TopologyInfo analyzeTopology(const TriangleMesh& mesh, const SurfaceMesh& connectivity);

/// Throws TopologyError unless the surface is one genus-0 component with `nLoops` boundary loops
/// (nLoops < 0: at least one loop). `what` names the computation for the message.
void requireGenusZeroWithLoops(const TopologyInfo& info, int nLoops, const std::string& what);

}  // namespace conformod
