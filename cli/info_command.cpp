#include <iostream>

#include "cli_common.h"
#include "conformod/io/module_json.h"

namespace conformod::cli {

void registerInfoCommand(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Topology and boundary loops of a mesh");
  auto path = std::make_shared<std::string>();
  auto json = std::make_shared<bool>(false);
  auto weld = std::make_shared<std::string>("none");
  cmd->add_option("MESH", *path, "mesh file (.obj, .off, .ply, .stl)")->required();
  cmd->add_flag("--json", *json, "print one JSON object");
  addWeldOption(*cmd, *weld);
  cmd->callback([path, json, weld] {
    const LoadedMesh m = loadMesh(*path, CleanOptions{weldModeFromString(*weld)});
    const ModuleJsonContext times = moduleJsonContext(m);
    nlohmann::json loops = nlohmann::json::array();
    for (const auto& l : m.topology.loops) loops.push_back(loopJson(l));
    if (*json) {
      printJson({{"input", inputJson(m)},
                 {"topology", topologyJson(m.topology)},
                 {"loops", loops},
                 {"repairs", m.mesh.repairs},
                 {"warnings", m.mesh.warnings},
                 {"timings_s", {{"read", times.readSeconds}, {"clean", times.cleanSeconds}}}});
      return;
    }
    std::cout << m.path << ": " << m.mesh.nInputVertices << " vertices, " << m.mesh.nInputFaces << " faces\n"
              << "topology: " << toString(m.topology.topologyClass) << " (components " << m.topology.components
              << ", genus " << m.topology.genus << ", boundary loops " << m.topology.loops.size() << ")\n";
    for (std::size_t i = 0; i < m.topology.loops.size(); ++i) {
      const auto& l = m.topology.loops[i];
      std::cout << "  loop " << i << ": " << l.vertices.size() << " vertices, length " << l.length
                << ", smallest vertex id " << l.minVertex << "\n";
    }
    for (const auto& r : m.mesh.repairs) std::cout << "repaired: " << r << "\n";
    for (const auto& w : m.mesh.warnings) std::cerr << "conformod: warning: " << w << "\n";
  });
}

}  // namespace conformod::cli
