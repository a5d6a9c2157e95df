#include "cli_common.h"

#include <iostream>
#include <sstream>

#include "conformod/errors.h"
#include "conformod/shape/corners_file.h"
#include "conformod/io/module_json.h"

namespace conformod::cli {

CLI::Option* addWeldOption(CLI::App& cmd, std::string& weld) {
  return cmd.add_option("--weld", weld,
                        "'none' (default): OBJ/OFF/PLY vertices are one only if the faces say so; 'exact': also merge "
                        "exactly coincident points where the surface stays a manifold with the same components "
                        "(STL is always welded by coordinates)")
      ->check(CLI::IsMember({"none", "exact"}));
}

// The module JSON's own fragments (shape/module_json.h), so `info` and `module` agree field for field.
nlohmann::json loopJson(const BoundaryLoop& loop) { return io::toJson(loop); }

nlohmann::json topologyJson(const TopologyInfo& info) { return io::toJson(info); }

nlohmann::json inputJson(const LoadedMesh& m) {
  return {{"path", m.path},
          {"vertices", m.mesh.nInputVertices},
          {"faces", m.mesh.nInputFaces},
          {"mesh_vertices", m.mesh.V.rows()},
          {"mesh_triangles", m.mesh.F.rows()}};
}

std::optional<std::array<long long, 4>> parseCornersOption(const std::string& text) {
  return text.empty() ? std::nullopt : parseCornerList(text, "corners");
}

CLI::Option* addCornersOption(CLI::App& cmd, const std::string& name, std::string& corners, const std::string& help) {
  return cmd.add_option(name, corners, help)
      ->check(CLI::Validator(
          [](std::string& value) {
            return value.empty() ? std::string("is empty (give four vertex ids P1,P2,P3,P4 or 'auto')")
                                 : std::string();
          },
          "", "non-empty"));
}

// Text from files and file names need not be UTF-8: invalid bytes are written as U+FFFD (documented).
void printJson(const nlohmann::json& j) {
  std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << std::endl;
}

}  // namespace conformod::cli
