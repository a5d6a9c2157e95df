#pragma once
// Internal: merging exactly coincident vertices only where the surface stays a manifold.

#include <array>
#include <string>
#include <vector>

namespace conformod::detail {

struct WeldResult {
  std::vector<int> classOf;      ///< #base vertices: a representative base vertex of its merged class
  long long merged = 0;          ///< base vertices merged into another one
  std::vector<std::string> notMerged;  ///< what was left apart and why (empty if everything coincident merged)
};

/// Glues triangles along edges whose endpoints are at the same positions: base vertices b carry a position
/// class pos[b] (equal for exactly coincident points), triangles index base vertices. Two boundary halfedges
/// are glued when they are the only two halfedges at that pair of positions (an edge of three or more faces is
/// left apart), their positions differ, and, if `component` is given, both lie in one component of the file's
/// own connectivity (welding never joins pieces). A merged vertex whose faces would not form one fan (or a
/// face that would repeat a vertex) is left unmerged, with its neighbours re-checked, until every merged vertex
/// is manifold. `names` (input ids) are used in the notes. Linear per round (halfedge counting sorts); a round
/// is repeated only when some vertex had to be left apart.
WeldResult weldAlongEdges(const std::vector<std::array<int, 3>>& triangles, const std::vector<int>& pos,
                          const std::vector<int>* component, const std::vector<int>& names);

}  // namespace conformod::detail
